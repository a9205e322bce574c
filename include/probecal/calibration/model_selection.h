// `probecal calibrate --model auto`: the model the data need
// (docs/model_selection.md). Fits each candidate with Calibrate and keeps
// the one of least BIC among those that solve, are determined and pass
// every adequacy check (docs/adequacy.md).
//
// Candidates: the rigid, linear and quadratic frame models; with several
// head orientations each with the offset and the frame orientation models
// (with base.orientations == kTip: the tip model only, as a star stylus'
// tips are different balls by construction).
//
// Criterion: BIC = N ln(RSS / N) + u ln N, N the points the fit used, RSS
// their sum of squared residuals and u the problem's unknowns; with the
// noise given (NoiseOptions), chi^2 + u ln N, chi^2 the weighted residuals'
// sum of squares. BIC compares nested and non-nested candidates alike
// (linear with a frame per orientation against quadratic with one frame) and
// is consistent: the probability that it picks a larger model than the
// data's tends to 0 as N grows, where AIC keeps a fixed chance of choosing a
// needless one.
#ifndef PROBECAL_CALIBRATION_MODEL_SELECTION_H_
#define PROBECAL_CALIBRATION_MODEL_SELECTION_H_

#include <vector>

#include "probecal/calibration/calibration.h"
#include "probecal/dataset.h"
#include "probecal/status.h"

namespace probecal {

// The candidates SelectModel fits for `dataset` and `base`, simplest
// (fewest frame parameters) first; `unknowns` is left 0.
std::vector<ModelCandidate> ModelCandidates(const Dataset& dataset,
                                            const CalibrationOptions& base);

// The BIC of a fit (see above), +infinity when it has no points beyond its
// unknowns or no residuals.
double BayesianInformationCriterion(const CalibrationResult& fit);

// Fits every candidate with base's other options and fills `result` with the
// chosen one's calibration and result->model_selection with the comparison.
// The choice: least BIC among the candidates that solved, are determined and
// adequate; failing that among those solved and determined; failing that
// among those solved. An error when the input is bad (as
// ValidateCalibrationInput) or no candidate solved (the first failure's
// status, its message prefixed).
Status SelectModel(const Dataset& dataset, const CalibrationOptions& base,
                   CalibrationResult* result);

}  // namespace probecal

#endif  // PROBECAL_CALIBRATION_MODEL_SELECTION_H_
