// The first pass of every cold sphere fit: the points are checked (count,
// finiteness, shape) and their moments about their mean taken, so that the
// fits' sums lose no digits to points far from the origin.
#ifndef PROBECAL_SPHERE_FIT_MOMENTS_H_
#define PROBECAL_SPHERE_FIT_MOMENTS_H_

#include <Eigen/Core>
#include <cstddef>

#include "probecal/status.h"

namespace probecal {
namespace internal {

// Which fit the points are for: it sets what their shape must be.
enum class FitKind {
  kSphere,           // centre and radius: >= 4 points, not coplanar
  kFixedAlgebraic,   // fixed radius from the algebraic start: as kSphere
  kFixedGivenStart,  // fixed radius from a given centre: >= 3, not collinear
};

// The points' first and second moments about a shift near their mean.
struct Moments {
  Eigen::Vector3d shift;  // the mean as computed; the solve's origin
  double scale = 0.0;     // max |coordinate|, mm
  // The rest on y_i = x_i - shift, each divided by n.
  Eigen::Vector3d mean_y;    // ~0 up to rounding of the shift
  Eigen::Matrix3d scatter;   // sum (y - mean_y)(y - mean_y)^T / n
  Eigen::Vector3d mean_q_y;  // sum |y|^2 y / n
  double mean_q = 0.0;       // sum |y|^2 / n
  // The scatter's eigen-decomposition, eigenvalues ascending.
  Eigen::Vector3d eigenvalues;
  Eigen::Matrix3d eigenvectors;
};

// Two passes: validation, sum and scale; then the centred moments. Checks
// count, finiteness and shape for `kind` (kSphereFitMinAbsoluteSpread,
// kSphereFitMinRelativeSpread); `caller` prefixes messages. kInvalidArgument
// for points that cannot determine the fit.
Status ComputeMoments(const char* caller, const Eigen::Vector3d* points,
                      std::size_t count, FitKind kind, Moments* m);

}  // namespace internal
}  // namespace probecal

#endif  // PROBECAL_SPHERE_FIT_MOMENTS_H_
