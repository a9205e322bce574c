// Evaluating a calibration on data: residuals, statistics, outliers and the
// angle of each point along its scan segment (used by Calibrate, the SVG
// report and `probecal report`).
#include "probecal/calibration/evaluate.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <map>
#include <string>
#include <vector>

#include "probecal/core/apply.h"

namespace probecal {
namespace {

constexpr double kPi = 3.14159265358979323846;

Eigen::Vector3d OffsetOf(const CalibrationParameters& c, int orientation) {
  return orientation > 0 &&
                 static_cast<std::size_t>(orientation) < c.offsets.size()
             ? c.offsets[orientation]
             : Eigen::Vector3d::Zero();
}

Status CheckInputs(const Dataset& dataset, const CalibrationParameters& c) {
  const std::size_t n = dataset.size();
  if (dataset.deflection_in_probe.size() != n || dataset.group.size() != n ||
      dataset.orientation.size() != n) {
    return Status::InvalidArgument("the dataset's arrays differ in length");
  }
  bool finite = c.sphere_center.allFinite() && std::isfinite(c.sphere_radius);
  for (const Eigen::Vector3d& o : c.offsets) finite &= o.allFinite();
  for (const ProbeFrame& f : c.frames) {
    finite &= f.machine_from_probe.allFinite() && f.quadratic.allFinite() &&
              std::isfinite(f.tip_radius);
  }
  if (!finite) {
    return Status::InvalidArgument("the calibration holds a non-finite value");
  }
  const std::size_t num_orientations =
      std::max<std::size_t>(1, c.offsets.size());
  if (c.frames.empty() ||
      (c.frames.size() > 1 && c.frames.size() < num_orientations)) {
    return Status::InvalidArgument(
        "the calibration has " + std::to_string(c.frames.size()) +
        " probe frames for " + std::to_string(num_orientations) +
        " orientations; expected one shared frame or one per orientation");
  }
  for (std::size_t i = 0; i < n; ++i) {
    const int k = dataset.orientation[i];
    if (k < 0 || static_cast<std::size_t>(k) >= num_orientations) {
      return Status::InvalidArgument(
          "point " + std::to_string(i) + " has head orientation " +
          std::to_string(k) + ", but the calibration has offsets for " +
          (num_orientations == 1
               ? std::string("orientation 0 only")
               : "orientations 0.." + std::to_string(num_orientations - 1)));
    }
    if (!dataset.scale_in_machine[i].allFinite() ||
        !dataset.deflection_in_probe[i].allFinite()) {
      return Status::InvalidArgument("point " + std::to_string(i) +
                                     " has a non-finite coordinate");
    }
  }
  return Status::Ok();
}

// The tip center less the sphere center, in the order of operations of the
// cost functor and of Calibrate (s - c first), so residuals agree to the bit.
// The quadratic model's Q m(p) is added last, as there.
Eigen::Vector3d TipFromCenter(const Dataset& dataset,
                              const CalibrationParameters& c, std::size_t i) {
  const ProbeFrame& frame = c.FrameOf(dataset.orientation[i]);
  const Eigen::Vector3d& p = dataset.deflection_in_probe[i];
  Eigen::Vector3d tip = core::TipInMachine(
      frame.machine_from_probe,
      dataset.scale_in_machine[i] +
          (OffsetOf(c, dataset.orientation[i]) - c.sphere_center),
      p);
  if (core::HasQuadratic(c.model)) {
    tip += frame.quadratic * core::QuadraticTermsOf<double>(p);
  }
  return tip;
}

}  // namespace

RobustSpread ComputeRobustSpread(const std::vector<double>& residuals) {
  RobustSpread spread;
  const std::size_t n = residuals.size();
  if (n == 0) return spread;
  std::vector<double> sorted = residuals;
  const auto middle = sorted.begin() + static_cast<std::ptrdiff_t>(n / 2);
  std::nth_element(sorted.begin(), middle, sorted.end());
  spread.median = *middle;
  for (double& v : sorted) v = std::abs(v - spread.median);
  std::nth_element(sorted.begin(), middle, sorted.end());
  spread.sigma = 1.4826 * *middle;
  return spread;
}

std::vector<std::size_t> FindOutliers(const std::vector<double>& residuals,
                                      double sigmas, double min_residual) {
  const std::vector<double>& e = residuals;
  std::vector<std::size_t> outliers;
  const RobustSpread spread = ComputeRobustSpread(e);
  const double limit = std::max(sigmas * spread.sigma, min_residual);
  for (std::size_t i = 0; i < e.size(); ++i) {
    if (std::abs(e[i] - spread.median) > limit) outliers.push_back(i);
  }
  return outliers;
}

double RmsExcluding(const std::vector<double>& residuals,
                    const std::vector<std::size_t>& excluded) {
  double sum2 = 0.0;
  std::size_t count = 0;
  std::size_t next = 0;  // into `excluded`
  for (std::size_t i = 0; i < residuals.size(); ++i) {
    if (next < excluded.size() && excluded[next] == i) {
      ++next;
      continue;
    }
    sum2 += residuals[i] * residuals[i];
    ++count;
  }
  return count == 0 ? 0.0 : std::sqrt(sum2 / static_cast<double>(count));
}

Status ComputePointResiduals(const Dataset& dataset,
                             const CalibrationParameters& parameters,
                             std::vector<double>* residuals) {
  if (residuals == nullptr) {
    return Status::InvalidArgument("ComputePointResiduals: residuals is null");
  }
  Status status = CheckInputs(dataset, parameters);
  if (!status.ok()) return status;
  std::vector<double> e(dataset.size());
  for (std::size_t i = 0; i < dataset.size(); ++i) {
    const double rho = parameters.sphere_radius +
                       parameters.FrameOf(dataset.orientation[i]).tip_radius;
    e[i] = TipFromCenter(dataset, parameters, i).norm() - rho;
  }
  residuals->swap(e);
  return Status::Ok();
}

Status EvaluateCalibration(const Dataset& dataset,
                           const CalibrationOptions& options,
                           CalibrationResult* calibration) {
  if (calibration == nullptr) {
    return Status::InvalidArgument("EvaluateCalibration: calibration is null");
  }
  std::vector<double> e;
  Status status = ComputePointResiduals(dataset, calibration->parameters, &e);
  if (!status.ok()) return status;
  ResidualStatistics stats;
  stats.sigma = calibration->residuals.sigma;
  stats.count = e.size();
  double sum2 = 0.0, lo = 0.0, hi = 0.0;
  for (std::size_t i = 0; i < e.size(); ++i) {
    sum2 += e[i] * e[i];
    lo = i == 0 ? e[i] : std::min(lo, e[i]);
    hi = i == 0 ? e[i] : std::max(hi, e[i]);
    stats.max_abs = std::max(stats.max_abs, std::abs(e[i]));
  }
  stats.rms = e.empty() ? 0.0 : std::sqrt(sum2 / static_cast<double>(e.size()));
  stats.form = hi - lo;
  calibration->outliers =
      FindOutliers(e, options.outliers.sigmas, options.outliers.min_residual);
  stats.rms_inliers = RmsExcluding(e, calibration->outliers);
  calibration->residuals = stats;
  calibration->point_residuals = std::move(e);
  return Status::Ok();
}

Status ComputeGroupAngles(const Dataset& dataset,
                          const CalibrationParameters& parameters,
                          std::vector<double>* angles_deg) {
  if (angles_deg == nullptr) {
    return Status::InvalidArgument("ComputeGroupAngles: angles_deg is null");
  }
  Status status = CheckInputs(dataset, parameters);
  if (!status.ok()) return status;
  std::map<int, std::vector<std::size_t>> groups;
  for (std::size_t i = 0; i < dataset.size(); ++i) {
    groups[dataset.group[i]].push_back(i);
  }
  std::vector<double> angles(dataset.size(), 0.0);
  std::vector<Eigen::Vector3d> u;
  for (const auto& [id, members] : groups) {
    if (members.size() < 3) continue;
    u.clear();
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (const std::size_t i : members) {
      u.push_back(TipFromCenter(dataset, parameters, i));
      mean += u.back();
    }
    mean /= static_cast<double>(members.size());
    Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
    for (const Eigen::Vector3d& v : u) {
      scatter += (v - mean) * (v - mean).transpose();
    }
    // The circle's axis: the eigenvector of the least eigenvalue of the
    // centred scatter (eigenvalues ascending).
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(scatter);
    if (eig.info() != Eigen::Success || !(eig.eigenvalues()(2) > 0.0)) {
      continue;
    }
    Eigen::Vector3d n = eig.eigenvectors().col(0).normalized();
    Eigen::Index largest = 0;
    n.cwiseAbs().maxCoeff(&largest);
    if (n(largest) < 0.0) n = -n;
    Eigen::Index least = 0;
    n.cwiseAbs().minCoeff(&least);
    const Eigen::Vector3d axis = Eigen::Vector3d::Unit(least);
    const Eigen::Vector3d e1 = (axis - axis.dot(n) * n).normalized();
    const Eigen::Vector3d e2 = n.cross(e1);
    for (std::size_t j = 0; j < members.size(); ++j) {
      double a = std::atan2(u[j].dot(e2), u[j].dot(e1)) * (180.0 / kPi);
      if (a >= 180.0) a -= 360.0;
      angles[members[j]] = a;
    }
  }
  angles_deg->swap(angles);
  return Status::Ok();
}

}  // namespace probecal
