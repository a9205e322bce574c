// The loss scale from the data and the refit without the outliers (see
// robust_fit.h).
#include "calibration/robust_fit.h"

#include <algorithm>
#include <cstddef>
#include <string>
#include <utility>

#include "calibration/calibrate_once.h"
#include "calibration/problem.h"
#include "calibration/progressive.h"
#include "probecal/calibration/evaluate.h"

namespace probecal::internal {
namespace {

// The 95%-efficiency tuning constants on Gaussian noise, in robust sigmas.
constexpr double kHuberTuning = 1.345;
constexpr double kCauchyTuning = 2.385;

// One fit of all of `dataset`: progressive or one solve, as `options` say.
Status Fit(const Dataset& dataset, const CalibrationOptions& options,
           CalibrationResult* result) {
  if (options.progressive != ProgressiveOrder::kNone) {
    return CalibrateProgressive(dataset, options, result);
  }
  return CalibrateOnce(dataset, options, result);
}

// The loss as used, into `summary`.
void RecordLoss(const CalibrationOptions& fit_options, bool from_data,
                SolverSummary* summary) {
  summary->loss = fit_options.loss;
  summary->loss_scale = fit_options.loss == LossType::kNone
                            ? 0.0
                            : fit_options.loss_scale.value_or(0.0);
  summary->loss_scale_from_data = from_data;
}

}  // namespace

double LossScaleFromResiduals(LossType loss,
                              const std::vector<double>& residuals) {
  const double tuning = loss == LossType::kCauchy ? kCauchyTuning
                                                  : kHuberTuning;
  return std::max(tuning * ComputeRobustSpread(residuals).sigma,
                  kMinLossScale);
}

Status CalibrateRobust(const Dataset& dataset,
                       const CalibrationOptions& options,
                       CalibrationResult* result) {
  Status status;
  CalibrationOptions fit_options = options;
  const bool scale_from_data =
      options.loss != LossType::kNone && !options.loss_scale.has_value();
  if (scale_from_data) {
    CalibrationOptions plain = options;
    plain.loss = LossType::kNone;
    CalibrationResult first;
    status = Fit(dataset, plain, &first);
    if (!status.ok()) {
      RecordLoss(plain, false, &first.summary);
      *result = std::move(first);
      return Status(status.code(),
                    "the plain fit for the loss scale: " + status.message());
    }
    fit_options.loss_scale =
        LossScaleFromResiduals(options.loss, first.point_residuals);
  }

  CalibrationResult fit;
  status = Fit(dataset, fit_options, &fit);
  RecordLoss(fit_options, scale_from_data, &fit.summary);
  if (!status.ok() || !options.outliers.exclude || fit.outliers.empty()) {
    *result = std::move(fit);
    return status;
  }

  // Refit on the points not flagged.
  const std::vector<std::size_t> flagged = fit.outliers;
  std::vector<std::size_t> inliers;
  inliers.reserve(dataset.size() - flagged.size());
  for (std::size_t i = 0, next = 0; i < dataset.size(); ++i) {
    if (next < flagged.size() && flagged[next] == i) {
      ++next;
    } else {
      inliers.push_back(i);
    }
  }
  const Dataset kept = dataset.Select(inliers);
  const std::string excluding =
      "excluding the " + std::to_string(flagged.size()) + " outliers leaves ";
  // Every orientation keeps its offset's sphere (4 points): one left without
  // points would drop out of the refit and its points out of the result.
  std::vector<std::size_t> per_orientation(NumOrientations(dataset), 0);
  for (int k : kept.orientation) ++per_orientation[k];
  for (std::size_t k = 0; k < per_orientation.size(); ++k) {
    if (per_orientation[k] < 4) {
      *result = std::move(fit);
      return Status::InvalidArgument(
          excluding + "orientation " + std::to_string(k) + " with " +
          std::to_string(per_orientation[k]) +
          " points (at least 4 needed); calibrate without excluding them");
    }
  }
  status = ValidateCalibrationInput(kept, fit_options);
  if (!status.ok()) {
    *result = std::move(fit);
    return Status::InvalidArgument(excluding +
                                   "too few points: " + status.message());
  }
  CalibrationResult refit;
  status = Fit(kept, fit_options, &refit);
  RecordLoss(fit_options, scale_from_data, &refit.summary);
  refit.summary.excluded_points = flagged.size();
  if (status.ok()) {
    // Every point's residual under the refit; the outliers stay the points
    // excluded.
    status = EvaluateCalibration(dataset, options, &refit);
    refit.outliers = flagged;
    refit.residuals.rms_inliers =
        RmsExcluding(refit.point_residuals, flagged);
    refit.max_deflection = MaxDeflection(dataset);
  }
  *result = std::move(refit);
  return status;
}

}  // namespace probecal::internal
