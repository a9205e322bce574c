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
// About 250 KiB (a matrix, Q, tip radius and offset per orientation):
// allocate it, do not put it on a stack.
using FullProbeCalibration =
    core::ProbeCalibration<double, kMaxCalibrationOrientations>;

// Fills the core's apply struct: each orientation's matrix, tip radius,
// offset and (quadratic model) Q; a shared frame (frames.size() == 1) is
// copied to every orientation. Rejects parameters that hold no usable
// calibration: neither one frame nor one per orientation, non-finite values,
// a singular matrix, a tip radius not positive, second-order terms in a
// model without them, no offsets, more than kMaxCalibrationOrientations,
// offsets[0] not zero.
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
