// The geometric fit of a sphere's centre with its radius fixed, from the
// algebraic fit's centre or a given one.
#include <Eigen/Core>
#include <cmath>
#include <cstddef>
#include <string>
#include <vector>

#include "probecal/sphere_fit.h"
#include "sphere_fit/algebraic.h"
#include "sphere_fit/common.h"
#include "sphere_fit/geometric.h"
#include "sphere_fit/moments.h"

namespace probecal {
namespace {

Status CheckRadius(const char* caller, double radius) {
  if (!std::isfinite(radius) || !(radius > 0.0)) {
    return Status::InvalidArgument(std::string(caller) +
                                   ": the fixed radius must be positive and "
                                   "finite, got " +
                                   internal::FormatDouble(radius));
  }
  return Status::Ok();
}

// The fixed-radius fit from a centre offset (from m.shift).
Status FitFixed(const char* caller, const Eigen::Vector3d* points,
                std::size_t count, double radius, const internal::Moments& m,
                const Eigen::Vector3d& initial_offset,
                const SphereFitOptions& options, SphereFit* fit) {
  const double step_tolerance = options.parameter_tolerance * m.scale;
  Eigen::Vector3d p = initial_offset;
  const internal::MinimizeSummary summary =
      internal::MinimizeFixedRadius(points, count, m.shift, radius,
                                    step_tolerance, options.max_iterations, &p);
  return internal::FinishFit(caller, points, count, m.shift, step_tolerance,
                             summary, p, radius, fit);
}

}  // namespace

Status FitSphereFixedRadius(const Eigen::Vector3d* points, std::size_t count,
                            double radius, const SphereFitOptions& options,
                            SphereFit* fit) {
  constexpr char kCaller[] = "FitSphereFixedRadius";
  Status status = internal::CheckCommon(kCaller, &options, fit);
  if (!status.ok()) return status;
  status = CheckRadius(kCaller, radius);
  if (!status.ok()) return status;
  internal::Moments m;
  status = internal::ComputeMoments(kCaller, points, count,
                                    internal::FitKind::kFixedAlgebraic, &m);
  if (!status.ok()) return status;
  Eigen::Vector3d offset;
  double algebraic_radius = 0.0;
  status = internal::SolveAlgebraic(kCaller, m, &offset, &algebraic_radius);
  if (!status.ok()) return status;
  return FitFixed(kCaller, points, count, radius, m, offset, options, fit);
}

Status FitSphereFixedRadius(const std::vector<Eigen::Vector3d>& points,
                            double radius, const SphereFitOptions& options,
                            SphereFit* fit) {
  return FitSphereFixedRadius(points.data(), points.size(), radius, options,
                              fit);
}

Status FitSphereFixedRadius(const Eigen::Vector3d* points, std::size_t count,
                            double radius,
                            const Eigen::Vector3d& initial_center,
                            const SphereFitOptions& options, SphereFit* fit) {
  constexpr char kCaller[] = "FitSphereFixedRadius";
  Status status = internal::CheckCommon(kCaller, &options, fit);
  if (!status.ok()) return status;
  status = CheckRadius(kCaller, radius);
  if (!status.ok()) return status;
  if (!initial_center.allFinite()) {
    return Status::InvalidArgument(std::string(kCaller) +
                                   ": the initial centre is not finite " +
                                   internal::FormatPoint(initial_center));
  }
  internal::Moments m;
  status = internal::ComputeMoments(kCaller, points, count,
                                    internal::FitKind::kFixedGivenStart, &m);
  if (!status.ok()) return status;
  return FitFixed(kCaller, points, count, radius, m, initial_center - m.shift,
                  options, fit);
}

Status FitSphereFixedRadius(const std::vector<Eigen::Vector3d>& points,
                            double radius,
                            const Eigen::Vector3d& initial_center,
                            const SphereFitOptions& options, SphereFit* fit) {
  return FitSphereFixedRadius(points.data(), points.size(), radius,
                              initial_center, options, fit);
}

}  // namespace probecal
