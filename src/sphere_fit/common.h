// What the sphere fits (include/probecal/sphere_fit.h) share: their numerical
// thresholds, argument checks, message formatting and residual statistics.
#ifndef PROBECAL_SPHERE_FIT_COMMON_H_
#define PROBECAL_SPHERE_FIT_COMMON_H_

#include <Eigen/Core>
#include <cmath>
#include <cstddef>
#include <limits>
#include <string>

#include "probecal/sphere_fit.h"
#include "probecal/status.h"

namespace probecal {
namespace internal {

inline constexpr double kEpsilon = std::numeric_limits<double>::epsilon();

// The undamped normal matrix J^T J is refused when its reciprocal condition
// (Eigen's 1-norm estimate) is below this. The solve's relative error is
// ~epsilon / rcond, here 1/16: each step still contracts the error 16-fold on
// top of Gauss-Newton's own rate, because the fixed point J^T r = 0 is
// evaluated from the residuals, not from the solve. Caps at
// kSphereFitMinRelativeSpread have rcond ~1e-12, 200 times above; this
// catches what the spread test cannot see: a fit running off to an infinite
// radius (noise deeper than a small cap) or a fixed-radius start in the plane
// of coplanar points.
inline constexpr double kMinReciprocalCondition = 16.0 * kEpsilon;

// sqrt(epsilon): steps below this times the radius are in the linear regime,
// where the cost cannot tell a good step from a bad one (see Minimize in
// geometric.cc).
inline constexpr double kLinearRegimeStep = 1.4901161193847656e-8;

// Ulps of the radius by which each residual |y - c| - rho is rounded (the
// difference y - c, the norm, the subtraction, with margin): sets the
// rounding floor of a step, RoundingFloor.
inline constexpr double kRoundingFloorFactor = 4.0;

// A step's own rounding error, its floor: with e_i ~ 4 eps rho_scale the
// error of each residual, H = J^T J ~ n (rows of J are O(1)) and
// lambda_min(H) ~ n * rcond, |H^-1 J^T e| ~ 4 eps rho_scale / sqrt(rcond).
// A step below it is rounding noise: the iterate is as good as double makes
// it, whatever the tolerance asked. rho_scale = |radius| + max |centre|.
inline double RoundingFloor(double rho_scale, double rcond) {
  return kRoundingFloorFactor * kEpsilon * rho_scale / std::sqrt(rcond);
}

// "%.6g".
std::string FormatDouble(double value);
// "(x, y, z)", each "%.6g".
std::string FormatPoint(const Eigen::Vector3d& p);

// "caller: " before a message, built only when a message is: a successful
// fit allocates nothing.
struct Prefix {
  const char* caller;
};
std::string operator+(const Prefix& prefix, const std::string& message);

// kInvalidArgument if `fit` is null or `options` (when non-null) invalid.
Status CheckCommon(const char* caller, const SphereFitOptions* options,
                   SphereFit* fit);

// RMS and largest |residual| of a sphere (centre `shift + offset`) over the
// points, the residuals taken on points - shift.
void ResidualStats(const Eigen::Vector3d* points, std::size_t count,
                   const Eigen::Vector3d& shift, const Eigen::Vector3d& offset,
                   double radius, double* rms, double* max_abs);

}  // namespace internal
}  // namespace probecal

#endif  // PROBECAL_SPHERE_FIT_COMMON_H_
