// The progressive-subset driver (docs/method.md M6).
//
// Stage j uses 2^j points of each group (the `group` column: one scan-path
// segment), each stage a superset of the previous one, the last stage all
// points; each stage starts from the previous stage's frame and tip radius.
// Orders: `paper` takes the first 2^j points of each group as logged (M6
// literally: on an equally spaced circle they bunch on one short arc);
// `spread` takes them in bit-reversed index order, so every stage covers its
// group evenly. Groups of any size work: a group smaller than 2^j contributes
// all its points. Stages too small to determine the unknowns (fewer points
// than unknowns, an orientation with fewer than 4 points, coplanar points)
// are skipped: nothing can be solved there.
#ifndef PROBECAL_SRC_CALIBRATION_PROGRESSIVE_H_
#define PROBECAL_SRC_CALIBRATION_PROGRESSIVE_H_

#include <cstddef>
#include <vector>

#include "probecal/calibration/calibration.h"

namespace probecal::internal {

// Point indices (dataset order within each stage) of every stage, the last
// being all points.
std::vector<std::vector<std::size_t>> ProgressiveStages(const Dataset& dataset,
                                                        ProgressiveOrder order);

// Calibrates stage by stage (see the file comment), each stage one
// CalibrateOnce; the result is the last stage's, with every stage's summary.
Status CalibrateProgressive(const Dataset& dataset,
                            const CalibrationOptions& options,
                            CalibrationResult* result);

}  // namespace probecal::internal

#endif  // PROBECAL_SRC_CALIBRATION_PROGRESSIVE_H_
