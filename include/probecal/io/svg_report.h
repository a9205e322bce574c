// The calibration report as a picture (`probecal report`, `calibrate
// --report`): one self-contained SVG file, no scripts, no links, no external
// fonts (generic families only), so it opens the same in a browser, an
// office suite or an archive years later.
//
// Contents, top to bottom:
//  - a header with the calibration (model and orientation model, radii,
//    sphere center, matrix A, unit axes, the quadratic model's Q with its
//    largest effect, head offsets, and with a frame per orientation each
//    orientation's matrix and tip radius) beside its standard deviations,
//    the residual statistics and identifiability, and `--model auto`'s
//    candidates; every quantity the data do not determine is drawn in red
//    and listed with its reason (docs/physics.md P4);
//  - the residual e_i (um) versus the angle along each group, one trace per
//    group (circle), outliers ringed in red;
//  - the residual against the deflection |p| with the mean of each depth
//    band and its +-2 standard-error bar (ModelAdequacy::by_depth);
//  - the mean residual of each head orientation with its +-2 se bar
//    (ModelAdequacy::by_orientation), when the result has them;
//  - a histogram of the residuals with the normal density of the same mean
//    and standard deviation, outliers as red ticks under the axis.
//
// The residual is that of docs/method.md M3:
//
//   e_i = | s_i + A p_i + offset[k_i] - c | - (R + r).
//
// The SVG marks its parts for tools and tests: each group's trace is a
// <g class="trace" data-group="G">, each outlier an element of class
// "outlier" with data-point="I" (its index in the dataset).
#ifndef PROBECAL_IO_SVG_REPORT_H_
#define PROBECAL_IO_SVG_REPORT_H_

#include <string>
#include <string_view>
#include <vector>

#include "probecal/calibration/calibration.h"
#include "probecal/calibration/evaluate.h"
#include "probecal/dataset.h"
#include "probecal/status.h"

namespace probecal {

// The report. `calibration.point_residuals` must hold one residual per point
// of `dataset` (as Calibrate and EvaluateCalibration leave it); without them
// the plots say so and only the header is drawn. `title` (e.g. the input
// file names) is shown under the heading.
std::string CalibrationReportSvg(const Dataset& dataset,
                                 const CalibrationResult& calibration,
                                 std::string_view title = {});

// Writes CalibrationReportSvg(...) to `path`, whole or not at all.
Status WriteCalibrationReportSvg(const std::string& path,
                                 const Dataset& dataset,
                                 const CalibrationResult& calibration,
                                 std::string_view title = {});

}  // namespace probecal

#endif  // PROBECAL_IO_SVG_REPORT_H_
