// The SVG report's header: the heading with the verdict badge, the
// calibration table (model, orientation model, radii, sphere center, matrix
// A, unit axes, Q, head offsets, each orientation's own frame) beside its
// standard deviations, the residual statistics and identifiability, the
// solver line, the model selection, and the undetermined quantities with
// their reasons. Every quantity the data do not determine is drawn in red
// (docs/physics.md P4).
#ifndef PROBECAL_SRC_IO_SVG_REPORT_HEADER_H_
#define PROBECAL_SRC_IO_SVG_REPORT_HEADER_H_

#include <cstddef>
#include <string_view>

#include "io/svg_writer.h"
#include "probecal/calibration/calibration.h"
#include "probecal/dataset.h"

namespace probecal::internal {

// Draws the header of `r` (for `dataset`, in `num_groups` groups) from `y`;
// `title` (may be empty) goes under the heading. Returns the y below it.
double DrawReportHeader(Svg* svg, const Dataset& dataset,
                        const CalibrationResult& r, std::size_t num_groups,
                        std::string_view title, double y);

}  // namespace probecal::internal

#endif  // PROBECAL_SRC_IO_SVG_REPORT_HEADER_H_
