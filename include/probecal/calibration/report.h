// The readable calibration report `probecal calibrate` prints: undetermined
// quantities first and loud (docs/physics.md P4), then the calibration with its
// standard deviations, residual statistics and the solver summary.
#ifndef PROBECAL_CALIBRATION_REPORT_H_
#define PROBECAL_CALIBRATION_REPORT_H_

#include <string>

#include "probecal/calibration/calibration.h"

namespace probecal {

std::string FormatCalibrationReport(const CalibrationResult& result);

}  // namespace probecal

#endif  // PROBECAL_CALIBRATION_REPORT_H_
