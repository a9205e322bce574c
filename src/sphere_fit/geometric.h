// The geometric (orthogonal-distance) sphere fit by Levenberg-Marquardt:
// FitSphere, and the minimisation FitSphereFixedRadius shares with it.
#ifndef PROBECAL_SPHERE_FIT_GEOMETRIC_H_
#define PROBECAL_SPHERE_FIT_GEOMETRIC_H_

#include <Eigen/Core>
#include <cstddef>
#include <limits>

#include "probecal/sphere_fit.h"
#include "probecal/status.h"

namespace probecal {
namespace internal {

// How a minimisation ended.
enum class Outcome {
  kConverged,     // the step fell below the tolerance
  kNotConverged,  // the iteration limit (or the damping limit) was reached
  kSingular,      // the undamped normal equations are singular
};

struct MinimizeSummary {
  Outcome outcome = Outcome::kNotConverged;
  int iterations = 0;
  double last_step = std::numeric_limits<double>::infinity();  // max |step|
  double rcond = 0.0;  // of the normal matrix, when kSingular
};

// Levenberg-Marquardt on the residuals |(x_i - shift) - c'| - rho, from *p;
// on return *p is the last accepted iterate plus, when converged, the final
// sub-tolerance step. Free radius: p = (c', rho). Fixed radius: p = c'.
MinimizeSummary MinimizeFreeRadius(const Eigen::Vector3d* points,
                                   std::size_t count,
                                   const Eigen::Vector3d& shift,
                                   double step_tolerance, int max_iterations,
                                   Eigen::Vector4d* p);
MinimizeSummary MinimizeFixedRadius(const Eigen::Vector3d* points,
                                    std::size_t count,
                                    const Eigen::Vector3d& shift,
                                    double radius, double step_tolerance,
                                    int max_iterations, Eigen::Vector3d* p);

// Turns a minimisation into a fit and a status. `offset` is the centre less
// shift. Fills *fit unless the normal equations were singular or the result
// is not finite.
Status FinishFit(const char* caller, const Eigen::Vector3d* points,
                 std::size_t count, const Eigen::Vector3d& shift,
                 double step_tolerance, const MinimizeSummary& summary,
                 const Eigen::Vector3d& offset, double radius, SphereFit* fit);

}  // namespace internal
}  // namespace probecal

#endif  // PROBECAL_SPHERE_FIT_GEOMETRIC_H_
