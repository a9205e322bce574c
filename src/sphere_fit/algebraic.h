// The algebraic (linear least-squares) sphere fit on a point set's moments:
// AlgebraicSphereFit's result and the geometric fits' start.
#ifndef PROBECAL_SPHERE_FIT_ALGEBRAIC_H_
#define PROBECAL_SPHERE_FIT_ALGEBRAIC_H_

#include <Eigen/Core>

#include "probecal/status.h"
#include "sphere_fit/moments.h"

namespace probecal {
namespace internal {

// The algebraic fit on the centred moments: returns the centre offset from
// m.shift and the radius. Normal equations of |y|^2 = 2 c'.y + d, divided by
// n, with d eliminated:  scatter * c' = (mean_q_y - mean_q * mean_y) / 2.
// Solved on the eigen-decomposition: the scatter is symmetric positive
// definite (ComputeMoments checked its smallest eigenvalue).
Status SolveAlgebraic(const char* caller, const Moments& m,
                      Eigen::Vector3d* offset, double* radius);

}  // namespace internal
}  // namespace probecal

#endif  // PROBECAL_SPHERE_FIT_ALGEBRAIC_H_
