// Applying a calibration: raw readings to tip centre and surface point.
//
//   tip_in_machine = scale_in_machine + machine_from_probe *
//   deflection_in_probe
//                    + offset_in_machine[k]                (method.md M1, M4)
//
// Orientation 0 is the reference head angle; its offset is zero by definition
// and offset_in_machine[0] is never read. The surface pushes the tip outward,
// so the deflection A p points away from the surface and the contact lies
// opposite it, one tip radius from the centre:
//
//   surface_in_machine = tip_in_machine - tip_radius * A p / |A p|.
//
// Below a deflection threshold |A p| the direction is undefined and
// kUndefinedDirection is returned (the tip centre is still written).
//
// Header-only, no heap, no exceptions, templated on the scalar.
#ifndef PROBECAL_CORE_APPLY_H_
#define PROBECAL_CORE_APPLY_H_

#include <Eigen/Core>

#include "probecal/core/ensure.h"
#include "probecal/core/types.h"

namespace probecal {
namespace core {

// Head orientations a fixed-size calibration holds (articulating heads are
// indexed 0..kMaxOrientations-1).
inline constexpr int kDefaultMaxOrientations = 16;

// Default threshold on |A p| below which no contact direction is given: 1 um,
// about the probe noise of the paper's experiments (method.md M8).
inline constexpr double kDefaultMinDeflection = 1e-3;  // mm

// Low-level forms on any Eigen expressions (the C API maps its arrays).
template <typename DerivedA, typename DerivedS, typename DerivedP>
inline Vector3<typename DerivedA::Scalar> TipInMachine(
    const Eigen::MatrixBase<DerivedA>& machine_from_probe,
    const Eigen::MatrixBase<DerivedS>& scale_in_machine,
    const Eigen::MatrixBase<DerivedP>& deflection_in_probe) noexcept {
  return scale_in_machine + machine_from_probe * deflection_in_probe;
}

// Contact point from the tip centre and the deflection in machine frame.
template <typename T, typename DerivedD>
inline CoreStatus SurfaceFromTip(
    const Vector3<T>& tip_in_machine,
    const Eigen::MatrixBase<DerivedD>& deflection_in_machine,
    const T& tip_radius, const T& min_deflection,
    Vector3<T>* surface_in_machine) noexcept {
  using std::sqrt;
  const T length = sqrt(deflection_in_machine.squaredNorm());
  if (!IsFiniteValue(length)) return CoreStatus::kNonFinite;
  if (!(length >= min_deflection) || !(length > T(0))) {
    return CoreStatus::kUndefinedDirection;
  }
  *surface_in_machine =
      tip_in_machine - (tip_radius / length) * deflection_in_machine;
  return CoreStatus::kOk;
}

template <typename T, int kMaxOrientations = kDefaultMaxOrientations>
struct ProbeCalibration {
  static_assert(kMaxOrientations >= 1, "at least the reference orientation");
  static constexpr int kCapacity = kMaxOrientations;

  StoredMatrix3<T> machine_from_probe;
  T tip_radius;
  int num_orientations;  // 1 .. kMaxOrientations
  StoredVector3<T> offset_in_machine[kMaxOrientations];  // [0] unused (zero)

  // Identity matrix, zero radius, one orientation, zero offsets.
  void SetIdentity() noexcept {
    machine_from_probe.setIdentity();
    tip_radius = T(0);
    num_orientations = 1;
    for (int k = 0; k < kMaxOrientations; ++k) offset_in_machine[k].setZero();
  }

  bool HasOrientation(int orientation) const noexcept {
    // A count beyond the storage is a corrupted struct, not a caller's input.
    PROBECAL_ENSURE(num_orientations <= kMaxOrientations);
    return orientation >= 0 && orientation < num_orientations &&
           num_orientations <= kMaxOrientations;
  }

  // Tip centre in machine coordinates.
  CoreStatus TipCentre(const Vector3<T>& scale_in_machine,
                       const Vector3<T>& deflection_in_probe, int orientation,
                       Vector3<T>* tip_in_machine) const noexcept {
    if (!HasOrientation(orientation)) return CoreStatus::kBadOrientation;
    Vector3<T> tip =
        TipInMachine(machine_from_probe, scale_in_machine, deflection_in_probe);
    if (orientation > 0) tip += offset_in_machine[orientation];
    if (!AllFinite(tip)) return CoreStatus::kNonFinite;
    *tip_in_machine = tip;
    return CoreStatus::kOk;
  }

  // Surface contact point; `tip_in_machine` (optional, may be null) receives
  // the tip centre even when the direction is undefined.
  CoreStatus SurfacePoint(const Vector3<T>& scale_in_machine,
                          const Vector3<T>& deflection_in_probe,
                          int orientation, const T& min_deflection,
                          Vector3<T>* surface_in_machine,
                          Vector3<T>* tip_in_machine = nullptr) const noexcept {
    Vector3<T> tip;
    const CoreStatus status =
        TipCentre(scale_in_machine, deflection_in_probe, orientation, &tip);
    if (status != CoreStatus::kOk) return status;
    if (tip_in_machine != nullptr) *tip_in_machine = tip;
    const Vector3<T> deflection_in_machine =
        machine_from_probe * deflection_in_probe;
    return SurfaceFromTip(tip, deflection_in_machine, tip_radius,
                          min_deflection, surface_in_machine);
  }
};

}  // namespace core
}  // namespace probecal

#endif  // PROBECAL_CORE_APPLY_H_
