// The readable calibration report `probecal calibrate` prints: a model that
// does not fit the data (docs/adequacy.md) and undetermined quantities first
// and loud (docs/physics.md P4), then the calibration with its standard
// deviations (with a frame per orientation, each orientation's frame; with
// the quadratic model, Q's entries and its largest effect), residual
// statistics and their breakdown by orientation and depth, the loss and
// noise as used, the model selection of `--model auto` and the solver
// summary.
#ifndef PROBECAL_CALIBRATION_REPORT_H_
#define PROBECAL_CALIBRATION_REPORT_H_

#include <string>

#include "probecal/calibration/calibration.h"

namespace probecal {

std::string FormatCalibrationReport(const CalibrationResult& result);

// The largest second-order displacement |Q m(p)| over deflections of length
// `deflection` (mm) in any direction, mm: what the quadratic terms of
// `frame` add to a point at that depth (0 without them). Searched over 4096
// directions spread evenly on the sphere (relative error below 1e-3).
double LargestQuadraticEffect(const ProbeFrame& frame, double deflection);

}  // namespace probecal

#endif  // PROBECAL_CALIBRATION_REPORT_H_
