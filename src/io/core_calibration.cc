#include "probecal/io/core_calibration.h"

#include <cmath>
#include <cstddef>
#include <string>

#include "probecal/core/probe_model.h"

namespace probecal {
namespace internal {

Status CheckApplicable(const CalibrationParameters& parameters,
                       int max_orientations, const std::string& capacity_note) {
  if (parameters.frames.size() != 1) {
    return Status::InvalidArgument(
        "the calibration has " + std::to_string(parameters.frames.size()) +
        " probe frames; the core holds one, shared by every orientation");
  }
  const ProbeFrame& frame = parameters.frame();
  if (!frame.machine_from_probe.allFinite()) {
    return Status::InvalidArgument("the calibration matrix is not finite");
  }
  // As the core's Check(): a singular matrix maps some deflection to no
  // movement, which no probe does.
  if (!(core::internal::Determinant<double>(frame.machine_from_probe) != 0.0)) {
    return Status::InvalidArgument(
        "the calibration matrix is singular (determinant 0)");
  }
  if (!std::isfinite(frame.tip_radius) || !(frame.tip_radius > 0.0)) {
    return Status::InvalidArgument(
        "the calibration's tip radius is not a positive number");
  }
  if (parameters.offsets.empty()) {
    return Status::InvalidArgument(
        "the calibration has no orientation (offsets is empty)");
  }
  if (parameters.offsets.size() > static_cast<std::size_t>(max_orientations)) {
    return Status::InvalidArgument("the calibration has " +
                                   std::to_string(parameters.offsets.size()) +
                                   " head orientations; " + capacity_note +
                                   " " + std::to_string(max_orientations));
  }
  for (std::size_t k = 0; k < parameters.offsets.size(); ++k) {
    if (!parameters.offsets[k].allFinite()) {
      return Status::InvalidArgument("the offset of orientation " +
                                     std::to_string(k) + " is not finite");
    }
  }
  if (parameters.offsets[0] != Eigen::Vector3d::Zero()) {
    return Status::InvalidArgument(
        "the reference orientation's offset (offsets[0]) is not zero");
  }
  return Status::Ok();
}

}  // namespace internal

Status ToProbeCalibration(const CalibrationParameters& parameters,
                          FullProbeCalibration* calibration) {
  if (calibration == nullptr) {
    return Status::InvalidArgument("ToProbeCalibration: calibration is null");
  }
  const Status status = internal::CheckApplicable(
      parameters, kMaxCalibrationOrientations, "a calibration holds at most");
  if (!status.ok()) return status;
  calibration->SetIdentity();
  calibration->machine_from_probe = parameters.frame().machine_from_probe;
  calibration->tip_radius = parameters.frame().tip_radius;
  calibration->num_orientations = static_cast<int>(parameters.offsets.size());
  for (std::size_t k = 0; k < parameters.offsets.size(); ++k) {
    calibration->offset_in_machine[k] = parameters.offsets[k];
  }
  // What firmware checks once after loading: nothing above may let through
  // what it refuses.
  const core::CoreStatus check = calibration->Check();
  if (check != core::CoreStatus::kOk) {
    return Status::InvalidArgument(std::string("the calibration fails the "
                                               "core's check: ") +
                                   core::CoreStatusName(check));
  }
  return Status::Ok();
}

}  // namespace probecal
