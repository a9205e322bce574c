// The normal matrix J^T J of the calibration problem at its current
// parameters, in the tangent space of each parameter block, with the cost,
// for the covariance (covariance.h).
//
// The pass evaluates the residual blocks itself, on several threads, so that
// no Jacobian of the whole problem is ever stored: only p x p sums. J^T J is
// of the plain Jacobian rows, with or without a loss. Under a robust loss the
// M-estimator's sandwich needs two more sums (RobustSums): with the point's
// objective f(e) = rho(e^2) / 2 (Ceres' cost), its score psi = f'(e) =
// rho' e and curvature psi' = f''(e) = rho' + 2 e^2 rho'', the bread
// sum psi' J^T J (the Gauss-Newton Hessian of the robust cost, rho'' kept:
// Ceres' step corrector sqrt(rho') J drops its sign where rho'' < 0) and the
// meat sum psi^2 J^T J (the scores' outer products).
#ifndef PROBECAL_SRC_CALIBRATION_NORMAL_MATRIX_H_
#define PROBECAL_SRC_CALIBRATION_NORMAL_MATRIX_H_

#include <ceres/ceres.h>

#include <Eigen/Core>
#include <cstddef>
#include <vector>

namespace probecal::internal {

// Where a parameter block's columns sit in the tangent-space Jacobian.
struct BlockColumns {
  const double* block;
  int first_column;
  int ambient_size;  // as Ceres stores it (the quaternion: 4)
  int tangent_size;  // as the covariance counts it (the quaternion: 3)
  // The quaternion's PlusJacobian (4 x 3 row-major) at the block's value;
  // null: the one given to AccumulateNormalMatrix.
  const double* plus_jacobian = nullptr;
};

// The sums of a robust loss' sandwich covariance (covariance.h), over the
// residual blocks; a block without a loss counts as rho(s) = s. Each block
// with a loss holds one residual (sphere_residual.h), so the scalars are per
// point: psi' = rho' + 2 s rho'', psi^2 = rho'^2 s with s = e^2.
// (Without a loss a block holds a batch: its meat term is the batch score's
// outer product.)
struct RobustSums {
  Eigen::MatrixXd bread;  // sum J^T (rho' I + 2 rho'' e e^T) J
  Eigen::MatrixXd meat;   // sum rho'^2 J^T e e^T J
  std::size_t count = 0;  // residual blocks
  double sum_psi_prime = 0.0;
  double sum_psi_prime_squared = 0.0;
  double sum_psi_squared = 0.0;
  double sum_rho_prime = 0.0;
};

// J^T J (tangent space, `p` columns; `columns` lists every parameter block
// of `problem`) and the cost 1/2 sum rho(e^2) at the problem's current
// parameters, one residual block at a time, on `num_threads` threads whose
// sums are added in a fixed order (the result does not depend on the
// scheduling). A block whose ambient and tangent sizes differ is the
// quaternion, mapped to its tangent space by its BlockColumns::plus_jacobian
// or else `plus_jacobian` (its manifold's PlusJacobian at the current
// parameters). `robust` not null: also its
// sums, in the same pass.
void AccumulateNormalMatrix(
    const ceres::Problem& problem, const std::vector<BlockColumns>& columns,
    const Eigen::Matrix<double, 4, 3, Eigen::RowMajor>& plus_jacobian, int p,
    int num_threads, Eigen::MatrixXd* jtj, double* cost,
    RobustSums* robust = nullptr);

}  // namespace probecal::internal

#endif  // PROBECAL_SRC_CALIBRATION_NORMAL_MATRIX_H_
