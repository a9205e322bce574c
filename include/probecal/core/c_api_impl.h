// Definitions of the C API (c_api.h) on the C++ core. Include this in exactly
// one C++ translation unit (probecal::core_c does). It maps the C structs'
// arrays with Eigen::Map and calls the same templates as everything else, so
// C firmware and the C++ library compute identical results.
#ifndef PROBECAL_CORE_C_API_IMPL_H_
#define PROBECAL_CORE_C_API_IMPL_H_

#include <Eigen/Core>

#include "probecal/core/apply.h"
#include "probecal/core/c_api.h"
#include "probecal/core/types.h"

namespace probecal {
namespace core {
namespace c_api_internal {

static_assert(PROBECAL_C_MAX_ORIENTATIONS == kDefaultMaxOrientations,
              "C and C++ orientation capacities agree");

template <typename T, typename Calibration>
inline int TipAndDeflection(const Calibration* calibration, const T* scale,
                            const T* deflection, int orientation,
                            Vector3<T>* tip,
                            Vector3<T>* deflection_in_machine) {
  if (calibration == nullptr || scale == nullptr || deflection == nullptr) {
    return static_cast<int>(CoreStatus::kInvalidArgument);
  }
  if (calibration->num_orientations < 1 ||
      calibration->num_orientations > PROBECAL_C_MAX_ORIENTATIONS) {
    return static_cast<int>(CoreStatus::kInvalidArgument);
  }
  if (orientation < 0 || orientation >= calibration->num_orientations) {
    return static_cast<int>(CoreStatus::kBadOrientation);
  }
  const Eigen::Map<const Eigen::Matrix<T, 3, 3, Eigen::RowMajor>>
      machine_from_probe(calibration->machine_from_probe);
  const Eigen::Map<const Vector3<T>> scale_in_machine(scale);
  const Eigen::Map<const Vector3<T>> deflection_in_probe(deflection);
  *deflection_in_machine = machine_from_probe * deflection_in_probe;
  *tip =
      TipInMachine(machine_from_probe, scale_in_machine, deflection_in_probe);
  if (orientation > 0) {
    *tip += Eigen::Map<const Vector3<T>>(
        calibration->offset_in_machine[orientation]);
  }
  return AllFinite(*tip) ? static_cast<int>(CoreStatus::kOk)
                         : static_cast<int>(CoreStatus::kNonFinite);
}

template <typename T, typename Calibration>
inline int TipCentre(const Calibration* calibration, const T* scale,
                     const T* deflection, int orientation, T* tip_out) {
  if (tip_out == nullptr) return static_cast<int>(CoreStatus::kInvalidArgument);
  Vector3<T> tip, deflection_in_machine;
  const int status =
      TipAndDeflection(calibration, scale, deflection, orientation, &tip,
                       &deflection_in_machine);
  if (status != 0) return status;
  Eigen::Map<Vector3<T>> out(tip_out);
  out = tip;
  return status;
}

template <typename T, typename Calibration>
inline int SurfacePoint(const Calibration* calibration, const T* scale,
                        const T* deflection, int orientation, T min_deflection,
                        T* surface_out, T* tip_out) {
  if (surface_out == nullptr) {
    return static_cast<int>(CoreStatus::kInvalidArgument);
  }
  Vector3<T> tip, deflection_in_machine;
  const int status =
      TipAndDeflection(calibration, scale, deflection, orientation, &tip,
                       &deflection_in_machine);
  if (status != 0) return status;
  if (tip_out != nullptr) {
    Eigen::Map<Vector3<T>> out(tip_out);
    out = tip;
  }
  Vector3<T> surface;
  const CoreStatus surface_status =
      SurfaceFromTip(tip, deflection_in_machine, T(calibration->tip_radius),
                     min_deflection, &surface);
  if (surface_status == CoreStatus::kOk) {
    Eigen::Map<Vector3<T>> out(surface_out);
    out = surface;
  }
  return static_cast<int>(surface_status);
}

}  // namespace c_api_internal
}  // namespace core
}  // namespace probecal

extern "C" {

int probecal_tip_centre(const probecal_calibration* calibration,
                        const double scale_in_machine[3],
                        const double deflection_in_probe[3], int orientation,
                        double tip_in_machine[3]) {
  return probecal::core::c_api_internal::TipCentre(
      calibration, scale_in_machine, deflection_in_probe, orientation,
      tip_in_machine);
}

int probecal_tip_centre_f(const probecal_calibration_f* calibration,
                          const float scale_in_machine[3],
                          const float deflection_in_probe[3], int orientation,
                          float tip_in_machine[3]) {
  return probecal::core::c_api_internal::TipCentre(
      calibration, scale_in_machine, deflection_in_probe, orientation,
      tip_in_machine);
}

int probecal_surface_point(const probecal_calibration* calibration,
                           const double scale_in_machine[3],
                           const double deflection_in_probe[3], int orientation,
                           double min_deflection, double surface_in_machine[3],
                           double tip_in_machine[3]) {
  return probecal::core::c_api_internal::SurfacePoint(
      calibration, scale_in_machine, deflection_in_probe, orientation,
      min_deflection, surface_in_machine, tip_in_machine);
}

int probecal_surface_point_f(const probecal_calibration_f* calibration,
                             const float scale_in_machine[3],
                             const float deflection_in_probe[3],
                             int orientation, float min_deflection,
                             float surface_in_machine[3],
                             float tip_in_machine[3]) {
  return probecal::core::c_api_internal::SurfacePoint(
      calibration, scale_in_machine, deflection_in_probe, orientation,
      min_deflection, surface_in_machine, tip_in_machine);
}

const char* probecal_status_string(int status) {
  if (status < 0 ||
      status > static_cast<int>(probecal::core::CoreStatus::kInvalidArgument)) {
    return "unknown status";
  }
  return probecal::core::CoreStatusName(
      static_cast<probecal::core::CoreStatus>(status));
}

}  // extern "C"

#endif  // PROBECAL_CORE_C_API_IMPL_H_
