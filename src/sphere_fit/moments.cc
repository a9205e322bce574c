#include "sphere_fit/moments.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <string>

#include "probecal/sphere_fit.h"
#include "sphere_fit/common.h"

namespace probecal {
namespace internal {

Status ComputeMoments(const char* caller, const Eigen::Vector3d* points,
                      std::size_t count, FitKind kind, Moments* m) {
  const Prefix prefix{caller};
  const bool fixed_radius = kind != FitKind::kSphere;
  if (points == nullptr && count > 0) {
    return Status::InvalidArgument(prefix + "points is null");
  }
  const std::size_t min_points = kind == FitKind::kFixedGivenStart ? 3 : 4;
  if (count < min_points) {
    const char* what =
        kind == FitKind::kSphere ? "to fit a sphere (centre and radius)"
        : kind == FitKind::kFixedAlgebraic
            ? "to start a fixed-radius fit from the algebraic fit (3 will do "
              "with an initial centre)"
            : "to fit a centre with a fixed radius";
    return Status::InvalidArgument(prefix + "need at least " +
                                   std::to_string(min_points) + " points " +
                                   what + ", got " + std::to_string(count));
  }

  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  double scale = 0.0;
  for (std::size_t i = 0; i < count; ++i) {
    const Eigen::Vector3d& x = points[i];
    if (!x.allFinite()) {
      return Status::InvalidArgument(prefix + "point " + std::to_string(i) +
                                     " has a non-finite coordinate " +
                                     FormatPoint(x));
    }
    sum += x;
    scale = std::max(scale, x.cwiseAbs().maxCoeff());
  }
  const double n = static_cast<double>(count);
  m->shift = sum / n;
  m->scale = scale;

  Eigen::Vector3d sum_y = Eigen::Vector3d::Zero();
  Eigen::Matrix3d sum_yy = Eigen::Matrix3d::Zero();
  Eigen::Vector3d sum_q_y = Eigen::Vector3d::Zero();
  double sum_q = 0.0;
  for (std::size_t i = 0; i < count; ++i) {
    const Eigen::Vector3d y = points[i] - m->shift;
    const double q = y.squaredNorm();
    sum_y += y;
    sum_yy.noalias() += y * y.transpose();
    sum_q_y += q * y;
    sum_q += q;
  }
  m->mean_y = sum_y / n;
  m->scatter = sum_yy / n - m->mean_y * m->mean_y.transpose();
  m->mean_q_y = sum_q_y / n;
  m->mean_q = sum_q / n;

  if (!m->scatter.allFinite() || !std::isfinite(m->mean_q)) {
    return Status::InvalidArgument(
        prefix + "the points' squared distances from their mean overflow " +
        "(largest coordinate " + FormatDouble(scale) + " mm)");
  }

  // Shape, from the scatter's eigenvalues l3 <= l2 <= l1 (ascending here).
  const double rms_spread = std::sqrt(std::max(m->scatter.trace(), 0.0));
  if (!(rms_spread > kSphereFitMinAbsoluteSpread * scale)) {
    return Status::InvalidArgument(
        prefix + "the points coincide: their RMS distance from their mean, " +
        FormatDouble(rms_spread) + " mm, is below sqrt(epsilon) times their " +
        "largest coordinate (" + FormatDouble(scale) + " mm)");
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(m->scatter);
  if (eigen.info() != Eigen::Success) {
    return Status::NumericalError(prefix +
                                  "the eigen-decomposition of the points' "
                                  "scatter did not converge");
  }
  m->eigenvalues = eigen.eigenvalues();
  m->eigenvectors = eigen.eigenvectors();
  const Eigen::Vector3d l = m->eigenvalues.cwiseMax(0.0);
  const double across_line = std::sqrt(l(1) / l(2));
  if (!(across_line > kSphereFitMinRelativeSpread)) {
    return Status::InvalidArgument(
        prefix + "the points are collinear: their RMS distance from their " +
        "best-fit line is " + FormatDouble(across_line) +
        " of their RMS extent along it (threshold " +
        FormatDouble(kSphereFitMinRelativeSpread) + ")" +
        (fixed_radius ? "; points on a line leave the centre free to turn "
                        "about it"
                      : ""));
  }
  if (kind != FitKind::kFixedGivenStart) {
    const double across_plane = std::sqrt(l(0) / l(2));
    if (!(across_plane > kSphereFitMinRelativeSpread)) {
      return Status::InvalidArgument(
          prefix + "the points are coplanar: their RMS distance from their " +
          "best-fit plane is " + FormatDouble(across_plane) +
          " of their RMS extent (threshold " +
          FormatDouble(kSphereFitMinRelativeSpread) + "); " +
          (fixed_radius
               ? "two mirror-image centres, one either side of the plane, "
                 "fit them: pass an initial centre to choose the side"
               : "points on one plane (one scanned circle, say) do not "
                 "determine a sphere"));
    }
  }
  return Status::Ok();
}

}  // namespace internal
}  // namespace probecal
