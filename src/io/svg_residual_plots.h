// The SVG report's residual panels, with the residual e_i in micrometres:
//  - e_i versus the angle along each group, one trace per group (a dense
//    group as its per-pixel envelope), outliers ringed in red or, beyond the
//    range, a red triangle at the edge; a legend of the groups (beside the
//    plot, or in columns under it when there are more than fit beside);
//  - e_i versus the deflection |p| with the mean of each depth band
//    (ModelAdequacy::by_depth) and its +-2 standard-error bar;
//  - the mean residual of each head orientation with its +-2 se bar;
//  - a histogram of the residuals with the normal density of the inliers'
//    mean and standard deviation, outliers as red ticks under the axis.
#ifndef PROBECAL_SRC_IO_SVG_RESIDUAL_PLOTS_H_
#define PROBECAL_SRC_IO_SVG_RESIDUAL_PLOTS_H_

#include <cstddef>
#include <vector>

#include "io/svg_writer.h"
#include "probecal/calibration/calibration.h"
#include "probecal/dataset.h"

namespace probecal::internal {

// One group of the dataset as a trace.
struct ResidualGroup {
  int id = 0;
  std::vector<std::size_t> points;  // dataset indices, sorted by angle
  double rms = 0.0;                 // mm
};

// Residual versus angle from `y`: `angles` (degrees, one per point, as
// ComputeGroupAngles gives them), `is_outlier` one per point, the y axis
// from -range_um to range_um with ticks every step_um. Each trace is a
// <g class="trace" data-group="G">, each outlier an element of class
// "outlier" with data-point="I". Returns the y below it.
double DrawResidualAnglePlot(Svg* svg, const Dataset& dataset,
                             const CalibrationResult& r,
                             const std::vector<double>& angles,
                             const std::vector<ResidualGroup>& groups,
                             const std::vector<bool>& is_outlier,
                             double range_um, double step_um, double y);

// The residual against the deflection |p| from `y` (y axis as the angle
// plot's), outliers left out; each of r.adequacy.by_depth as a
// <g class="depth-band" data-band="B">: its mean over its |p| range and a
// +-2 se bar. Returns the y below it.
double DrawResidualDepthPlot(Svg* svg, const Dataset& dataset,
                             const CalibrationResult& r,
                             const std::vector<bool>& is_outlier,
                             double range_um, double step_um, double y);

// r.adequacy.by_orientation's means with +-2 se bars from `y`, each a
// <g class="orientation-mean" data-orientation="K">; nothing without them.
// Returns the y below it.
double DrawOrientationMeans(Svg* svg, const CalibrationResult& r, double y);

// The histogram of r.point_residuals from `y`, over -range_um to range_um
// (x ticks every step_um, as the angle plot's y ticks). Returns the y below
// it.
double DrawResidualHistogram(Svg* svg, const CalibrationResult& r,
                             const std::vector<bool>& is_outlier,
                             double range_um, double step_um, double y);

}  // namespace probecal::internal

#endif  // PROBECAL_SRC_IO_SVG_RESIDUAL_PLOTS_H_
