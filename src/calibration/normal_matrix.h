// The normal matrix J^T J of the calibration problem at its current
// parameters, in the tangent space of each parameter block, with the cost,
// for the covariance (covariance.h).
//
// The pass evaluates the residual blocks itself, on several threads, so that
// no Jacobian of the whole problem is ever stored: only p x p sums. A robust
// loss enters as Ceres' solver sees it, through the corrected Jacobian of
// Triggs et al., "Bundle adjustment - a modern synthesis", section 4.3:
// sqrt(rho') J where rho'' <= 0 (Huber, Cauchy; the loss blocks hold one
// residual, sphere_residual.h).
#ifndef PROBECAL_SRC_CALIBRATION_NORMAL_MATRIX_H_
#define PROBECAL_SRC_CALIBRATION_NORMAL_MATRIX_H_

#include <ceres/ceres.h>

#include <Eigen/Core>
#include <vector>

namespace probecal::internal {

// Where a parameter block's columns sit in the tangent-space Jacobian.
struct BlockColumns {
  const double* block;
  int first_column;
  int ambient_size;  // as Ceres stores it (the quaternion: 4)
  int tangent_size;  // as the covariance counts it (the quaternion: 3)
};

// J^T J (tangent space, `p` columns; `columns` lists every parameter block
// of `problem`) and the cost 1/2 sum rho(e^2) at the problem's current
// parameters, one residual block at a time, on `num_threads` threads whose
// sums are added in a fixed order (the result does not depend on the
// scheduling). A block whose ambient and tangent sizes differ is the
// quaternion, mapped to its tangent space by `plus_jacobian` (its manifold's
// PlusJacobian at the current parameters).
void AccumulateNormalMatrix(
    const ceres::Problem& problem, const std::vector<BlockColumns>& columns,
    const Eigen::Matrix<double, 4, 3, Eigen::RowMajor>& plus_jacobian, int p,
    int num_threads, Eigen::MatrixXd* jtj, double* cost);

}  // namespace probecal::internal

#endif  // PROBECAL_SRC_CALIBRATION_NORMAL_MATRIX_H_
