// The rounding-floor stop and the valley extrapolation (see stopping_rules.h).
#include "calibration/stopping_rules.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>

#include "calibration/format.h"

namespace probecal::internal {

double RoundingMagnitudes::Noise(double cost) const {
  constexpr double kU = 0.5 * std::numeric_limits<double>::epsilon();
  return kU * std::sqrt(2.0 * std::max(cost, 0.0) * mean_m2) +
         kU * kU * std::sqrt(sum_m4);
}

RoundingMagnitudes MagnitudesAtStart(const SortedPoints& sorted,
                                     const StartValues& start,
                                     double sphere_radius) {
  const double radius = 2.0 * (sphere_radius + std::abs(start.tip_radius));
  double sum_m2 = 0.0, sum_m4 = 0.0;
  const std::size_t n = sorted.begin_of_orientation.back();
  for (std::size_t k = 0; k + 1 < sorted.begin_of_orientation.size(); ++k) {
    const Eigen::Vector3d offset =
        k == 0 ? Eigen::Vector3d::Zero() : start.offsets[k];
    for (std::size_t i = sorted.begin_of_orientation[k];
         i < sorted.begin_of_orientation[k + 1]; ++i) {
      const double m = (sorted.scale[i] + offset).norm() + radius;
      const double m2 = m * m;
      sum_m2 += m2;
      sum_m4 += m2 * m2;
    }
  }
  return RoundingMagnitudes{sum_m2 / static_cast<double>(n), sum_m4};
}

ceres::CallbackReturnType RoundingFloorCallback::operator()(
    const ceres::IterationSummary& summary) {
  const double step_radius = radius_;  // the radius this step was sized by
  radius_ = summary.trust_region_radius;
  if (summary.iteration == 0 || !summary.step_is_valid ||
      summary.relative_decrease == 0.0) {
    return ceres::SOLVER_CONTINUE;
  }
  const double noise = magnitudes_.Noise(summary.cost);
  const double predicted = summary.cost_change / summary.relative_decrease;
  if (step_radius >= min_radius_ && std::abs(summary.cost_change) <= noise &&
      std::abs(predicted) <= noise) {
    message_ = "Converged at the cost's rounding floor: the last step " +
               Format("changed the cost by %.2e", summary.cost_change) +
               Format(" mm^2 (predicted %.2e)", predicted) +
               Format(", within its rounding noise %.2e.", noise);
    return ceres::SOLVER_TERMINATE_SUCCESSFULLY;
  }
  return ceres::SOLVER_CONTINUE;
}

ceres::CallbackReturnType ValleyExtrapolation::operator()(
    const ceres::IterationSummary& summary) {
  if (summary.iteration > 0 && !summary.step_is_successful) {
    return ceres::SOLVER_CONTINUE;
  }
  // Solver::Options::update_state_every_iteration: params_ holds x_k.
  for (int i = 0; i < 3; ++i) iterates_[i].swap(iterates_[i + 1]);
  iterates_[3] = PackParameters(*params_, num_model_);
  if (++count_ < 4) return ceres::SOLVER_CONTINUE;
  const Eigen::VectorXd s1 = iterates_[1] - iterates_[0];
  const Eigen::VectorXd s2 = iterates_[2] - iterates_[1];
  const Eigen::VectorXd s3 = iterates_[3] - iterates_[2];
  const double n1 = s1.norm(), n2 = s2.norm(), n3 = s3.norm();
  if (!(n1 > 0.0 && n2 > 0.0 && n3 > 0.0)) return ceres::SOLVER_CONTINUE;
  const double rho1 = n2 / n1, rho = n3 / n2;
  // The jump s rho / (1 - rho) moves by s d(rho) / (1 - rho)^2 when rho
  // changes by d(rho): with d(rho) = |rho - rho1|, that is how far the jump
  // may land from where the iterates converge.
  const double uncertainty =
      n3 * std::abs(rho - rho1) / ((1.0 - rho) * (1.0 - rho));
  if (s1.dot(s2) > kMinCosine * n1 * n2 && s2.dot(s3) > kMinCosine * n2 * n3 &&
      rho > 0.1 && rho < 0.9 && std::abs(rho - rho1) <= kRatioAgreement * rho &&
      uncertainty <= kMaxJumpUncertainty) {
    jump_ = s3 * (rho / (1.0 - rho));
    return ceres::SOLVER_TERMINATE_SUCCESSFULLY;
  }
  return ceres::SOLVER_CONTINUE;
}

}  // namespace probecal::internal
