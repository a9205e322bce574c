// The calibration's two rules, on top of Ceres' own, for ending a
// Levenberg-Marquardt solve: the rounding-floor stop and the valley
// extrapolation, both Ceres iteration callbacks (ceres_solve.h runs them).
//
// The rounding floor (docs/solvers.md, "The rounding floor"): computing
// e_i = |s + A p + o - c| - (R + r) in double rounds it by about u m_i,
// u = 2^-53, m_i = |s + o| + 2 (R + r): the tip coordinates, then the
// operations on |v|. These errors are independent from point to point, so
// the computed cost 1/2 sum e_i^2 carries a rounding noise of about
//   noise(C) = u sqrt(2 C mean(m^2)) + u^2 sqrt(sum m_i^4).
// A step whose predicted decrease and actual change are both below that,
// sized by at least the first trust region (an undamped step, not one
// Levenberg-Marquardt shrank after rejections), is accepted or rejected by
// rounding: what the solver does after it, the cost cannot verify. Ceres'
// own rules would go on until the trust region collapses under the parameter
// tolerance, at the same accuracy.
//
// The valley extrapolation: down a valley, Gauss-Newton converges linearly.
// Where the frame enters the residual only at second order (docs/physics.md
// P3), the Jacobian of exact data is singular at the optimum and each step
// covers half the remaining distance, x_{k+1} - x* = (x_k - x*) / 2 +
// O(|x_k - x*|^2) (docs/solvers.md). When three successive accepted steps
// are parallel and shrink by the same ratio rho, the rest of that geometric
// series, s rho / (1 - rho), is taken in one jump (Aitken's delta-squared, as
// extrapolated Newton methods do at singular roots). The solve stops there;
// the driver restarts it from the jump if that lowers the cost, so Ceres'
// rules, unchanged, decide where it converges.
#ifndef PROBECAL_SRC_CALIBRATION_STOPPING_RULES_H_
#define PROBECAL_SRC_CALIBRATION_STOPPING_RULES_H_

#include <ceres/ceres.h>

#include <Eigen/Core>
#include <string>

#include "calibration/initial_guess.h"
#include "calibration/problem.h"

namespace probecal::internal {

// The magnitudes m_i of the points (see the file comment): mean(m^2) and
// sum m_i^4, and the cost's rounding noise they give.
struct RoundingMagnitudes {
  double mean_m2 = 0.0;
  double sum_m4 = 0.0;

  // noise(C) of the file comment at the cost `cost` (mm^2).
  double Noise(double cost) const;
};

// RoundingMagnitudes of the points at the start values.
RoundingMagnitudes MagnitudesAtStart(const SortedPoints& sorted,
                                     const StartValues& start,
                                     double sphere_radius);

// Ends the solve, successfully, at the first valid step sized by a trust
// region of at least `initial_radius` whose actual and predicted cost changes
// are both within the rounding noise of the cost.
class RoundingFloorCallback : public ceres::IterationCallback {
 public:
  RoundingFloorCallback(const RoundingMagnitudes& magnitudes,
                        double initial_radius)
      : magnitudes_(magnitudes),
        radius_(initial_radius),
        min_radius_(initial_radius) {}

  ceres::CallbackReturnType operator()(
      const ceres::IterationSummary& summary) override;

  bool reached() const { return !message_.empty(); }
  // Why the solve ended (for SolverSummary::message), once reached().
  const std::string& Message() const { return message_; }

 private:
  RoundingMagnitudes magnitudes_;
  double radius_;
  double min_radius_;
  std::string message_;  // set when the floor ended the solve
};

// Watches the iterates in `params` (the solve must set
// Solver::Options::update_state_every_iteration) and ends the solve,
// successfully, when the last three accepted steps form a geometric series
// (see the file comment); jump() is then the rest of that series.
class ValleyExtrapolation : public ceres::IterationCallback {
 public:
  // Steps within 2.6 degrees of each other, ratios within 2%.
  static constexpr double kMinCosine = 0.999;
  static constexpr double kRatioAgreement = 0.02;
  // How far the jump may land from the iterates' limit: 1e-7 in the raw
  // parameters (axis components and gains, mm for lengths), a tenth of the
  // 1e-6 the paper's exact data must reach. A jump taken earlier, while the
  // ratio still drifts, lands elsewhere on a valley the cost cannot see
  // (paper5's, docs/results.md) and stays there.
  static constexpr double kMaxJumpUncertainty = 1e-7;

  ValleyExtrapolation(const Parameters* params, int num_model)
      : params_(params), num_model_(num_model) {}

  ceres::CallbackReturnType operator()(
      const ceres::IterationSummary& summary) override;

  // The extrapolation in PackParameters' order, empty unless the solve
  // stopped for it.
  const Eigen::VectorXd& jump() const { return jump_; }

 private:
  const Parameters* params_;
  int num_model_;
  Eigen::VectorXd iterates_[4];
  int count_ = 0;
  Eigen::VectorXd jump_;
};

}  // namespace probecal::internal

#endif  // PROBECAL_SRC_CALIBRATION_STOPPING_RULES_H_
