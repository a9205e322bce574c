// Evaluating a calibration on data (docs/method.md M3): the residual of every
// point, the residual statistics and outliers, and each point's angle along
// its scan segment. Calibrate uses these for its own result, so a report or a
// re-evaluation of a saved calibration computes exactly what Calibrate did.
#ifndef PROBECAL_CALIBRATION_EVALUATE_H_
#define PROBECAL_CALIBRATION_EVALUATE_H_

#include <cstddef>
#include <vector>

#include "probecal/calibration/calibration.h"
#include "probecal/dataset.h"
#include "probecal/status.h"

namespace probecal {

// The residual e_i of each point of `dataset` under `parameters` (each
// orientation's frame matrix and tip radius, the offsets, sphere_center and
// sphere_radius), mm, in dataset order, computed exactly as Calibrate computes
// point_residuals. Fails with kInvalidArgument, leaving `residuals`
// untouched, when a point's orientation has no offset in the calibration, the
// dataset's arrays differ in length or a value is not finite.
Status ComputePointResiduals(const Dataset& dataset,
                             const CalibrationParameters& parameters,
                             std::vector<double>* residuals);

// Evaluates `calibration` on `dataset`: replaces its point_residuals,
// residual statistics (count, rms, max_abs, form, rms_inliers) and outliers
// with those of these data (outliers by Calibrate's rule, with
// `options.outliers`; rms_inliers over the points not flagged).
// Everything else, the fit's residuals.sigma and the uncertainty included, is
// left as it is. On
// failure (see ComputePointResiduals) `calibration` is untouched.
Status EvaluateCalibration(const Dataset& dataset,
                           const CalibrationOptions& options,
                           CalibrationResult* calibration);

// The angle of each point along its group, degrees in [-180, 180): the
// azimuth of its tip centre x_i = s_i + A p_i + offset[k_i], taken relative
// to the sphere centre, about the group's circle axis n. n is the direction
// of least variance of the group's centred tip centres (the normal of the
// best-fit plane of a scanned circle), signed so that its largest component
// is positive; the zero of the angle is the machine axis least aligned with
// n, projected onto the circle's plane, and the angle grows right-handed
// about n (for a horizontal circle: from +x towards +y). Groups of fewer than
// three points, or whose points coincide, have no plane: their angles are 0.
// Fails as ComputePointResiduals.
Status ComputeGroupAngles(const Dataset& dataset,
                          const CalibrationParameters& parameters,
                          std::vector<double>* angles_deg);

// Outliers: points whose |e_i - median| exceeds max(sigmas * 1.4826 MAD,
// min_residual) (the floor keeps rounding-level scatter of exact data from
// flagging points). Medians are the upper ones for even counts.
std::vector<std::size_t> FindOutliers(const std::vector<double>& residuals,
                                      double sigmas, double min_residual);

// The median of `residuals` (the upper one for even counts) and their robust
// standard deviation 1.4826 MAD (the median |e_i - median|): the Gaussian
// sigma for Gaussian residuals, unmoved by a minority of outliers. Both 0
// for no residuals.
struct RobustSpread {
  double median = 0.0;
  double sigma = 0.0;
};
RobustSpread ComputeRobustSpread(const std::vector<double>& residuals);

// The rms of `residuals` less the points at `excluded` (sorted indices), mm;
// 0 when none is left.
double RmsExcluding(const std::vector<double>& residuals,
                    const std::vector<std::size_t>& excluded);

}  // namespace probecal

#endif  // PROBECAL_CALIBRATION_EVALUATE_H_
