// Applying a calibration: raw readings to tip center and surface point.
//
//   d              = A_k p + Q_k m(p)
//   tip_in_machine = scale_in_machine + d + offset_in_machine[k]
//                                                  (docs/method.md M1, M4)
//
// with p the deflection in probe coordinates, k the head orientation, A_k its
// machine_from_probe matrix, Q_k its 3x6 matrix of second-order terms
// (quadratic model only, else absent) and m(p) = (px^2, py^2, pz^2, px py,
// px pz, py pz) (probe_model.h). d is the deflection's displacement in
// machine coordinates. Orientation 0 is the reference head angle; its offset
// is zero by definition and offset_in_machine[0] is never read. The surface
// pushes the tip outward, so d points away from the surface and the contact
// lies opposite it, one tip radius r_k from the center:
//
//   surface_in_machine = tip_in_machine - r_k d / |d|.
//
// Below a deflection threshold |d| the direction is undefined and
// kUndefinedDirection is returned (the tip center is still written).
//
// Per reading (TipCenter, SurfacePoint) or batched over arrays of readings of
// one orientation (TipCenters, SurfacePoints): the batched forms check the
// orientation once, test finiteness without a branch per coordinate and, for
// float and double on x86 (SSE2) and a linear frame, compute several
// readings at once in vector registers, for the same bits. Code with more
// than one reading in hand should call the batched forms.
//
// Header-only, no heap, no exceptions, templated on the scalar.
#ifndef PROBECAL_CORE_APPLY_H_
#define PROBECAL_CORE_APPLY_H_

// First, before Eigen: it decides eigen_assert (see there).
#include "probecal/core/ensure.h"

#include <Eigen/Core>

#include "probecal/core/internal/apply_loops.h"
#include "probecal/core/probe_model.h"
#include "probecal/core/types.h"

namespace probecal {
namespace core {

// Head orientations (or stylus tips) a fixed-size calibration holds, indexed
// 0..kMaxOrientations-1: each has its own matrix, tip radius, offset and Q, so
// ProbeCalibration<double> takes 248 bytes and ProbeCalibration<float> 124
// bytes an orientation (about 4 KiB and 2 KiB at this default).
inline constexpr int kDefaultMaxOrientations = 16;

// Default threshold on |A p| below which no contact direction is given: 1 um,
// about the probe noise of the paper's experiments (docs/method.md M8).
inline constexpr double kDefaultMinDeflection = 1e-3;  // mm

// Low-level forms on any Eigen expressions (the C API maps its arrays).
template <typename DerivedA, typename DerivedS, typename DerivedP>
inline Vector3<typename DerivedA::Scalar> TipInMachine(
    const Eigen::MatrixBase<DerivedA>& machine_from_probe,
    const Eigen::MatrixBase<DerivedS>& scale_in_machine,
    const Eigen::MatrixBase<DerivedP>& deflection_in_probe) noexcept {
  return scale_in_machine + machine_from_probe * deflection_in_probe;
}

// d = A p + Q m(p), the deflection's displacement in machine coordinates; a
// null Q (a linear frame) gives A p. The batched loops evaluate the same
// expressions in the same order (internal/apply_loops.h, Tip).
template <typename T, typename DerivedP>
inline Vector3<T> DeflectionInMachine(
    const Matrix3<T>& machine_from_probe, const QuadraticMatrix<T>* quadratic,
    const Eigen::MatrixBase<DerivedP>& deflection_in_probe) noexcept {
  Vector3<T> d = machine_from_probe * deflection_in_probe;
  if (quadratic != nullptr) {
    d += *quadratic * QuadraticTermsOf<T>(deflection_in_probe);
  }
  return d;
}

// Contact point from the tip center and the deflection in machine frame.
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
  const Vector3<T> surface =
      tip_in_machine - (tip_radius / length) * deflection_in_machine;
  // A huge tip radius overflows here although the tip is finite.
  if (!AllFinite(surface)) return CoreStatus::kNonFinite;
  *surface_in_machine = surface;
  return CoreStatus::kOk;
}

// Corrections, for float calibrations on coordinates a float cannot hold
// precisely (c_api.h, precision): the part of the tip center or surface point
// that does not depend on the scale reading, to be added to it in the
// scale's own precision (double, or integer counts):
//   tip correction      d + offset
//   surface correction  d + offset - tip_radius d / |d|
// with d = A p + Q m(p) (Q null: A p), offset the orientation's offset, or
// null for the reference orientation. Statuses as the per-point calls,
// TipCenter and SurfacePoint (the tip correction is written also when the
// direction is undefined). The forms without Q are those of a linear frame.
template <typename T>
inline CoreStatus TipCorrectionInMachine(const Matrix3<T>& machine_from_probe,
                                         const QuadraticMatrix<T>* quadratic,
                                         const Vector3<T>* offset_in_machine,
                                         const Vector3<T>& deflection_in_probe,
                                         Vector3<T>* tip_correction) noexcept {
  Vector3<T> correction = DeflectionInMachine(machine_from_probe, quadratic,
                                              deflection_in_probe);
  if (offset_in_machine != nullptr) correction += *offset_in_machine;
  if (!AllFinite(correction)) return CoreStatus::kNonFinite;
  *tip_correction = correction;
  return CoreStatus::kOk;
}

template <typename T>
inline CoreStatus TipCorrectionInMachine(const Matrix3<T>& machine_from_probe,
                                         const Vector3<T>* offset_in_machine,
                                         const Vector3<T>& deflection_in_probe,
                                         Vector3<T>* tip_correction) noexcept {
  return TipCorrectionInMachine<T>(machine_from_probe, nullptr,
                                   offset_in_machine, deflection_in_probe,
                                   tip_correction);
}

template <typename T>
inline CoreStatus SurfaceCorrectionInMachine(
    const Matrix3<T>& machine_from_probe, const QuadraticMatrix<T>* quadratic,
    const Vector3<T>* offset_in_machine, const T& tip_radius,
    const Vector3<T>& deflection_in_probe, const T& min_deflection,
    Vector3<T>* surface_correction,
    Vector3<T>* tip_correction = nullptr) noexcept {
  const Vector3<T> deflection_in_machine = DeflectionInMachine(
      machine_from_probe, quadratic, deflection_in_probe);
  Vector3<T> correction = deflection_in_machine;
  if (offset_in_machine != nullptr) correction += *offset_in_machine;
  if (!AllFinite(correction)) return CoreStatus::kNonFinite;
  if (tip_correction != nullptr) *tip_correction = correction;
  return SurfaceFromTip(correction, deflection_in_machine, tip_radius,
                        min_deflection, surface_correction);
}

template <typename T>
inline CoreStatus SurfaceCorrectionInMachine(
    const Matrix3<T>& machine_from_probe, const Vector3<T>* offset_in_machine,
    const T& tip_radius, const Vector3<T>& deflection_in_probe,
    const T& min_deflection, Vector3<T>* surface_correction,
    Vector3<T>* tip_correction = nullptr) noexcept {
  return SurfaceCorrectionInMachine<T>(
      machine_from_probe, nullptr, offset_in_machine, tip_radius,
      deflection_in_probe, min_deflection, surface_correction, tip_correction);
}

// The mixed-precision results: a scale reading in S (double) plus a
// correction in T (float), in S: kNonFinite if the sum is not finite.
template <typename S, typename T>
inline CoreStatus AddCorrection(const Vector3<S>& scale_in_machine,
                                const Vector3<T>& correction,
                                Vector3<S>* result) noexcept {
  const Vector3<S> sum = scale_in_machine + correction.template cast<S>();
  if (!AllFinite(sum)) return CoreStatus::kNonFinite;
  *result = sum;
  return CoreStatus::kOk;
}

template <typename S, typename T>
inline CoreStatus TipCenterMixedInMachine(
    const Matrix3<T>& machine_from_probe, const QuadraticMatrix<T>* quadratic,
    const Vector3<T>* offset_in_machine, const Vector3<S>& scale_in_machine,
    const Vector3<T>& deflection_in_probe,
    Vector3<S>* tip_in_machine) noexcept {
  Vector3<T> correction;
  const CoreStatus status =
      TipCorrectionInMachine(machine_from_probe, quadratic, offset_in_machine,
                             deflection_in_probe, &correction);
  if (status != CoreStatus::kOk) return status;
  return AddCorrection(scale_in_machine, correction, tip_in_machine);
}

// Surface point (and, if tip_in_machine is not null, tip center) in S;
// statuses as SurfacePoint.
template <typename S, typename T>
inline CoreStatus SurfacePointMixedInMachine(
    const Matrix3<T>& machine_from_probe, const QuadraticMatrix<T>* quadratic,
    const Vector3<T>* offset_in_machine, const T& tip_radius,
    const Vector3<S>& scale_in_machine, const Vector3<T>& deflection_in_probe,
    const T& min_deflection, Vector3<S>* surface_in_machine,
    Vector3<S>* tip_in_machine) noexcept {
  Vector3<T> surface_correction, tip_correction;
  const CoreStatus status = SurfaceCorrectionInMachine(
      machine_from_probe, quadratic, offset_in_machine, tip_radius,
      deflection_in_probe, min_deflection, &surface_correction,
      &tip_correction);
  if (status != CoreStatus::kOk && status != CoreStatus::kUndefinedDirection) {
    return status;
  }
  Vector3<S> tip;
  const CoreStatus tip_status =
      AddCorrection(scale_in_machine, tip_correction, &tip);
  if (tip_status != CoreStatus::kOk) return tip_status;
  if (tip_in_machine != nullptr) *tip_in_machine = tip;
  if (status != CoreStatus::kOk) return status;
  return AddCorrection(scale_in_machine, surface_correction,
                       surface_in_machine);
}

namespace internal {

// What every C API call checks of the orientation it uses, and a part of
// ProbeCalibration::Check: a finite matrix (and Q, when not null), a
// positive finite tip radius.
template <typename DerivedA, typename T, typename MatrixQ>
inline CoreStatus CheckFrame(const Eigen::MatrixBase<DerivedA>& a,
                             const T& tip_radius, const MatrixQ* q) noexcept {
  if (!AllFinite(a) || !IsFiniteValue(tip_radius) || !(tip_radius > T(0)) ||
      (q != nullptr && !AllFinite(*q))) {
    return CoreStatus::kInvalidCalibration;
  }
  return CoreStatus::kOk;
}

// The orientation count within 1..capacity.
inline CoreStatus CheckCount(int num_orientations, int capacity) noexcept {
  return num_orientations < 1 || num_orientations > capacity
             ? CoreStatus::kInvalidCalibration
             : CoreStatus::kOk;
}

// The full check of one orientation k (ProbeCalibration::Check,
// probecal_check_calibration): CheckFrame, its offset finite (k > 0; the
// reference orientation's is never read), det(A) != 0.
template <typename T, typename MatrixQ, typename DerivedO>
inline CoreStatus CheckOrientation(
    const Matrix3<T>& a, const T& tip_radius, const MatrixQ* q, int k,
    const Eigen::MatrixBase<DerivedO>& offset) noexcept {
  const CoreStatus frame = CheckFrame(a, tip_radius, q);
  if (frame != CoreStatus::kOk) return frame;
  if (k > 0 && !AllFinite(offset)) return CoreStatus::kInvalidCalibration;
  if (!(Determinant(a) != T(0))) return CoreStatus::kInvalidCalibration;
  return CoreStatus::kOk;
}

// The quadratic model's loops, out of line: the linear frames' calls stay
// small enough to inline (a per-reading C API call is a batch of one).
template <typename T>
EIGEN_DONT_INLINE CoreStatus QuadraticTipLoop(
    const Matrix3<T>& a, const QuadraticMatrix<T>& q,
    const Vector3<T>* offset, const T* s, const T* p, int count, T* tip_out,
    BatchReport* report) noexcept {
  return offset != nullptr
             ? TipLoop<T, true, true>(a, &q, *offset, s, p, count, tip_out,
                                      report)
             : TipLoop<T, false, true>(a, &q, Vector3<T>::Zero(), s, p, count,
                                       tip_out, report);
}

template <typename T>
EIGEN_DONT_INLINE CoreStatus QuadraticSurfaceLoop(
    const Matrix3<T>& a, const QuadraticMatrix<T>& q,
    const Vector3<T>* offset, const T& tip_radius, const T& min_deflection,
    const T* s, const T* p, int count, T* surface_out, T* tip_out,
    unsigned char* defined, BatchReport* report) noexcept {
  return offset != nullptr
             ? SurfaceLoop<T, true, true>(a, &q, *offset, tip_radius,
                                          min_deflection, s, p, count,
                                          surface_out, tip_out, defined, report)
             : SurfaceLoop<T, false, true>(
                   a, &q, Vector3<T>::Zero(), tip_radius, min_deflection, s, p,
                   count, surface_out, tip_out, defined, report);
}

}  // namespace internal

// Batched forms on plain arrays, for readings of one head orientation: the
// i-th reading is scale_in_machine[3i .. 3i+2] and deflection_in_probe[3i ..
// 3i+2] (x, y, z; a std::vector<Vector3<T>>'s data() or a T[count][3]), and
// its results go to the same places of the output arrays. `quadratic` is the
// orientation's Q, or null for a linear frame; `offset_in_machine` is the
// orientation's offset, or null for the reference orientation (nothing
// is added). Each result is bit for bit what the per-point call
// (ProbeCalibration::TipCenter, SurfacePoint) gives for that reading: the
// same expressions in the same order (the loops' scalar part inlines them,
// internal/apply_loops.h; the SSE2 kernels, built only without FMA, do
// Eigen's operations lane by lane, internal/apply_sse2.h).
//
// Aliasing: TipCenters may write in place (tip_in_machine ==
// scale_in_machine or deflection_in_probe); the outputs of SurfacePoints must
// not overlap its inputs (its exception pass rereads them). No other overlap.
//
// Contract: every reading is computed and its outputs written, whatever the
// others are; the status is then, by precedence,
//   kInvalidArgument     count < 0, or a null array with count > 0 (nothing
//                        written);
//   kNonFinite           some result (the tip, or |d| or the surface point
//                        of a reading with a direction) is not finite;
//                        report->first_non_finite is the lowest such
//                        index; those readings' outputs are
//                        unspecified, the others' are valid;
//   kUndefinedDirection  (surface points) every result is finite, but
//                        report->num_undefined readings, the first at
//                        report->first_undefined, have |d| below
//                        min_deflection: their surface outputs are NaN (the
//                        per-point call leaves them untouched) and
//                        defined[i] = 0; the tips are written;
//   kOk                  every output is written and valid.
// Finiteness costs no branch per reading (a sum of x - x, NaN if any x is
// not finite; in the SSE2 kernels a sum of the results, which any non-finite
// one makes non-finite); only when it or the directions fail does a second
// pass find the indices (and decide). `tip_in_machine`, `defined` (1 where the
// reading has a contact direction, else 0) and `report` may be null.
template <typename T>
inline CoreStatus TipCentersInMachine(const Matrix3<T>& machine_from_probe,
                                      const QuadraticMatrix<T>* quadratic,
                                      const Vector3<T>* offset_in_machine,
                                      const T* scale_in_machine,
                                      const T* deflection_in_probe, int count,
                                      T* tip_in_machine,
                                      BatchReport* report = nullptr) noexcept {
  if (report != nullptr) *report = BatchReport();
  if (count < 0) return CoreStatus::kInvalidArgument;
  if (count == 0) return CoreStatus::kOk;
  if (scale_in_machine == nullptr || deflection_in_probe == nullptr ||
      tip_in_machine == nullptr) {
    return CoreStatus::kInvalidArgument;
  }
  const Matrix3<T>& a = machine_from_probe;
  const T* s = scale_in_machine;
  const T* p = deflection_in_probe;
  if (quadratic != nullptr) {
    return internal::QuadraticTipLoop<T>(a, *quadratic, offset_in_machine, s,
                                         p, count, tip_in_machine, report);
  }
  if (offset_in_machine != nullptr) {
    return internal::TipLoop<T, true, false>(a, nullptr, *offset_in_machine, s,
                                             p, count, tip_in_machine, report);
  }
  return internal::TipLoop<T, false, false>(a, nullptr, Vector3<T>::Zero(), s,
                                            p, count, tip_in_machine, report);
}

// A linear frame's (no Q).
template <typename T>
inline CoreStatus TipCentersInMachine(const Matrix3<T>& machine_from_probe,
                                      const Vector3<T>* offset_in_machine,
                                      const T* scale_in_machine,
                                      const T* deflection_in_probe, int count,
                                      T* tip_in_machine,
                                      BatchReport* report = nullptr) noexcept {
  return TipCentersInMachine<T>(machine_from_probe, nullptr, offset_in_machine,
                                scale_in_machine, deflection_in_probe, count,
                                tip_in_machine, report);
}

template <typename T>
inline CoreStatus SurfacePointsInMachine(
    const Matrix3<T>& machine_from_probe, const QuadraticMatrix<T>* quadratic,
    const Vector3<T>* offset_in_machine, const T& tip_radius,
    const T* scale_in_machine, const T* deflection_in_probe, int count,
    const T& min_deflection, T* surface_in_machine, T* tip_in_machine = nullptr,
    unsigned char* defined = nullptr, BatchReport* report = nullptr) noexcept {
  if (report != nullptr) *report = BatchReport();
  if (count < 0) return CoreStatus::kInvalidArgument;
  if (count == 0) return CoreStatus::kOk;
  if (scale_in_machine == nullptr || deflection_in_probe == nullptr ||
      surface_in_machine == nullptr) {
    return CoreStatus::kInvalidArgument;
  }
  const Matrix3<T>& a = machine_from_probe;
  const T* s = scale_in_machine;
  const T* p = deflection_in_probe;
  const T& r = tip_radius;
  const T& min = min_deflection;
  if (quadratic != nullptr) {
    return internal::QuadraticSurfaceLoop<T>(
        a, *quadratic, offset_in_machine, r, min, s, p, count,
        surface_in_machine, tip_in_machine, defined, report);
  }
  if (offset_in_machine != nullptr) {
    return internal::SurfaceLoop<T, true, false>(
        a, nullptr, *offset_in_machine, r, min, s, p, count,
        surface_in_machine, tip_in_machine, defined, report);
  }
  return internal::SurfaceLoop<T, false, false>(
      a, nullptr, Vector3<T>::Zero(), r, min, s, p, count, surface_in_machine,
      tip_in_machine, defined, report);
}

// A linear frame's (no Q).
template <typename T>
inline CoreStatus SurfacePointsInMachine(
    const Matrix3<T>& machine_from_probe, const Vector3<T>* offset_in_machine,
    const T& tip_radius, const T* scale_in_machine,
    const T* deflection_in_probe, int count, const T& min_deflection,
    T* surface_in_machine, T* tip_in_machine = nullptr,
    unsigned char* defined = nullptr, BatchReport* report = nullptr) noexcept {
  return SurfacePointsInMachine<T>(
      machine_from_probe, nullptr, offset_in_machine, tip_radius,
      scale_in_machine, deflection_in_probe, count, min_deflection,
      surface_in_machine, tip_in_machine, defined, report);
}

// A calibration for the apply path: per head orientation (or stylus tip) k
// its matrix A_k, tip radius r_k, offset (offset_in_machine[0] unused: the
// reference) and, when has_quadratic, its Q_k (quadratic[k] is not read
// otherwise). An offset-mode calibration (one frame shared by every
// orientation) holds that frame in every entry (SetSharedFrame): the apply
// calls read one orientation's entry, whatever the mode, at the same cost.
// Fixed size (kMaxOrientations entries), no heap.
template <typename T, int kMaxOrientations = kDefaultMaxOrientations>
struct ProbeCalibration {
  static_assert(kMaxOrientations >= 1, "at least the reference orientation");
  static constexpr int kCapacity = kMaxOrientations;

  StoredMatrix3<T> machine_from_probe[kMaxOrientations];
  T tip_radius[kMaxOrientations] = {};
  StoredVector3<T> offset_in_machine[kMaxOrientations];  // [0] unused (zero)
  StoredQuadraticMatrix<T> quadratic[kMaxOrientations];  // if has_quadratic
  int num_orientations = 1;  // 1 .. kMaxOrientations
  bool has_quadratic = false;

  // Identity matrices, zero radii, one orientation, zero offsets and Q, no
  // quadratic terms.
  void SetIdentity() noexcept {
    for (int k = 0; k < kMaxOrientations; ++k) {
      machine_from_probe[k].setIdentity();
      tip_radius[k] = T(0);
      offset_in_machine[k].setZero();
      quadratic[k].setZero();
    }
    num_orientations = 1;
    has_quadratic = false;
  }

  // One matrix and tip radius for every orientation (the offset mode).
  template <typename DerivedA>
  void SetSharedFrame(const Eigen::MatrixBase<DerivedA>& a,
                      const T& radius) noexcept {
    for (int k = 0; k < kMaxOrientations; ++k) {
      machine_from_probe[k] = a;
      tip_radius[k] = radius;
    }
  }

  // kInvalidCalibration unless num_orientations is in 1..kMaxOrientations
  // and every orientation k < num_orientations has a finite matrix with
  // det != 0, a positive finite tip radius, a finite offset (k > 0) and,
  // when has_quadratic, a finite Q; else kOk. The apply calls do not repeat
  // it: call it once when the calibration is loaded (a calibration that
  // fails it gives wrong or non-finite results).
  CoreStatus Check() const noexcept {
    const CoreStatus count = internal::CheckCount(num_orientations,
                                                  kMaxOrientations);
    if (count != CoreStatus::kOk) return count;
    for (int k = 0; k < num_orientations; ++k) {
      const CoreStatus status = internal::CheckOrientation(
          Matrix3<T>(machine_from_probe[k]), tip_radius[k],
          has_quadratic ? &quadratic[k] : nullptr, k, offset_in_machine[k]);
      if (status != CoreStatus::kOk) return status;
    }
    return CoreStatus::kOk;
  }

  bool HasOrientation(int orientation) const noexcept {
    // A count beyond the storage is a corrupted struct, not a caller's input.
    PROBECAL_ENSURE(num_orientations <= kMaxOrientations);
    return orientation >= 0 && orientation < num_orientations &&
           num_orientations <= kMaxOrientations;
  }

  // Tip center in machine coordinates.
  CoreStatus TipCenter(const Vector3<T>& scale_in_machine,
                       const Vector3<T>& deflection_in_probe, int orientation,
                       Vector3<T>* tip_in_machine) const noexcept {
    if (!HasOrientation(orientation)) return CoreStatus::kBadOrientation;
    QuadraticMatrix<T> q;
    Vector3<T> tip =
        scale_in_machine +
        DeflectionInMachine(Matrix3<T>(machine_from_probe[orientation]),
                            QuadraticOf(orientation, &q), deflection_in_probe);
    if (orientation > 0) tip += offset_in_machine[orientation];
    if (!AllFinite(tip)) return CoreStatus::kNonFinite;
    *tip_in_machine = tip;
    return CoreStatus::kOk;
  }

  // Surface contact point; `tip_in_machine` (optional, may be null) receives
  // the tip center even when the direction is undefined. d is computed once,
  // for the tip and the direction.
  CoreStatus SurfacePoint(const Vector3<T>& scale_in_machine,
                          const Vector3<T>& deflection_in_probe,
                          int orientation, const T& min_deflection,
                          Vector3<T>* surface_in_machine,
                          Vector3<T>* tip_in_machine = nullptr) const noexcept {
    if (!HasOrientation(orientation)) return CoreStatus::kBadOrientation;
    QuadraticMatrix<T> q;
    const Vector3<T> deflection_in_machine = DeflectionInMachine(
        Matrix3<T>(machine_from_probe[orientation]),
        QuadraticOf(orientation, &q), deflection_in_probe);
    Vector3<T> tip = scale_in_machine + deflection_in_machine;
    if (orientation > 0) tip += offset_in_machine[orientation];
    if (!AllFinite(tip)) return CoreStatus::kNonFinite;
    if (tip_in_machine != nullptr) *tip_in_machine = tip;
    return SurfaceFromTip(tip, deflection_in_machine, tip_radius[orientation],
                          min_deflection, surface_in_machine);
  }

  // The corrections to add to a scale reading in its own precision
  // (TipCorrectionInMachine, SurfaceCorrectionInMachine), and the
  // mixed-precision tip center and surface point: a scale reading in S
  // (double) with this calibration's T (float), results in S.
  CoreStatus TipCorrection(const Vector3<T>& deflection_in_probe,
                           int orientation,
                           Vector3<T>* tip_correction) const noexcept {
    if (!HasOrientation(orientation)) return CoreStatus::kBadOrientation;
    QuadraticMatrix<T> q;
    const Vector3<T> offset = offset_in_machine[orientation];
    return TipCorrectionInMachine<T>(
        machine_from_probe[orientation], QuadraticOf(orientation, &q),
        orientation > 0 ? &offset : nullptr, deflection_in_probe,
        tip_correction);
  }

  CoreStatus SurfaceCorrection(
      const Vector3<T>& deflection_in_probe, int orientation,
      const T& min_deflection, Vector3<T>* surface_correction,
      Vector3<T>* tip_correction = nullptr) const noexcept {
    if (!HasOrientation(orientation)) return CoreStatus::kBadOrientation;
    QuadraticMatrix<T> q;
    const Vector3<T> offset = offset_in_machine[orientation];
    return SurfaceCorrectionInMachine<T>(
        machine_from_probe[orientation], QuadraticOf(orientation, &q),
        orientation > 0 ? &offset : nullptr, tip_radius[orientation],
        deflection_in_probe, min_deflection, surface_correction,
        tip_correction);
  }

  template <typename S>
  CoreStatus TipCenterMixed(const Vector3<S>& scale_in_machine,
                            const Vector3<T>& deflection_in_probe,
                            int orientation,
                            Vector3<S>* tip_in_machine) const noexcept {
    if (!HasOrientation(orientation)) return CoreStatus::kBadOrientation;
    QuadraticMatrix<T> q;
    const Vector3<T> offset = offset_in_machine[orientation];
    return TipCenterMixedInMachine<S, T>(
        machine_from_probe[orientation], QuadraticOf(orientation, &q),
        orientation > 0 ? &offset : nullptr, scale_in_machine,
        deflection_in_probe, tip_in_machine);
  }

  template <typename S>
  CoreStatus SurfacePointMixed(
      const Vector3<S>& scale_in_machine,
      const Vector3<T>& deflection_in_probe, int orientation,
      const T& min_deflection, Vector3<S>* surface_in_machine,
      Vector3<S>* tip_in_machine = nullptr) const noexcept {
    if (!HasOrientation(orientation)) return CoreStatus::kBadOrientation;
    QuadraticMatrix<T> q;
    const Vector3<T> offset = offset_in_machine[orientation];
    return SurfacePointMixedInMachine<S, T>(
        machine_from_probe[orientation], QuadraticOf(orientation, &q),
        orientation > 0 ? &offset : nullptr, tip_radius[orientation],
        scale_in_machine, deflection_in_probe, min_deflection,
        surface_in_machine, tip_in_machine);
  }

  // Batched forms for `count` readings of one orientation (see
  // TipCentersInMachine for the arrays and the contract): the orientation is
  // checked once (kBadOrientation: nothing written), its matrix, Q and
  // offset are read once.
  CoreStatus TipCenters(const T* scale_in_machine, const T* deflection_in_probe,
                        int count, int orientation, T* tip_in_machine,
                        BatchReport* report = nullptr) const noexcept {
    if (!HasOrientation(orientation)) {
      if (report != nullptr) *report = BatchReport();
      return CoreStatus::kBadOrientation;
    }
    QuadraticMatrix<T> q;
    const Vector3<T> offset = offset_in_machine[orientation];
    return TipCentersInMachine<T>(
        machine_from_probe[orientation], QuadraticOf(orientation, &q),
        orientation > 0 ? &offset : nullptr, scale_in_machine,
        deflection_in_probe, count, tip_in_machine, report);
  }

  CoreStatus SurfacePoints(const T* scale_in_machine,
                           const T* deflection_in_probe, int count,
                           int orientation, const T& min_deflection,
                           T* surface_in_machine, T* tip_in_machine = nullptr,
                           unsigned char* defined = nullptr,
                           BatchReport* report = nullptr) const noexcept {
    if (!HasOrientation(orientation)) {
      if (report != nullptr) *report = BatchReport();
      return CoreStatus::kBadOrientation;
    }
    QuadraticMatrix<T> q;
    const Vector3<T> offset = offset_in_machine[orientation];
    return SurfacePointsInMachine<T>(
        machine_from_probe[orientation], QuadraticOf(orientation, &q),
        orientation > 0 ? &offset : nullptr, tip_radius[orientation],
        scale_in_machine, deflection_in_probe, count, min_deflection,
        surface_in_machine, tip_in_machine, defined, report);
  }

  // Orientation k's Q copied to *scratch (aligned), or null without
  // quadratic terms.
  const QuadraticMatrix<T>* QuadraticOf(int k,
                                        QuadraticMatrix<T>* scratch) const
      noexcept {
    if (!has_quadratic) return nullptr;
    *scratch = quadratic[k];
    return scratch;
  }
};

}  // namespace core
}  // namespace probecal

#endif  // PROBECAL_CORE_APPLY_H_
