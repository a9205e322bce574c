#include "sphere_fit/algebraic.h"

#include <cmath>
#include <cstddef>
#include <string>
#include <vector>

#include "probecal/sphere_fit.h"
#include "sphere_fit/common.h"

namespace probecal {
namespace internal {

Status SolveAlgebraic(const char* caller, const Moments& m,
                      Eigen::Vector3d* offset, double* radius) {
  const Eigen::Vector3d rhs = 0.5 * (m.mean_q_y - m.mean_q * m.mean_y);
  const Eigen::Matrix3d& v = m.eigenvectors;
  const Eigen::Vector3d c =
      v * (v.transpose() * rhs).cwiseQuotient(m.eigenvalues);
  // rho^2 = d + |c'|^2 = mean |y - c'|^2 > 0.
  const double rho2 = m.mean_q - 2.0 * m.mean_y.dot(c) + c.squaredNorm();
  if (!c.allFinite() || !std::isfinite(rho2) || !(rho2 > 0.0)) {
    return Status::NumericalError(std::string(caller) +
                                  ": the algebraic sphere fit failed");
  }
  *offset = c;
  *radius = std::sqrt(rho2);
  return Status::Ok();
}

}  // namespace internal

Status AlgebraicSphereFit(const Eigen::Vector3d* points, std::size_t count,
                          SphereFit* fit) {
  constexpr char kCaller[] = "AlgebraicSphereFit";
  Status status = internal::CheckCommon(kCaller, nullptr, fit);
  if (!status.ok()) return status;
  internal::Moments m;
  status = internal::ComputeMoments(kCaller, points, count,
                                    internal::FitKind::kSphere, &m);
  if (!status.ok()) return status;
  Eigen::Vector3d offset;
  double radius = 0.0;
  status = internal::SolveAlgebraic(kCaller, m, &offset, &radius);
  if (!status.ok()) return status;
  fit->center = m.shift + offset;
  fit->radius = radius;
  internal::ResidualStats(points, count, m.shift, offset, radius, &fit->rms,
                          &fit->max_abs_residual);
  fit->iterations = 0;
  fit->converged = true;
  return Status::Ok();
}

Status AlgebraicSphereFit(const std::vector<Eigen::Vector3d>& points,
                          SphereFit* fit) {
  return AlgebraicSphereFit(points.data(), points.size(), fit);
}

}  // namespace probecal
