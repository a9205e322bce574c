// Uncertainty and identifiability at a set of parameters (docs/physics.md P2,
// P4): the covariance sigma^2 (J^T J)^-1 in the tangent space, the standard
// deviation of every reported quantity, the rank and conditioning of the
// column-scaled Jacobian and the quantities the data do not determine.
//
// The normal matrix (normal_matrix.h) is scaled by each column's effect on a
// measured point (a frame parameter's unit moves a point by up to max |p|;
// lengths are in mm already) and decomposed; directions whose scaled
// singular value is below rank_tolerance of the largest are rank deficient
// and left out of the covariance (its pseudo-inverse). sigma is the fit's
// residual sigma, or one the caller knows: the Cramer-Rao bound. Under a
// robust loss the covariance is the M-estimator's (RobustCovariance), the
// rank and the null directions still those of the plain J^T J.
//
// A problem weighted by the noise (BuildProblem with NoiseOptions given) has
// residuals e_i / sigma_i: its normal matrix is J^T W J, W = diag(sigma_i^-2),
// and its residual "sigma" is sqrt(chi^2 / dof), dimensionless. The
// covariance is then scaled by chi^2 / dof, as the unweighted one by the
// residual variance: the noise's ratio of scale to probe sets the weights,
// its level is checked against the residuals (docs/adequacy.md) rather than
// trusted (known_sigma = 1 takes it as given).
#ifndef PROBECAL_SRC_CALIBRATION_COVARIANCE_H_
#define PROBECAL_SRC_CALIBRATION_COVARIANCE_H_

#include <ceres/ceres.h>

#include <Eigen/Core>
#include <cstddef>
#include <optional>

#include "calibration/normal_matrix.h"
#include "calibration/problem.h"
#include "probecal/calibration/calibration.h"

namespace probecal::internal {

// At the parameters in `params` (the blocks of `problem`, built by
// BuildProblem with `options` for `n` points of `num_orientations`
// orientations, whose largest deflection is `max_deflection`, mm), fills
// `out` (its undetermined list appended to) and returns the sigma the
// covariance is scaled by. `known_sigma` unset: the residual sigma
// sqrt(2 cost / max(n - num_unknowns, 1)), cost = 1/2 sum e^2, or under a
// robust loss its equivalent (RobustCovariance); set: known_sigma (the
// Cramer-Rao bound for that noise, least squares' whatever the loss).
// `covariance`, if not null, receives the parameter covariance in the
// tangent space (the columns' order of problem.h), as scaled.
double FillUncertainty(const CalibrationOptions& options, int num_orientations,
                       std::size_t n, double max_deflection, Parameters* params,
                       ceres::Problem* problem,
                       std::optional<double> known_sigma,
                       CalibrationUncertainty* out,
                       Eigen::MatrixXd* covariance = nullptr);

// The covariance of a robust loss' M-estimate in the column-scaled tangent
// coordinates, from `robust`'s sums (normal_matrix.h) scaled into them, over
// the directions `basis` (orthonormal columns: the rank directions of the
// plain J^T J, squared singular values `information`), into `scaled_cov`;
// returns the residual variance of Huber's form below, K^2 sum psi^2 /
// (N - p) / m^2: the sigma^2 with which plain least squares would report
// about the same sds.
//
// Sandwich (Huber, "Robust statistics" 1981, section 7.6):
//   cov = N / (N - p) B^-1 M B^-1,  B = sum psi' J^T J,  M = sum psi^2 J^T J,
// psi = rho' e and psi' = rho' + 2 e^2 rho'' (normal_matrix.h). Where B is
// not positive definite over the basis (Cauchy's psi' < 0 past its scale, on
// data whose residuals mostly exceed it) the estimate is no local minimum of
// the linearised cost and the sandwich has no meaning: Huber's K^2-corrected
// form of the same estimator takes its place,
//   cov = K^2 [sum psi^2 / (N - p)] / m^2 (J^T J)^-1,
//   m = mean psi',  K = 1 + (p / N) var(psi') / m^2,
// and where even m <= 0, the mean IRLS weight rho' (> 0) stands for m with
// K = 1.
double RobustCovariance(const RobustSums& robust,
                        const Eigen::VectorXd& inv_scale,
                        const Eigen::MatrixXd& basis,
                        const Eigen::VectorXd& information,
                        double rank_tolerance, Eigen::MatrixXd* scaled_cov);

}  // namespace probecal::internal

#endif  // PROBECAL_SRC_CALIBRATION_COVARIANCE_H_
