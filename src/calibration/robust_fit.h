// The drivers around the fit of all points (calibrate_once.h, or the
// progressive driver, progressive.h) that Calibrate runs: a robust loss'
// scale from the data, and the refit without the outliers.
//
// Loss scale. CalibrationOptions::loss_scale unset with a robust loss: a
// first plain least-squares fit, the robust sigma (1.4826 MAD) of its
// residuals, and the scale 1.345 sigma for Huber or 2.385 sigma for Cauchy
// (each loss' 95% efficiency on Gaussian noise). The MAD holds against a
// minority of outliers that least squares spreads over the other residuals:
// the scale follows the noise, not the outliers. Set: as given.
//
// Exclusion (OutlierOptions::exclude). The fit (with the loss, if any), its
// outliers flagged (evaluate.h FindOutliers), one refit on the points not
// flagged with the same loss and scale; the estimates, sds and the fit's
// sigma are the inliers', every point's residual is under the refit, and
// `outliers` lists the excluded points. The refit is not iterated: the flags
// come from a median and MAD that the outliers barely move, so a second round
// would flag points on the inliers' own Gaussian tail (5 sigma: 6e-7 a point)
// or on the refit's distortion rather than new outliers; with heavy
// contamination that distorts a plain fit, combine exclusion with a robust
// loss so the flags come from a robust fit.
#ifndef PROBECAL_SRC_CALIBRATION_ROBUST_FIT_H_
#define PROBECAL_SRC_CALIBRATION_ROBUST_FIT_H_

#include <vector>

#include "probecal/calibration/calibration.h"
#include "probecal/dataset.h"
#include "probecal/status.h"

namespace probecal::internal {

// The scale of `loss` (not kNone) for residuals `residuals` of a plain fit:
// 1.345 (Huber) or 2.385 (Cauchy) times their 1.4826 MAD, mm, at least
// kMinLossScale.
double LossScaleFromResiduals(LossType loss,
                              const std::vector<double>& residuals);

// The scale below which a loss is not set, mm: exact data have residuals at
// the rounding of their coordinates, and Ceres needs a positive scale.
inline constexpr double kMinLossScale = 1e-9;

// Calibrates `dataset`, which must pass ValidateCalibrationInput with
// `options`: the loss scale, the fit (one solve or progressive) and the
// exclusion as in the file comment; the summary records the loss, its scale
// (0 without a loss), whether it came from the data and the excluded points.
Status CalibrateRobust(const Dataset& dataset,
                       const CalibrationOptions& options,
                       CalibrationResult* result);

}  // namespace probecal::internal

#endif  // PROBECAL_SRC_CALIBRATION_ROBUST_FIT_H_
