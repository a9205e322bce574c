// The readable calibration report `probecal calibrate` prints: a model that
// does not fit the data (docs/adequacy.md) and undetermined quantities first
// and loud (docs/physics.md P4), then the calibration with its standard
// deviations, residual statistics and their breakdown by orientation and
// depth, the loss and noise as used, and the solver summary.
#ifndef PROBECAL_CALIBRATION_REPORT_H_
#define PROBECAL_CALIBRATION_REPORT_H_

#include <string>

#include "probecal/calibration/calibration.h"

namespace probecal {

std::string FormatCalibrationReport(const CalibrationResult& result);

}  // namespace probecal

#endif  // PROBECAL_CALIBRATION_REPORT_H_
