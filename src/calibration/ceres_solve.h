// The Ceres driver of a calibration (docs/method.md M3): Levenberg-Marquardt
// from the start values, with the rounding-floor stop and the valley
// extrapolation's restarts (stopping_rules.h), reported as a SolverSummary.
#ifndef PROBECAL_SRC_CALIBRATION_CERES_SOLVE_H_
#define PROBECAL_SRC_CALIBRATION_CERES_SOLVE_H_

#include <ceres/ceres.h>

#include "calibration/initial_guess.h"
#include "calibration/problem.h"
#include "probecal/calibration/calibration.h"

namespace probecal::internal {

// Solves `problem` (built by BuildProblem over `sorted` and `params`) from
// the start in `params`, leaving the solution there; fills the solver fields
// of `summary` (solver, iterations, evaluations, costs, message, Ceres'
// report, termination). `start` sizes the rounding floor.
void SolveWithCeres(const CalibrationOptions& options,
                    const SortedPoints& sorted, const StartValues& start,
                    Parameters* params, ceres::Problem* problem,
                    SolverSummary* summary);

}  // namespace probecal::internal

#endif  // PROBECAL_SRC_CALIBRATION_CERES_SOLVE_H_
