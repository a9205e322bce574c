// The bias plain least squares takes from probe-reading noise, predicted at
// a fit (CalibrationResult::probe_noise_bias_sd).
//
// A residual carries the probe noise n_p as u_i^T A n_p, of variance
// q^2 |A^T u_i|^2 (q per probe axis; sphere_residual.h). Its expectation
// adds to the cost:
//
//   E[cost(theta)] = 1/2 sum (e_i^0)^2 + 1/2 q^2 sum |A^T u_i|^2,
//
// and the second term pulls the minimiser by about
//   delta = -(J^T J)^+ grad(1/2 q^2 sum |A^T u_i|^2),
// (J^T J)^+ the fit's covariance over sigma^2. Were all the residual noise
// the probe's, q^2 = sigma^2 N / sum |A^T u_i|^2 (q = sigma for an
// orthonormal A). delta grows as q^2 and does not fall with N, while the sds
// fall as sigma / sqrt(N): at large N the bias exceeds the sds.
#ifndef PROBECAL_SRC_CALIBRATION_PROBE_NOISE_BIAS_H_
#define PROBECAL_SRC_CALIBRATION_PROBE_NOISE_BIAS_H_

#include <Eigen/Core>

#include "calibration/problem.h"
#include "probecal/calibration/calibration.h"

namespace probecal::internal {

// At the unweighted fit in `params` (of `sorted`'s points, with `options`),
// whose tangent-space covariance is `covariance` (FillUncertainty) and whose
// sds are in `uncertainty`: the largest |delta| of a matrix entry or the tip
// radius in units of its sd (quantities with a zero sd are left out), 0 when
// there is none.
double ProbeNoiseBiasSd(const CalibrationOptions& options,
                        const SortedPoints& sorted,
                        const Eigen::MatrixXd& covariance,
                        const CalibrationUncertainty& uncertainty,
                        Parameters* params);

}  // namespace probecal::internal

#endif  // PROBECAL_SRC_CALIBRATION_PROBE_NOISE_BIAS_H_
