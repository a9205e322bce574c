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
namespace internal {

static_assert(PROBECAL_C_MAX_ORIENTATIONS == kDefaultMaxOrientations,
              "C and C++ orientation capacities agree");

// The calibration's matrix (converted from row-major) and the orientation's
// offset, after checking the struct and the orientation.
template <typename T, typename Calibration>
inline int Unpack(const Calibration* calibration, int orientation,
                  Matrix3<T>* machine_from_probe, Vector3<T>* offset) {
  if (calibration == nullptr) {
    return static_cast<int>(CoreStatus::kInvalidArgument);
  }
  if (calibration->num_orientations < 1 ||
      calibration->num_orientations > PROBECAL_C_MAX_ORIENTATIONS) {
    return static_cast<int>(CoreStatus::kInvalidArgument);
  }
  if (orientation < 0 || orientation >= calibration->num_orientations) {
    return static_cast<int>(CoreStatus::kBadOrientation);
  }
  *machine_from_probe =
      Eigen::Map<const Eigen::Matrix<T, 3, 3, Eigen::RowMajor>>(
          calibration->machine_from_probe);
  *offset =
      Eigen::Map<const Vector3<T>>(calibration->offset_in_machine[orientation]);
  return static_cast<int>(CoreStatus::kOk);
}

template <typename T, typename Calibration>
inline int TipCenters(const Calibration* calibration, const T* scale,
                      const T* deflection, int count, int orientation,
                      T* tip_out, int* first_invalid) {
  if (first_invalid != nullptr) *first_invalid = -1;
  Matrix3<T> a;
  Vector3<T> offset;
  const int status = Unpack(calibration, orientation, &a, &offset);
  if (status != 0) return status;
  BatchReport report;
  const CoreStatus result =
      TipCentersInMachine<T>(a, orientation > 0 ? &offset : nullptr, scale,
                             deflection, count, tip_out, &report);
  if (first_invalid != nullptr) *first_invalid = report.first_non_finite;
  return static_cast<int>(result);
}

template <typename T, typename Calibration>
inline int SurfacePoints(const Calibration* calibration, const T* scale,
                         const T* deflection, int count, int orientation,
                         T min_deflection, T* surface_out, T* tip_out,
                         unsigned char* defined, int* first_invalid) {
  if (first_invalid != nullptr) *first_invalid = -1;
  Matrix3<T> a;
  Vector3<T> offset;
  const int status = Unpack(calibration, orientation, &a, &offset);
  if (status != 0) return status;
  BatchReport report;
  const CoreStatus result = SurfacePointsInMachine<T>(
      a, orientation > 0 ? &offset : nullptr, T(calibration->tip_radius), scale,
      deflection, count, min_deflection, surface_out, tip_out, defined,
      &report);
  if (first_invalid != nullptr) {
    *first_invalid = result == CoreStatus::kNonFinite ? report.first_non_finite
                                                      : report.first_undefined;
  }
  return static_cast<int>(result);
}

// The per-reading functions: a batch of one into locals, written out only
// when valid (the surface point also when the direction is undefined: then
// the tip alone).
template <typename T, typename Calibration>
inline int TipCenter(const Calibration* calibration, const T* scale,
                     const T* deflection, int orientation, T* tip_out) {
  if (tip_out == nullptr) return static_cast<int>(CoreStatus::kInvalidArgument);
  Vector3<T> tip;
  const int status = TipCenters(calibration, scale, deflection, 1, orientation,
                                tip.data(), nullptr);
  if (status == 0) Eigen::Map<Vector3<T>>{tip_out} = tip;
  return status;
}

template <typename T, typename Calibration>
inline int SurfacePoint(const Calibration* calibration, const T* scale,
                        const T* deflection, int orientation, T min_deflection,
                        T* surface_out, T* tip_out) {
  if (surface_out == nullptr) {
    return static_cast<int>(CoreStatus::kInvalidArgument);
  }
  Vector3<T> surface, tip;
  const int status = SurfacePoints(calibration, scale, deflection, 1,
                                   orientation, min_deflection, surface.data(),
                                   tip.data(), nullptr, nullptr);
  const bool tip_valid =
      status == 0 ||
      status == static_cast<int>(CoreStatus::kUndefinedDirection);
  if (tip_valid && tip_out != nullptr) Eigen::Map<Vector3<T>>{tip_out} = tip;
  if (status == 0) Eigen::Map<Vector3<T>>{surface_out} = surface;
  return status;
}

}  // namespace internal
}  // namespace core
}  // namespace probecal

// The one definition of each C function: this header is made to be included
// in exactly one translation unit (see the top).
// NOLINTBEGIN(misc-definitions-in-headers)
extern "C" {

int probecal_tip_center(const probecal_calibration* calibration,
                        const double scale_in_machine[3],
                        const double deflection_in_probe[3], int orientation,
                        double tip_in_machine[3]) {
  return probecal::core::internal::TipCenter(
      calibration, scale_in_machine, deflection_in_probe, orientation,
      tip_in_machine);
}

int probecal_tip_center_f(const probecal_calibration_f* calibration,
                          const float scale_in_machine[3],
                          const float deflection_in_probe[3], int orientation,
                          float tip_in_machine[3]) {
  return probecal::core::internal::TipCenter(
      calibration, scale_in_machine, deflection_in_probe, orientation,
      tip_in_machine);
}

int probecal_surface_point(const probecal_calibration* calibration,
                           const double scale_in_machine[3],
                           const double deflection_in_probe[3], int orientation,
                           double min_deflection, double surface_in_machine[3],
                           double tip_in_machine[3]) {
  return probecal::core::internal::SurfacePoint(
      calibration, scale_in_machine, deflection_in_probe, orientation,
      min_deflection, surface_in_machine, tip_in_machine);
}

int probecal_surface_point_f(const probecal_calibration_f* calibration,
                             const float scale_in_machine[3],
                             const float deflection_in_probe[3],
                             int orientation, float min_deflection,
                             float surface_in_machine[3],
                             float tip_in_machine[3]) {
  return probecal::core::internal::SurfacePoint(
      calibration, scale_in_machine, deflection_in_probe, orientation,
      min_deflection, surface_in_machine, tip_in_machine);
}

int probecal_tip_centers(const probecal_calibration* calibration,
                         const double* scale_in_machine,
                         const double* deflection_in_probe, int count,
                         int orientation, double* tip_in_machine,
                         int* first_invalid) {
  return probecal::core::internal::TipCenters(
      calibration, scale_in_machine, deflection_in_probe, count, orientation,
      tip_in_machine, first_invalid);
}

int probecal_tip_centers_f(const probecal_calibration_f* calibration,
                           const float* scale_in_machine,
                           const float* deflection_in_probe, int count,
                           int orientation, float* tip_in_machine,
                           int* first_invalid) {
  return probecal::core::internal::TipCenters(
      calibration, scale_in_machine, deflection_in_probe, count, orientation,
      tip_in_machine, first_invalid);
}

int probecal_surface_points(const probecal_calibration* calibration,
                            const double* scale_in_machine,
                            const double* deflection_in_probe, int count,
                            int orientation, double min_deflection,
                            double* surface_in_machine, double* tip_in_machine,
                            unsigned char* defined, int* first_invalid) {
  return probecal::core::internal::SurfacePoints(
      calibration, scale_in_machine, deflection_in_probe, count, orientation,
      min_deflection, surface_in_machine, tip_in_machine, defined,
      first_invalid);
}

int probecal_surface_points_f(const probecal_calibration_f* calibration,
                              const float* scale_in_machine,
                              const float* deflection_in_probe, int count,
                              int orientation, float min_deflection,
                              float* surface_in_machine, float* tip_in_machine,
                              unsigned char* defined, int* first_invalid) {
  return probecal::core::internal::SurfacePoints(
      calibration, scale_in_machine, deflection_in_probe, count, orientation,
      min_deflection, surface_in_machine, tip_in_machine, defined,
      first_invalid);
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
// NOLINTEND(misc-definitions-in-headers)

#endif  // PROBECAL_CORE_C_API_IMPL_H_
