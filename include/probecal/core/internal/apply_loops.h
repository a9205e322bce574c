// The loops behind the batched apply functions (TipCentersInMachine,
// SurfacePointsInMachine in probecal/core/apply.h): the readings of one
// orientation, the SSE2 kernels (internal/apply_sse2.h) first where they are
// built (linear frames only), the rest with the per-point expressions;
// finiteness checked without a branch per reading, and a second pass that
// finds the exceptions only when there are some.
#ifndef PROBECAL_CORE_INTERNAL_APPLY_LOOPS_H_
#define PROBECAL_CORE_INTERNAL_APPLY_LOOPS_H_

// First, before Eigen: it decides eigen_assert (see there).
#include "probecal/core/ensure.h"

#include <Eigen/Core>
#include <limits>
#include <type_traits>

#include "probecal/core/internal/apply_sse2.h"
#include "probecal/core/probe_model.h"
#include "probecal/core/types.h"

namespace probecal {
namespace core {
namespace internal {

// The arithmetic of one reading in the batched forms: d = A p (+ Q m(p)),
// tip = s + d (+ offset), the per-point forms' expressions in their order
// (DeflectionInMachine in apply.h), so that both round identically; q is
// read only with kQuadratic (and may be null without). Returns whether the
// tip is finite.
template <bool kWithOffset, bool kQuadratic, typename MatrixA, typename T>
inline bool Tip(const MatrixA& a, const QuadraticMatrix<T>* q,
                const Vector3<T>& offset, const T* s, const T* p,
                Vector3<T>* d, Vector3<T>* tip) noexcept {
  const Eigen::Map<const Vector3<T>> deflection(p);
  *d = a * deflection;
  if constexpr (kQuadratic) *d += *q * QuadraticTermsOf<T>(deflection);
  *tip = Eigen::Map<const Vector3<T>>(s) + *d;
  if constexpr (kWithOffset) *tip += offset;
  // & rather than &&: no branch per coordinate.
  return IsFiniteValue((*tip)(0)) & IsFiniteValue((*tip)(1)) &
         IsFiniteValue((*tip)(2));
}

// Readings per block of the tip loop: a block's tips are checked for
// finiteness in one vectorised pass while they are in L1.
inline constexpr int kBlock = 16;

// Sum of x - x over values[0 .. n-1]: +0 if all are finite, NaN otherwise.
// Vectorised by Eigen, no branch; x - x is not folded without -ffast-math.
template <typename T>
inline T FinitenessSum(const T* values, int n) noexcept {
  const Eigen::Map<const Eigen::Array<T, Eigen::Dynamic, 1>> v(values, n);
  return (v - v).sum();  // NOLINT(misc-redundant-expression): see above
}

// The lowest index i < count whose 3-vector at values[3i] is not finite, or
// -1: the slow path, after FinitenessSum said there is one.
template <typename T>
inline int FirstNonFinite(const T* values, int count) noexcept {
  for (int i = 0; i < count; ++i) {
    if (!AllFinite(Eigen::Map<const Vector3<T>>(values + 3 * i))) return i;
  }
  return -1;
}

template <typename T, bool kWithOffset, bool kQuadratic>
inline CoreStatus TipLoop(const Matrix3<T>& a_in,
                          const QuadraticMatrix<T>* q,
                          const Vector3<T>& offset_in, const T* s, const T* p,
                          int count, T* tip_out,
                          BatchReport* report) noexcept {
  // Locals: the compiler can keep them in registers (references would be
  // reloaded after every output store, which might alias them).
  // NOLINTNEXTLINE(performance-unnecessary-copy-initialization): on purpose
  const Matrix3<T> a = a_in;
  // NOLINTNEXTLINE(performance-unnecessary-copy-initialization): on purpose
  const Vector3<T> offset = offset_in;
  T finiteness = T(0);
  int done = 0;  // readings the vector loop took
#if PROBECAL_CORE_APPLY_SSE2
  if constexpr (!kQuadratic &&
                (std::is_same_v<T, float> || std::is_same_v<T, double>)) {
    bool sum_finite = true;
    done = Sse2TipLoop<T, kWithOffset>(a, offset, s, p, count, tip_out,
                                       &sum_finite);
    if (!sum_finite) finiteness = std::numeric_limits<T>::quiet_NaN();
  }
#endif
  for (int start = done; start < count; start += kBlock) {
    const int m = count - start < kBlock ? count - start : kBlock;
    const int first = 3 * start;
    for (int j = 0; j < m; ++j) {
      Vector3<T> d, tip;
      Tip<kWithOffset, kQuadratic>(a, q, offset, s + first + 3 * j,
                                   p + first + 3 * j, &d, &tip);
      Eigen::Map<Vector3<T>>(tip_out + first + 3 * j) = tip;
    }
    finiteness += FinitenessSum(tip_out + first, 3 * m);
  }
  if (IsFiniteValue(finiteness)) return CoreStatus::kOk;
  // The vector loop's sum may also have overflowed: only this decides.
  const int first_non_finite = FirstNonFinite(tip_out, count);
  if (first_non_finite < 0) return CoreStatus::kOk;
  if (report != nullptr) report->first_non_finite = first_non_finite;
  return CoreStatus::kNonFinite;
}

template <typename T, bool kWithOffset, bool kQuadratic>
inline CoreStatus SurfaceLoop(const Matrix3<T>& a_in,
                              const QuadraticMatrix<T>* q,
                              const Vector3<T>& offset_in,
                              const T& tip_radius_in,
                              const T& min_deflection_in, const T* s,
                              const T* p, int count, T* surface_out, T* tip_out,
                              unsigned char* defined_out,
                              BatchReport* report) noexcept {
  // Locals: the compiler can keep them in registers (references would be
  // reloaded after every output store, which might alias them).
  // NOLINTNEXTLINE(performance-unnecessary-copy-initialization): on purpose
  const Matrix3<T> a = a_in;
  // NOLINTNEXTLINE(performance-unnecessary-copy-initialization): on purpose
  const Vector3<T> offset = offset_in;
  const T tip_radius = tip_radius_in;
  const T min_deflection = min_deflection_in;
  using std::sqrt;
  const T nan = T(std::numeric_limits<double>::quiet_NaN());
  Vector3<T> tip_finiteness = Vector3<T>::Zero();
  Vector3<T> surface_finiteness = Vector3<T>::Zero();
  T length_finiteness = T(0);
  bool all_defined = true;
  bool vector_sum_finite = true;
  int done = 0;  // readings the vector loop took
#if PROBECAL_CORE_APPLY_SSE2
  if constexpr (!kQuadratic &&
                (std::is_same_v<T, float> || std::is_same_v<T, double>)) {
    done = Sse2SurfaceLoop<T, kWithOffset>(
        a, offset, tip_radius, min_deflection, s, p, count, surface_out,
        tip_out, defined_out, &vector_sum_finite);
  }
#endif
  for (int i = done; i < count; ++i) {
    Vector3<T> d, tip;
    Tip<kWithOffset, kQuadratic>(a, q, offset, s + 3 * i, p + 3 * i, &d,
                                 &tip);
    const T length = sqrt(d.squaredNorm());
    const bool has_direction = (length >= min_deflection) & (length > T(0));
    const T scale = tip_radius / length;
    const Vector3<T> surface = tip - (has_direction ? scale : nan) * d;
    Eigen::Map<Vector3<T>>(surface_out + 3 * i) = surface;
    if (tip_out != nullptr) Eigen::Map<Vector3<T>>(tip_out + 3 * i) = tip;
    if (defined_out != nullptr) defined_out[i] = has_direction;
    // x - x: NaN for a non-finite x (FinitenessSum), on purpose; the surface
    // point only where it is defined (a huge tip radius overflows it).
    tip_finiteness += tip - tip;           // NOLINT(misc-redundant-expression)
    length_finiteness += length - length;  // NOLINT(misc-redundant-expression)
    // NOLINTNEXTLINE(misc-redundant-expression): x - x, as above
    surface_finiteness += has_direction ? Vector3<T>(surface - surface)
                                        : Vector3<T>::Zero();
    all_defined &= has_direction;
  }
  BatchReport found;
  if (!(AllFinite(tip_finiteness) & AllFinite(surface_finiteness) &
        IsFiniteValue(length_finiteness) & all_defined & vector_sum_finite)) {
    for (int i = 0; i < count; ++i) {  // rare: find the exceptions
      Vector3<T> d, tip;
      const bool finite =
          Tip<kWithOffset, kQuadratic>(a, q, offset, s + 3 * i, p + 3 * i, &d,
                                 &tip);
      const T length = sqrt(d.squaredNorm());
      const bool has_direction = length >= min_deflection && length > T(0);
      if (!(finite & IsFiniteValue(length)) ||
          (has_direction &&
           !AllFinite(Eigen::Map<const Vector3<T>>(surface_out + 3 * i)))) {
        if (found.first_non_finite < 0) found.first_non_finite = i;
      } else if (!has_direction && found.num_undefined++ == 0) {
        found.first_undefined = i;
      }
    }
  }
  if (report != nullptr) *report = found;
  if (found.first_non_finite >= 0) return CoreStatus::kNonFinite;
  return found.num_undefined > 0 ? CoreStatus::kUndefinedDirection
                                 : CoreStatus::kOk;
}

}  // namespace internal
}  // namespace core
}  // namespace probecal

#endif  // PROBECAL_CORE_INTERNAL_APPLY_LOOPS_H_
