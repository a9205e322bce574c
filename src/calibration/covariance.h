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
// residual sigma, or one the caller knows: the Cramer-Rao bound.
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

#include "calibration/problem.h"
#include "probecal/calibration/calibration.h"

namespace probecal::internal {

// At the parameters in `params` (the blocks of `problem`, built by
// BuildProblem with `options` for `n` points of `num_orientations`
// orientations, whose largest deflection is `max_deflection`, mm), fills
// `out` (its undetermined list appended to) and returns the sigma the
// covariance is scaled by. `known_sigma` unset: the residual sigma
// sqrt(2 cost / max(n - num_unknowns, 1)), cost = 1/2 sum rho(e^2); set:
// known_sigma (the Cramer-Rao bound for that noise). `covariance`, if not
// null, receives the parameter covariance in the tangent space (the columns'
// order of problem.h), as scaled.
double FillUncertainty(const CalibrationOptions& options, int num_orientations,
                       std::size_t n, double max_deflection, Parameters* params,
                       ceres::Problem* problem,
                       std::optional<double> known_sigma,
                       CalibrationUncertainty* out,
                       Eigen::MatrixXd* covariance = nullptr);

}  // namespace probecal::internal

#endif  // PROBECAL_SRC_CALIBRATION_COVARIANCE_H_
