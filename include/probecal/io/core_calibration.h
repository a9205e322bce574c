// A calibration as the firmware-safe core holds it: CalibrationParameters
// converted to core::ProbeCalibration, the struct `probecal apply` computes
// with (ProbeCalibration::TipCenter / SurfacePoint). The C header export
// (io/c_header_export.h) checks a calibration the same way.
#ifndef PROBECAL_IO_CORE_CALIBRATION_H_
#define PROBECAL_IO_CORE_CALIBRATION_H_

#include <string>

#include "probecal/calibration/calibration.h"
#include "probecal/core/apply.h"
#include "probecal/dataset.h"
#include "probecal/status.h"

namespace probecal {

// Head orientations a calibration can hold (the dataset's ids 0..1023).
inline constexpr int kMaxCalibrationOrientations = kMaxOrientationId + 1;
// 24 KiB: allocate it, do not put it on a small stack.
using FullProbeCalibration =
    core::ProbeCalibration<double, kMaxCalibrationOrientations>;

// Fills the core's apply struct. Rejects parameters that hold no usable
// calibration: not one frame shared by every orientation (the core holds
// one), non-finite values, a tip radius not positive, no offsets, more than
// kMaxCalibrationOrientations, offsets[0] not zero.
Status ToProbeCalibration(const CalibrationParameters& parameters,
                          FullProbeCalibration* calibration);

namespace internal {

// What ToProbeCalibration rejects, with at most `max_orientations`
// orientations; a message for too many says "the calibration has N head
// orientations; <capacity_note> <max_orientations>".
Status CheckApplicable(const CalibrationParameters& parameters,
                       int max_orientations, const std::string& capacity_note);

}  // namespace internal
}  // namespace probecal

#endif  // PROBECAL_IO_CORE_CALIBRATION_H_
