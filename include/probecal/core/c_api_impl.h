// Definitions of the C API (c_api.h) on the C++ core. Include this in exactly
// one C++ translation unit (probecal::core_c does). It maps the C structs'
// arrays with Eigen::Map and calls the same templates as everything else, so
// C firmware and the C++ library compute identical results.
#ifndef PROBECAL_CORE_C_API_IMPL_H_
#define PROBECAL_CORE_C_API_IMPL_H_

// A firmware build: Eigen's asserts become PROBECAL_ENSURE (ensure.h), which
// must be decided before Eigen is included.
#ifndef PROBECAL_FIRMWARE
#define PROBECAL_FIRMWARE 1
#endif
#include "probecal/core/ensure.h"

#include <Eigen/Core>

#include "probecal/core/apply.h"
#include "probecal/core/c_api.h"
#include "probecal/core/types.h"

namespace probecal {
namespace core {
namespace internal {

// The header of a struct this library was built for (c_api.h, versioning).
template <typename Calibration>
inline bool KnownHeader(const Calibration& calibration) noexcept {
  return calibration.struct_size == sizeof(Calibration) &&
         calibration.api_version == PROBECAL_C_API_VERSION &&
         calibration.max_orientations == PROBECAL_C_MAX_ORIENTATIONS &&
         (calibration.flags & ~PROBECAL_CALIBRATION_KNOWN_FLAGS) == 0u;
}

// The entry of the frame orientation k uses (c_api.h: f).
template <typename Calibration>
inline int FrameIndex(const Calibration& calibration, int k) noexcept {
  return (calibration.flags & PROBECAL_CALIBRATION_PER_ORIENTATION_FRAME) != 0u
             ? k
             : 0;
}

template <typename Calibration>
inline bool HasQuadraticTerms(const Calibration& calibration) noexcept {
  return (calibration.flags & PROBECAL_CALIBRATION_QUADRATIC) != 0u;
}

template <typename T, typename Calibration>
inline Eigen::Map<const Eigen::Matrix<T, 3, 3, Eigen::RowMajor>> MatrixOf(
    const Calibration& calibration, int f) noexcept {
  return Eigen::Map<const Eigen::Matrix<T, 3, 3, Eigen::RowMajor>>(
      calibration.machine_from_probe[f]);
}

template <typename T, typename Calibration>
inline Eigen::Map<const Eigen::Matrix<T, 3, 6, Eigen::RowMajor>> QuadraticOf(
    const Calibration& calibration, int f) noexcept {
  return Eigen::Map<const Eigen::Matrix<T, 3, 6, Eigen::RowMajor>>(
      calibration.quadratic[f]);
}

// The checks before any orientation is read: null, the header, the count.
template <typename Calibration>
inline CoreStatus CheckHeader(const Calibration* calibration) noexcept {
  if (calibration == nullptr) return CoreStatus::kInvalidArgument;
  if (!KnownHeader(*calibration)) return CoreStatus::kVersionMismatch;
  return CheckCount(static_cast<int>(calibration->num_orientations),
                    PROBECAL_C_MAX_ORIENTATIONS);
}

// probecal_check_calibration: CheckHeader, then every orientation's frame
// in use, offset and determinant.
template <typename T, typename Calibration>
inline int CheckCalibration(const Calibration* calibration) noexcept {
  const CoreStatus status = CheckHeader(calibration);
  if (status != CoreStatus::kOk) return static_cast<int>(status);
  const bool quadratic = HasQuadraticTerms(*calibration);
  for (int k = 0; k < calibration->num_orientations; ++k) {
    const int f = FrameIndex(*calibration, k);
    const QuadraticMatrix<T> q = QuadraticOf<T>(*calibration, f);
    const CoreStatus orientation = CheckOrientation(
        Matrix3<T>(MatrixOf<T>(*calibration, f)),
        T(calibration->tip_radius[f]), quadratic ? &q : nullptr, k,
        Eigen::Map<const Vector3<T>>(calibration->offset_in_machine[k]));
    if (orientation != CoreStatus::kOk) return static_cast<int>(orientation);
  }
  return static_cast<int>(CoreStatus::kOk);
}

// What a call computes with: one orientation's matrix, Q (if any), tip
// radius and offset (null for the reference orientation).
template <typename T>
struct Unpacked {
  Matrix3<T> a;
  QuadraticMatrix<T> q;
  bool quadratic = false;
  T tip_radius = T(0);
  Vector3<T> offset_value;
  bool with_offset = false;

  const QuadraticMatrix<T>* Quadratic() const noexcept {
    return quadratic ? &q : nullptr;
  }
  const Vector3<T>* Offset() const noexcept {
    return with_offset ? &offset_value : nullptr;
  }
};

// The orientation's fields, after the per-call checks (c_api.h's
// precedence): CheckHeader, the orientation, its frame (matrix, Q, tip
// radius) and offset.
template <typename T, typename Calibration>
inline int Unpack(const Calibration* calibration, int orientation,
                  Unpacked<T>* out) noexcept {
  const CoreStatus status = CheckHeader(calibration);
  if (status != CoreStatus::kOk) return static_cast<int>(status);
  if (orientation < 0 || orientation >= calibration->num_orientations) {
    return static_cast<int>(CoreStatus::kBadOrientation);
  }
  const int f = FrameIndex(*calibration, orientation);
  out->a = MatrixOf<T>(*calibration, f);
  out->tip_radius = T(calibration->tip_radius[f]);
  out->quadratic = HasQuadraticTerms(*calibration);
  if (out->quadratic) out->q = QuadraticOf<T>(*calibration, f);
  const CoreStatus frame =
      CheckFrame(out->a, out->tip_radius, out->Quadratic());
  if (frame != CoreStatus::kOk) return static_cast<int>(frame);
  out->with_offset = orientation > 0;
  out->offset_value =
      Eigen::Map<const Vector3<T>>(calibration->offset_in_machine[orientation]);
  if (out->with_offset && !AllFinite(out->offset_value)) {
    return static_cast<int>(CoreStatus::kInvalidCalibration);
  }
  return static_cast<int>(CoreStatus::kOk);
}

// probecal_calibration_init: the header for this build, the rest as
// ProbeCalibration::SetIdentity.
template <typename T, typename Calibration>
inline void InitCalibration(Calibration* calibration) noexcept {
  if (calibration == nullptr) return;
  *calibration = Calibration{};  // zero offsets, Q, id and padding
  calibration->struct_size = sizeof(Calibration);
  calibration->api_version = PROBECAL_C_API_VERSION;
  calibration->max_orientations = PROBECAL_C_MAX_ORIENTATIONS;
  calibration->flags = 0u;
  calibration->num_orientations = 1;
  calibration->calibration_id = 0u;
  for (int f = 0; f < PROBECAL_C_MAX_ORIENTATIONS; ++f) {
    for (int k = 0; k < 9; ++k) {
      calibration->machine_from_probe[f][k] = k % 4 == 0 ? T(1) : T(0);
    }
    calibration->tip_radius[f] = T(0);
  }
}

// The argument checks of the batched calls, before the struct's (c_api.h's
// precedence).
template <typename T>
inline bool BadArrays(const void* calibration, const T* scale,
                      const T* deflection, int count, const T* out) noexcept {
  return calibration == nullptr || count < 0 ||
         (count > 0 &&
          (scale == nullptr || deflection == nullptr || out == nullptr));
}

template <typename T, typename Calibration>
inline int TipCenters(const Calibration* calibration, const T* scale,
                      const T* deflection, int count, int orientation,
                      T* tip_out, int* first_invalid) noexcept {
  if (first_invalid != nullptr) *first_invalid = -1;
  if (BadArrays(calibration, scale, deflection, count, tip_out)) {
    return static_cast<int>(CoreStatus::kInvalidArgument);
  }
  Unpacked<T> u;
  const int status = Unpack(calibration, orientation, &u);
  if (status != 0) return status;
  BatchReport report;
  const CoreStatus result =
      TipCentersInMachine<T>(u.a, u.Quadratic(), u.Offset(), scale,
                             deflection, count, tip_out, &report);
  if (first_invalid != nullptr) *first_invalid = report.first_non_finite;
  return static_cast<int>(result);
}

template <typename T, typename Calibration>
inline int SurfacePoints(const Calibration* calibration, const T* scale,
                         const T* deflection, int count, int orientation,
                         T min_deflection, T* surface_out, T* tip_out,
                         unsigned char* defined, int* first_invalid) noexcept {
  if (first_invalid != nullptr) *first_invalid = -1;
  if (BadArrays(calibration, scale, deflection, count, surface_out)) {
    return static_cast<int>(CoreStatus::kInvalidArgument);
  }
  Unpacked<T> u;
  const int status = Unpack(calibration, orientation, &u);
  if (status != 0) return status;
  BatchReport report;
  const CoreStatus result = SurfacePointsInMachine<T>(
      u.a, u.Quadratic(), u.Offset(), u.tip_radius, scale, deflection, count,
      min_deflection, surface_out, tip_out, defined, &report);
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
                     const T* deflection, int orientation,
                     T* tip_out) noexcept {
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
                        T* surface_out, T* tip_out) noexcept {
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

// The corrections and the mixed-precision calls (apply.h): after the checks
// of every call (the pointers, the struct, the orientation),
// compute(the orientation's Unpacked) gives the status; outputs are written
// only when valid (the tip also when the direction is undefined).
template <typename T, typename Calibration, typename Compute>
inline int WithCalibration(const Calibration* calibration, bool pointers_valid,
                           int orientation, const Compute& compute) noexcept {
  if (!pointers_valid) return static_cast<int>(CoreStatus::kInvalidArgument);
  Unpacked<T> u;
  const int status = Unpack(calibration, orientation, &u);
  if (status != 0) return status;
  return static_cast<int>(compute(u));
}

template <typename S>
inline CoreStatus WriteIfOk(CoreStatus status, const Vector3<S>& value,
                            S* out) noexcept {
  if (status == CoreStatus::kOk) Eigen::Map<Vector3<S>>{out} = value;
  return status;
}

template <typename T, typename Calibration>
inline int TipCorrection(const Calibration* calibration, const T* deflection,
                         int orientation, T* correction_out) noexcept {
  return WithCalibration<T>(
      calibration, deflection != nullptr && correction_out != nullptr,
      orientation, [&](const Unpacked<T>& u) {
        Vector3<T> correction;
        return WriteIfOk(
            TipCorrectionInMachine<T>(
                u.a, u.Quadratic(), u.Offset(),
                Eigen::Map<const Vector3<T>>(deflection), &correction),
            correction, correction_out);
      });
}

template <typename T, typename Calibration>
inline int SurfaceCorrection(const Calibration* calibration,
                             const T* deflection, int orientation,
                             T min_deflection, T* correction_out) noexcept {
  return WithCalibration<T>(
      calibration, deflection != nullptr && correction_out != nullptr,
      orientation, [&](const Unpacked<T>& u) {
        Vector3<T> correction;
        return WriteIfOk(SurfaceCorrectionInMachine<T>(
                             u.a, u.Quadratic(), u.Offset(), u.tip_radius,
                             Eigen::Map<const Vector3<T>>(deflection),
                             min_deflection, &correction),
                         correction, correction_out);
      });
}

template <typename S, typename T, typename Calibration>
inline int TipCenterMixed(const Calibration* calibration, const S* scale,
                          const T* deflection, int orientation,
                          S* tip_out) noexcept {
  return WithCalibration<T>(
      calibration,
      scale != nullptr && deflection != nullptr && tip_out != nullptr,
      orientation, [&](const Unpacked<T>& u) {
        Vector3<S> tip;
        return WriteIfOk(TipCenterMixedInMachine<S, T>(
                             u.a, u.Quadratic(), u.Offset(),
                             Eigen::Map<const Vector3<S>>(scale),
                             Eigen::Map<const Vector3<T>>(deflection), &tip),
                         tip, tip_out);
      });
}

template <typename S, typename T, typename Calibration>
inline int SurfacePointMixed(const Calibration* calibration, const S* scale,
                             const T* deflection, int orientation,
                             T min_deflection, S* surface_out,
                             S* tip_out) noexcept {
  return WithCalibration<T>(
      calibration,
      scale != nullptr && deflection != nullptr && surface_out != nullptr,
      orientation, [&](const Unpacked<T>& u) {
        Vector3<S> surface, tip;
        const CoreStatus result = SurfacePointMixedInMachine<S, T>(
            u.a, u.Quadratic(), u.Offset(), u.tip_radius,
            Eigen::Map<const Vector3<S>>(scale),
            Eigen::Map<const Vector3<T>>(deflection), min_deflection,
            &surface, &tip);
        if ((result == CoreStatus::kOk ||
             result == CoreStatus::kUndefinedDirection) &&
            tip_out != nullptr) {
          Eigen::Map<Vector3<S>>{tip_out} = tip;
        }
        return WriteIfOk(result, surface, surface_out);
      });
}

}  // namespace internal
}  // namespace core
}  // namespace probecal

// The one definition of each C function: this header is made to be included
// in exactly one translation unit (see the top).
// NOLINTBEGIN(misc-definitions-in-headers)
extern "C" {

void probecal_calibration_init(probecal_calibration* calibration) {
  probecal::core::internal::InitCalibration<double>(calibration);
}

void probecal_calibration_init_f(probecal_calibration_f* calibration) {
  probecal::core::internal::InitCalibration<float>(calibration);
}

int probecal_check_calibration(const probecal_calibration* calibration) {
  return probecal::core::internal::CheckCalibration<double>(calibration);
}

int probecal_check_calibration_f(const probecal_calibration_f* calibration) {
  return probecal::core::internal::CheckCalibration<float>(calibration);
}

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

int probecal_tip_correction_f(const probecal_calibration_f* calibration,
                              const float deflection_in_probe[3],
                              int orientation, float correction[3]) {
  return probecal::core::internal::TipCorrection(
      calibration, deflection_in_probe, orientation, correction);
}

int probecal_surface_correction_f(const probecal_calibration_f* calibration,
                                  const float deflection_in_probe[3],
                                  int orientation, float min_deflection,
                                  float correction[3]) {
  return probecal::core::internal::SurfaceCorrection(
      calibration, deflection_in_probe, orientation, min_deflection,
      correction);
}

int probecal_tip_center_mixed(const probecal_calibration_f* calibration,
                              const double scale_in_machine[3],
                              const float deflection_in_probe[3],
                              int orientation, double tip_in_machine[3]) {
  return probecal::core::internal::TipCenterMixed(
      calibration, scale_in_machine, deflection_in_probe, orientation,
      tip_in_machine);
}

int probecal_surface_point_mixed(const probecal_calibration_f* calibration,
                                 const double scale_in_machine[3],
                                 const float deflection_in_probe[3],
                                 int orientation, float min_deflection,
                                 double surface_in_machine[3],
                                 double tip_in_machine[3]) {
  return probecal::core::internal::SurfacePointMixed(
      calibration, scale_in_machine, deflection_in_probe, orientation,
      min_deflection, surface_in_machine, tip_in_machine);
}

const char* probecal_status_string(int status) {
  if (status < 0 ||
      status > static_cast<int>(probecal::core::CoreStatus::kVersionMismatch)) {
    return "unknown status";
  }
  return probecal::core::CoreStatusName(
      static_cast<probecal::core::CoreStatus>(status));
}

}  // extern "C"
// NOLINTEND(misc-definitions-in-headers)

#endif  // PROBECAL_CORE_C_API_IMPL_H_
