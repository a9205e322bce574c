// Fixed-size Eigen types and the outcome types (status code, batch report)
// of the firmware-safe core.
//
// Frame convention (stated once, used everywhere; COLMAP style):
//   tip_in_machine = scale_in_machine + machine_from_probe *
//   deflection_in_probe
//                    + offset_in_machine[orientation]
// `machine_from_probe` is the 3x3 matrix A of docs/method.md M1: its columns
// are the probe's X, Y, Z axes in machine coordinates. Units are mm.
#ifndef PROBECAL_CORE_TYPES_H_
#define PROBECAL_CORE_TYPES_H_

// First, before Eigen: it decides eigen_assert (see there).
#include "probecal/core/ensure.h"

#include <Eigen/Core>
#include <cmath>

// The core's NaN and Inf checks (IsFiniteValue, AllFinite and the batched
// loops' x - x sums) are its only defence against a bad reading; under
// -ffast-math or -ffinite-math-only the compiler assumes every value finite
// and deletes them, and a NaN reading would return kOk.
#if defined(__FINITE_MATH_ONLY__) && __FINITE_MATH_ONLY__
#error "probecal core: compiled with -ffinite-math-only (implied by -ffast-math), under which the compiler removes the core's NaN/Inf checks and a NaN reading returns OK. Build the translation units that include probecal/core without -ffinite-math-only: drop -ffast-math or add -fno-finite-math-only after it."
#endif

namespace probecal {
namespace core {

template <typename T>
using Vector3 = Eigen::Matrix<T, 3, 1>;
template <typename T>
using Matrix3 = Eigen::Matrix<T, 3, 3>;
// Unaligned storage for structs that firmware keeps in arbitrary memory.
template <typename T>
using StoredVector3 = Eigen::Matrix<T, 3, 1, Eigen::DontAlign>;
template <typename T>
using StoredMatrix3 = Eigen::Matrix<T, 3, 3, Eigen::DontAlign>;

// Outcome of a core call. Values are stable: the C API returns them as int.
enum class CoreStatus : int {
  kOk = 0,
  // The parameters are at (or too near) a singularity of the model, e.g.
  // paper5 with Xi ~ 0 (docs/method.md M2), a zero quaternion, a zero-length
  // axis.
  kSingular = 1,
  // The matrix is not of the model's form (e.g. not a rotation for `rigid`).
  kNotRepresentable = 2,
  // The deflection is too small to define a contact direction.
  kUndefinedDirection = 3,
  // The head orientation index is outside the calibration.
  kBadOrientation = 4,
  // An input or the result is NaN or infinite.
  kNonFinite = 5,
  // A null pointer or a count out of range (C API).
  kInvalidArgument = 6,
  // The calibration cannot be applied: a non-finite matrix or offset, a tip
  // radius not positive and finite, an orientation count outside the
  // capacity, or a singular matrix (ProbeCalibration::Check, C API).
  kInvalidCalibration = 7,
  // A C API struct whose size, version, capacity or flags this library does
  // not know (c_api.h).
  kVersionMismatch = 8,
};

inline constexpr const char* CoreStatusName(CoreStatus status) noexcept {
  switch (status) {
    case CoreStatus::kOk:
      return "ok";
    case CoreStatus::kSingular:
      return "singular parameters";
    case CoreStatus::kNotRepresentable:
      return "matrix not representable by the model";
    case CoreStatus::kUndefinedDirection:
      return "deflection too small to define a contact direction";
    case CoreStatus::kBadOrientation:
      return "head orientation not in the calibration";
    case CoreStatus::kNonFinite:
      return "non-finite value";
    case CoreStatus::kInvalidArgument:
      return "invalid argument";
    case CoreStatus::kInvalidCalibration:
      return "invalid calibration";
    case CoreStatus::kVersionMismatch:
      return "calibration struct of another size, version or capacity";
  }
  return "unknown status";
}

// What a batched apply call (TipCenters, SurfacePoints in
// probecal/core/apply.h) found, beyond its status.
struct BatchReport {
  int first_non_finite = -1;  // lowest index whose result is not finite
  int num_undefined = 0;      // finite readings without a contact direction
  int first_undefined = -1;   // the lowest of those
};

// isfinite for double, float and Ceres Jets (found by argument-dependent
// lookup for Jets) without naming Ceres here.
template <typename T>
inline bool IsFiniteValue(const T& x) noexcept {
  using std::isfinite;
  return isfinite(x);
}

template <typename Derived>
inline bool AllFinite(const Eigen::MatrixBase<Derived>& m) noexcept {
  for (Eigen::Index j = 0; j < m.cols(); ++j) {
    for (Eigen::Index i = 0; i < m.rows(); ++i) {
      if (!IsFiniteValue(m(i, j))) return false;
    }
  }
  return true;
}

}  // namespace core
}  // namespace probecal

#endif  // PROBECAL_CORE_TYPES_H_
