#include "probecal/io/core_calibration.h"

#include <cmath>
#include <cstddef>
#include <string>

#include "probecal/core/probe_model.h"

namespace probecal {
namespace internal {
namespace {

// What the core's Check() refuses of one frame: the shared one (k < 0) or
// orientation k's, as the messages say.
Status CheckFrame(const ProbeFrame& frame, core::ModelType model, int k) {
  const std::string whose = k < 0 ? std::string("the calibration's")
                                  : "orientation " + std::to_string(k) + "'s";
  const std::string matrix =
      (k < 0 ? std::string("the calibration") : whose) + " matrix";
  if (!frame.machine_from_probe.allFinite()) {
    return Status::InvalidArgument(matrix + " is not finite");
  }
  // As the core's Check(): a singular matrix maps some deflection to no
  // movement, which no probe does.
  if (!(core::internal::Determinant<double>(frame.machine_from_probe) != 0.0)) {
    return Status::InvalidArgument(matrix + " is singular (determinant 0)");
  }
  if (!std::isfinite(frame.tip_radius) || !(frame.tip_radius > 0.0)) {
    return Status::InvalidArgument(whose +
                                   " tip radius is not a positive number");
  }
  if (!frame.quadratic.allFinite()) {
    return Status::InvalidArgument(whose + " quadratic terms are not finite");
  }
  if (!core::HasQuadratic(model) && !frame.quadratic.isZero(0.0)) {
    return Status::InvalidArgument(
        whose + " quadratic terms are not zero, but the model (" +
        core::ModelName(model) + ") has none");
  }
  return Status::Ok();
}

}  // namespace

Status CheckApplicable(const CalibrationParameters& parameters,
                       int max_orientations, const std::string& capacity_note) {
  if (parameters.offsets.empty()) {
    return Status::InvalidArgument(
        "the calibration has no orientation (offsets is empty)");
  }
  const std::size_t num_orientations = parameters.offsets.size();
  if (parameters.frames.size() != 1 &&
      parameters.frames.size() != num_orientations) {
    return Status::InvalidArgument(
        "the calibration has " + std::to_string(parameters.frames.size()) +
        " probe frames for " + std::to_string(num_orientations) +
        " orientations; it needs one shared frame or one per orientation");
  }
  if (core::ModelName(parameters.model) == nullptr) {
    return Status::InvalidArgument("the calibration's model is unknown");
  }
  const bool shared = parameters.frames.size() == 1;
  for (std::size_t k = 0; k < parameters.frames.size(); ++k) {
    const Status frame = CheckFrame(parameters.frames[k], parameters.model,
                                    shared ? -1 : static_cast<int>(k));
    if (!frame.ok()) return frame;
  }
  if (num_orientations > static_cast<std::size_t>(max_orientations)) {
    return Status::InvalidArgument(
        "the calibration has " + std::to_string(num_orientations) +
        " head orientations; " + capacity_note + " " +
        std::to_string(max_orientations));
  }
  for (std::size_t k = 0; k < num_orientations; ++k) {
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
  calibration->SetSharedFrame(parameters.frame().machine_from_probe,
                              parameters.frame().tip_radius);
  calibration->num_orientations = static_cast<int>(parameters.offsets.size());
  calibration->has_quadratic = core::HasQuadratic(parameters.model);
  for (std::size_t k = 0; k < parameters.offsets.size(); ++k) {
    const ProbeFrame& frame = parameters.FrameOf(static_cast<int>(k));
    calibration->machine_from_probe[k] = frame.machine_from_probe;
    calibration->tip_radius[k] = frame.tip_radius;
    calibration->quadratic[k] = frame.quadratic;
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
