// One calibration solve on all points of a dataset, with the chosen solver:
// the start values (initial_guess.h), the problem (problem.h), Ceres
// (ceres_solve.h) or the paper's hybrid (simplex_ga_solver.h), the solution
// checked for physical sense, its residuals (evaluate.h) and its uncertainty
// (covariance.h). Calibrate runs it once; the progressive driver
// (progressive.h) once per stage.
#ifndef PROBECAL_SRC_CALIBRATION_CALIBRATE_ONCE_H_
#define PROBECAL_SRC_CALIBRATION_CALIBRATE_ONCE_H_

#include "probecal/calibration/calibration.h"
#include "probecal/dataset.h"
#include "probecal/status.h"

namespace probecal::internal {

// One solve of `dataset`, which must pass ValidateCalibrationInput with
// `options` (whose `progressive` is not read). On a non-OK status `result`
// holds no calibration to use; where a solve ran, its summary says what
// happened. `seed`, if not null, is the start (a previous stage's solution,
// of the options' model and orientation model) in place of the start values
// of initial_guess.h.
Status CalibrateOnce(const Dataset& dataset, const CalibrationOptions& options,
                     CalibrationResult* result,
                     const CalibrationParameters* seed = nullptr);

}  // namespace probecal::internal

#endif  // PROBECAL_SRC_CALIBRATION_CALIBRATE_ONCE_H_
