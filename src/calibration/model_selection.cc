#include "probecal/calibration/model_selection.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "probecal/core/probe_model.h"

namespace probecal {
namespace {

constexpr core::ModelType kModels[] = {core::ModelType::kRigid,
                                       core::ModelType::kLinear,
                                       core::ModelType::kQuadratic};

// Frame parameters of a candidate for `num_orientations` orientations: what
// orders the candidates from the simplest.
int FrameParameters(const ModelCandidate& c, int num_orientations) {
  return core::DegreesOfFreedom(c.model) *
         (HasFramePerOrientation(c.orientations) ? num_orientations : 1);
}

int NumOrientations(const Dataset& dataset) {
  int max_id = 0;
  for (const int k : dataset.orientation) max_id = std::max(max_id, k);
  return max_id + 1;
}

// The stage of the choice a candidate enters at: 0 solved and adequate;
// 1 solved; 2 not solved. Whether every quantity is determined is reported,
// not a gate: BIC already charges each unknown, and a model whose extra
// terms are known only to a few um (the quadratic's Q on a short range) can
// still be the one the data need.
int Rank(const ModelCandidate& c) {
  if (!c.solved) return 2;
  return c.adequate ? 0 : 1;
}

}  // namespace

std::vector<ModelCandidate> ModelCandidates(const Dataset& dataset,
                                            const CalibrationOptions& base) {
  const int num_orientations = NumOrientations(dataset);
  std::vector<OrientationModel> orientation_models;
  if (base.orientations != OrientationModel::kOffset) {
    // Asked for: frame or tip only.
    orientation_models = {base.orientations};
  } else if (num_orientations > 1) {
    orientation_models = {OrientationModel::kOffset, OrientationModel::kFrame,
                          OrientationModel::kTip};
  } else {
    orientation_models = {OrientationModel::kOffset};
  }
  std::vector<ModelCandidate> candidates;
  for (const OrientationModel orientations : orientation_models) {
    for (const core::ModelType model : kModels) {
      ModelCandidate c;
      c.model = model;
      c.orientations = orientations;
      candidates.push_back(c);
    }
  }
  std::stable_sort(candidates.begin(), candidates.end(),
                   [&](const ModelCandidate& a, const ModelCandidate& b) {
                     return FrameParameters(a, num_orientations) <
                            FrameParameters(b, num_orientations);
                   });
  return candidates;
}

double BayesianInformationCriterion(const CalibrationResult& fit) {
  const double unknowns = fit.uncertainty.num_unknowns;
  if (fit.summary.noise_weighted) {
    // final_cost = chi^2 / 2 of the weighted problem.
    const double n = static_cast<double>(fit.residuals.count -
                                         fit.summary.excluded_points);
    if (!(n > unknowns)) return std::numeric_limits<double>::infinity();
    return 2.0 * fit.summary.final_cost + unknowns * std::log(n);
  }
  // The points the Gaussian likelihood describes: all of them, or without
  // the outliers when the fit left them out or down-weighted them.
  const bool without_outliers =
      fit.summary.excluded_points > 0 || fit.summary.loss != LossType::kNone;
  std::vector<bool> outlier(fit.point_residuals.size(), false);
  if (without_outliers) {
    for (const std::size_t i : fit.outliers) {
      if (i < outlier.size()) outlier[i] = true;
    }
  }
  double rss = 0.0;
  double n = 0.0;
  for (std::size_t i = 0; i < fit.point_residuals.size(); ++i) {
    if (outlier[i]) continue;
    rss += fit.point_residuals[i] * fit.point_residuals[i];
    n += 1.0;
  }
  if (!(n > unknowns) || !std::isfinite(rss)) {
    return std::numeric_limits<double>::infinity();
  }
  // Exact data (rss 0) give -infinity for every model that fits them: the
  // unknowns' penalty then still orders them.
  const double floor = std::numeric_limits<double>::min();
  return n * std::log(std::max(rss / n, floor)) + unknowns * std::log(n);
}

Status SelectModel(const Dataset& dataset, const CalibrationOptions& base,
                   CalibrationResult* result) {
  if (result == nullptr) {
    return Status::InvalidArgument("SelectModel: result is null");
  }
  if (base.loss != LossType::kNone || base.outliers.exclude) {
    // Each candidate would down-weight or drop its own outliers, so their
    // likelihoods would be of different points.
    return Status::InvalidArgument(
        "--model auto compares the candidates on the same points: it takes "
        "no robust loss and no --exclude-outliers (remove the outliers from "
        "the file, or choose the model)");
  }
  std::vector<ModelCandidate> candidates = ModelCandidates(dataset, base);
  {
    // Bad input is the input's fault whatever the model: checked once, for
    // the simplest candidate.
    CalibrationOptions simplest = base;
    simplest.model = candidates.front().model;
    simplest.orientations = candidates.front().orientations;
    const Status status = ValidateCalibrationInput(dataset, simplest);
    if (!status.ok()) return status;
  }
  std::vector<CalibrationResult> fits(candidates.size());
  Status first_failure;
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    ModelCandidate& c = candidates[i];
    CalibrationOptions options = base;
    options.model = c.model;
    options.orientations = c.orientations;
    const Status status = Calibrate(dataset, options, &fits[i]);
    c.solved = status.ok();
    if (!c.solved) {
      c.message = status.message();
      if (first_failure.ok()) first_failure = status;
      c.sigma = std::numeric_limits<double>::quiet_NaN();
      c.criterion = std::numeric_limits<double>::quiet_NaN();
      continue;
    }
    const CalibrationResult& fit = fits[i];
    c.unknowns = fit.uncertainty.num_unknowns;
    c.sigma = fit.residuals.sigma;
    c.criterion = BayesianInformationCriterion(fit);
    c.adequate = fit.adequacy.adequate;
    c.determined = fit.uncertainty.determined;
  }
  int chosen = -1;
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    const ModelCandidate& c = candidates[i];
    if (!c.solved) continue;
    if (chosen < 0) {
      chosen = static_cast<int>(i);
      continue;
    }
    const ModelCandidate& best = candidates[static_cast<std::size_t>(chosen)];
    // Ties (equal stage and BIC) keep the simpler, earlier candidate.
    if (Rank(c) < Rank(best) ||
        (Rank(c) == Rank(best) && c.criterion < best.criterion)) {
      chosen = static_cast<int>(i);
    }
  }
  if (chosen < 0) {
    return Status(first_failure.code(),
                  "--model auto: no candidate model could be fitted; the "
                  "first failure: " +
                      first_failure.message());
  }
  static constexpr const char* kCriteria[] = {
      "least BIC among the candidates that solved and pass every adequacy "
      "check (docs/model_selection.md)",
      "no candidate passes every adequacy check: least BIC among those "
      "solved (docs/model_selection.md)"};
  ModelSelection selection;
  selection.used = true;
  selection.criterion =
      kCriteria[Rank(candidates[static_cast<std::size_t>(chosen)])];
  selection.candidates = std::move(candidates);
  selection.chosen = chosen;
  *result = std::move(fits[static_cast<std::size_t>(chosen)]);
  result->model_selection = std::move(selection);
  return Status::Ok();
}

}  // namespace probecal
