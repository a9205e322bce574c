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
// Per reading (TipCentre, SurfacePoint) or batched over arrays of readings of
// one orientation (TipCentres, SurfacePoints): the batched forms check the
// orientation once, test finiteness without a branch per coordinate and, for
// float and double on x86 (SSE2), compute several readings at once in vector
// registers, for the same bits.
//
// Header-only, no heap, no exceptions, templated on the scalar.
#ifndef PROBECAL_CORE_APPLY_H_
#define PROBECAL_CORE_APPLY_H_

#include <Eigen/Core>
#include <limits>
#include <type_traits>

#include "probecal/core/ensure.h"
#include "probecal/core/types.h"

// The SSE2 kernels of the batched forms. Only where scalar float and double
// arithmetic is SSE2 too (not x87: __SSE2_MATH__), not with FMA (the compiler
// and Eigen's pmadd may fuse a * b + c in the per-point path), and with the
// Eigen whose summation order for A p they mirror (3.4, SSE vectorisation,
// no AVX; see Sse2Tips::Deflections): elsewhere the bits could differ.
#if defined(__SSE2__) && defined(__SSE2_MATH__) && !defined(__FMA__) && \
    defined(EIGEN_VECTORIZE_SSE2) && !defined(EIGEN_VECTORIZE_AVX) &&   \
    EIGEN_VERSION_AT_LEAST(3, 4, 0) && !EIGEN_VERSION_AT_LEAST(3, 4, 90)
#include <emmintrin.h>
#define PROBECAL_CORE_APPLY_SSE2 1
#else
#define PROBECAL_CORE_APPLY_SSE2 0
#endif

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

// What a batched call (TipCentres, SurfacePoints) found, beyond its status.
struct BatchReport {
  int first_non_finite = -1;  // lowest index whose result is not finite
  int num_undefined = 0;      // finite readings without a contact direction
  int first_undefined = -1;   // the lowest of those
};

namespace apply_internal {

// The arithmetic of one reading in the batched forms: d = A p, tip = s + d
// (+ offset), the per-point forms' expressions in their order, so that both
// round identically. Returns whether the tip is finite.
template <bool kWithOffset, typename MatrixA, typename T>
inline bool Tip(const MatrixA& a, const Vector3<T>& offset, const T* s,
                const T* p, Vector3<T>* d, Vector3<T>* tip) noexcept {
  *d = a * Eigen::Map<const Vector3<T>>(p);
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

#if PROBECAL_CORE_APPLY_SSE2
// kPoints readings in three SSE2 registers, transposed to x, y and z
// registers (one reading a lane), so that each lane does the scalar
// operations of Tip() and SurfaceFromTip() in their order. SSE2 add, sub,
// mul, div and sqrt round as the scalar instructions do (IEEE, to nearest):
// the same bits. + - * on the vector types are GCC's and Clang's vector
// extensions (what _mm_add_pd etc. expand to).
template <typename T>
struct Sse2;

template <>
struct Sse2<double> {
  using V = __m128d;
  static constexpr int kPoints = 2;
  static V Set1(double x) noexcept { return _mm_set1_pd(x); }
  static V Add(V a, V b) noexcept { return a + b; }
  static V Sub(V a, V b) noexcept { return a - b; }
  static V Mul(V a, V b) noexcept { return a * b; }
  static V Div(V a, V b) noexcept { return _mm_div_pd(a, b); }
  static V Sqrt(V a) noexcept { return _mm_sqrt_pd(a); }
  static V Or(V a, V b) noexcept { return _mm_or_pd(a, b); }
  static V CmpNge(V a, V b) noexcept { return _mm_cmpnge_pd(a, b); }
  static V CmpNgt(V a, V b) noexcept { return _mm_cmpngt_pd(a, b); }
  static int MoveMask(V a) noexcept { return _mm_movemask_pd(a); }
  static bool AllLanesFinite(V a) noexcept {
    const V zero_or_nan = a - a;  // NOLINT(misc-redundant-expression)
    return _mm_movemask_pd(_mm_cmpunord_pd(zero_or_nan, zero_or_nan)) == 0;
  }
  // v = (x0 y0 | z0 x1 | y1 z1).
  static void Load(const double* v, V* x, V* y, V* z) noexcept {
    const V v0 = _mm_loadu_pd(v);
    const V v1 = _mm_loadu_pd(v + 2);
    const V v2 = _mm_loadu_pd(v + 4);
    *x = _mm_shuffle_pd(v0, v1, 2);
    *y = _mm_shuffle_pd(v0, v2, 1);
    *z = _mm_shuffle_pd(v1, v2, 2);
  }
  static void Store(V x, V y, V z, double* v) noexcept {
    _mm_storeu_pd(v, _mm_unpacklo_pd(x, y));
    _mm_storeu_pd(v + 2, _mm_shuffle_pd(z, x, 2));
    _mm_storeu_pd(v + 4, _mm_unpackhi_pd(y, z));
  }
};

template <>
struct Sse2<float> {
  using V = __m128;
  static constexpr int kPoints = 4;
  static V Set1(float x) noexcept { return _mm_set1_ps(x); }
  static V Add(V a, V b) noexcept { return a + b; }
  static V Sub(V a, V b) noexcept { return a - b; }
  static V Mul(V a, V b) noexcept { return a * b; }
  static V Div(V a, V b) noexcept { return _mm_div_ps(a, b); }
  static V Sqrt(V a) noexcept { return _mm_sqrt_ps(a); }
  static V Or(V a, V b) noexcept { return _mm_or_ps(a, b); }
  static V CmpNge(V a, V b) noexcept { return _mm_cmpnge_ps(a, b); }
  static V CmpNgt(V a, V b) noexcept { return _mm_cmpngt_ps(a, b); }
  static int MoveMask(V a) noexcept { return _mm_movemask_ps(a); }
  static bool AllLanesFinite(V a) noexcept {
    const V zero_or_nan = a - a;  // NOLINT(misc-redundant-expression)
    return _mm_movemask_ps(_mm_cmpunord_ps(zero_or_nan, zero_or_nan)) == 0;
  }
  // v = (x0 y0 z0 x1 | y1 z1 x2 y2 | z2 x3 y3 z3).
  static void Load(const float* v, V* x, V* y, V* z) noexcept {
    const V v0 = _mm_loadu_ps(v);
    const V v1 = _mm_loadu_ps(v + 4);
    const V v2 = _mm_loadu_ps(v + 8);
    const V x2y2x3y3 = _mm_shuffle_ps(v1, v2, _MM_SHUFFLE(2, 1, 3, 2));
    const V y0z0y1z1 = _mm_shuffle_ps(v0, v1, _MM_SHUFFLE(1, 0, 2, 1));
    *x = _mm_shuffle_ps(v0, x2y2x3y3, _MM_SHUFFLE(2, 0, 3, 0));
    *y = _mm_shuffle_ps(y0z0y1z1, x2y2x3y3, _MM_SHUFFLE(3, 1, 2, 0));
    *z = _mm_shuffle_ps(y0z0y1z1, v2, _MM_SHUFFLE(3, 0, 3, 1));
  }
  static void Store(V x, V y, V z, float* v) noexcept {
    const V x0x2y0y2 = _mm_shuffle_ps(x, y, _MM_SHUFFLE(2, 0, 2, 0));
    const V y1y3z1z3 = _mm_shuffle_ps(y, z, _MM_SHUFFLE(3, 1, 3, 1));
    const V z0z2x1x3 = _mm_shuffle_ps(z, x, _MM_SHUFFLE(3, 1, 2, 0));
    _mm_storeu_ps(v,
                  _mm_shuffle_ps(x0x2y0y2, z0z2x1x3, _MM_SHUFFLE(2, 0, 2, 0)));
    _mm_storeu_ps(v + 4,
                  _mm_shuffle_ps(y1y3z1z3, x0x2y0y2, _MM_SHUFFLE(3, 1, 2, 0)));
    _mm_storeu_ps(v + 8,
                  _mm_shuffle_ps(z0z2x1x3, y1y3z1z3, _MM_SHUFFLE(3, 1, 3, 1)));
  }
};

// Tip() on L::kPoints readings: the matrix and offset broadcast once.
template <typename T, bool kWithOffset>
class Sse2Tips {
 public:
  using L = Sse2<T>;
  using V = typename L::V;

  Sse2Tips(const Matrix3<T>& a, const Vector3<T>& offset) noexcept {
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) a_[i][j] = L::Set1(a(i, j));
      offset_[i] = L::Set1(offset(i));
    }
  }

  // d = A p of the readings at p.
  void Deflections(const T* p, V d[3]) const noexcept {
    V p3[3];
    L::Load(p, &p3[0], &p3[1], &p3[2]);
    for (int i = 0; i < 3; ++i) {
      const V x0 = L::Mul(a_[i][0], p3[0]);
      const V x1 = L::Mul(a_[i][1], p3[1]);
      const V x2 = L::Mul(a_[i][2], p3[2]);
      // Eigen 3.4's order in a * p: its packet path (the first two rows of
      // a double matrix) sums (x0 + x1) + x2, its scalar path (the other
      // rows) x0 + (x1 + x2).
      d[i] = std::is_same_v<T, double> && i < 2 ? L::Add(L::Add(x0, x1), x2)
                                                : L::Add(x0, L::Add(x1, x2));
    }
  }

  // tip = s + d (+ offset) of the readings at s.
  void Tips(const T* s, const V d[3], V tip[3]) const noexcept {
    L::Load(s, &tip[0], &tip[1], &tip[2]);
    for (int i = 0; i < 3; ++i) {
      tip[i] = L::Add(tip[i], d[i]);
      if constexpr (kWithOffset) tip[i] = L::Add(tip[i], offset_[i]);
    }
  }

 private:
  V a_[3][3];
  V offset_[3];
};
// SurfacePoint() on one reading in SSE2 registers: x, y, z in the lanes of
// one register (float), or x, y in one and z alone (double, Eigen's own
// split), each lane doing the per-point expressions' operations in Eigen
// 3.4's order (A p as in Sse2Tips::Deflections; squaredNorm x0 + (x1 + x2)
// for float, (x0 + x1) + x2 for double), so the bits are the Eigen path's.
// Fewer instructions than Eigen's code for a 3-vector (float 84 -> 69,
// double 91 -> 69 per reading in a loop, callgrind): the per-point cost is
// instruction throughput. Stores are typed scalar stores: the vector store
// intrinsics may alias anything, and after one the compiler reloads every
// value a caller's loop holds.
struct Sse2Point {
  // x y z 0 from three floats (a 16-byte load could read past them).
  static __m128 LoadXyz(const float* v) noexcept {
    const __m128 xy =
        _mm_loadl_pi(_mm_setzero_ps(), reinterpret_cast<const __m64*>(v));
    return _mm_movelh_ps(xy, _mm_load_ss(v + 2));
  }
  static void StoreXyz(__m128 v, float* out) noexcept {
    _mm_store_ss(out, v);
    _mm_store_ss(out + 1, _mm_shuffle_ps(v, v, _MM_SHUFFLE(1, 1, 1, 1)));
    _mm_store_ss(out + 2, _mm_movehl_ps(v, v));
  }

  // Whether a length (a square root: +0 or more, or NaN) gives a direction
  // as SurfaceFromTip() decides, finite included. length > 0 is its own
  // comparison: folded into the threshold as the smallest denormal it would
  // pass a zero length where the caller runs with denormals-are-zero, as
  // controller firmware often does (then r / 0 gave a NaN surface and kOk).
  template <typename T>
  static bool HasDirection(T length, T min_deflection) noexcept {
    return length >= min_deflection && length > T(0) &&
           length <= std::numeric_limits<T>::max();
  }
  // The status of a length that has none: NaN or infinite, else below the
  // threshold.
  template <typename T>
  static CoreStatus LengthStatus(T length) noexcept {
    return length <= std::numeric_limits<T>::max()
               ? CoreStatus::kUndefinedDirection
               : CoreStatus::kNonFinite;
  }

  // `a`: the column-major 3x3; `offset`: null for the reference orientation.
  static CoreStatus Surface(const float* a, const float* offset,
                            float tip_radius, float min_deflection,
                            const float* s, const float* p, float* surface,
                            float* tip_out) noexcept {
    const __m128 pv = LoadXyz(p);
    // The columns: 16-byte loads at a, a + 3 and a + 5 stay inside the nine
    // entries; lane 3 is another entry, unused (the finiteness test masks
    // it, no result lane reads it).
    const __m128 c0 = _mm_loadu_ps(a);
    const __m128 c1 = _mm_loadu_ps(a + 3);
    const __m128 c2_shifted = _mm_loadu_ps(a + 5);
    const __m128 c2 =
        _mm_shuffle_ps(c2_shifted, c2_shifted, _MM_SHUFFLE(3, 3, 2, 1));
    const __m128 x0 = c0 * _mm_shuffle_ps(pv, pv, 0x00);
    const __m128 x1 = c1 * _mm_shuffle_ps(pv, pv, 0x55);
    const __m128 x2 = c2 * _mm_shuffle_ps(pv, pv, 0xAA);
    const __m128 d = x0 + (x1 + x2);
    __m128 tip = LoadXyz(s) + d;
    if (offset != nullptr) tip = tip + LoadXyz(offset);
    // x - x is +0 for a finite x and NaN otherwise, on purpose.
    const __m128 zero_or_nan = tip - tip;  // NOLINT(misc-redundant-expression)
    if ((_mm_movemask_ps(_mm_cmpunord_ps(zero_or_nan, zero_or_nan)) & 7) != 0) {
      return CoreStatus::kNonFinite;
    }
    if (tip_out != nullptr) StoreXyz(tip, tip_out);
    const __m128 q = d * d;
    // Lane 0: q0 + (q1 + q2); the other lanes are not used. (Building it
    // with _mm_set_ss would zero them through a general register.)
    const __m128 length_v =
        _mm_sqrt_ss(q + (_mm_shuffle_ps(q, q, 0x55) + _mm_movehl_ps(q, q)));
    const float length = _mm_cvtss_f32(length_v);
    if (!HasDirection(length, min_deflection)) return LengthStatus(length);
    const __m128 scale = _mm_div_ss(_mm_set1_ps(tip_radius), length_v);
    StoreXyz(tip - _mm_shuffle_ps(scale, scale, 0) * d, surface);
    return CoreStatus::kOk;
  }

  static CoreStatus Surface(const double* a, const double* offset,
                            double tip_radius, double min_deflection,
                            const double* s, const double* p, double* surface,
                            double* tip_out) noexcept {
    const __m128d p0 = _mm_set1_pd(p[0]);
    const __m128d p1 = _mm_set1_pd(p[1]);
    const __m128d p2 = _mm_set1_pd(p[2]);
    // Rows 0-1 (x0 + x1) + x2 in one register, row 2 x0 + (x1 + x2).
    const __m128d d_xy = (_mm_loadu_pd(a) * p0 + _mm_loadu_pd(a + 3) * p1) +
                         _mm_loadu_pd(a + 6) * p2;
    const double d_z = a[2] * p[0] + (a[5] * p[1] + a[8] * p[2]);
    __m128d tip_xy = _mm_loadu_pd(s) + d_xy;
    double tip_z = s[2] + d_z;
    if (offset != nullptr) {
      tip_xy = tip_xy + _mm_loadu_pd(offset);
      tip_z += offset[2];
    }
    // x - x is +0 for a finite x and NaN otherwise, on purpose.
    const __m128d zero_or_nan_xy =
        tip_xy - tip_xy;  // NOLINT(misc-redundant-expression)
    if (!(_mm_cvtsd_f64(zero_or_nan_xy) +
              _mm_cvtsd_f64(_mm_unpackhi_pd(zero_or_nan_xy, zero_or_nan_xy)) +
              (tip_z - tip_z) ==  // NOLINT(misc-redundant-expression)
          0.0)) {
      return CoreStatus::kNonFinite;
    }
    if (tip_out != nullptr) {
      _mm_store_sd(tip_out, tip_xy);
      _mm_storeh_pd(tip_out + 1, tip_xy);
      tip_out[2] = tip_z;
    }
    const __m128d q_xy = d_xy * d_xy;
    // Lane 0: (q0 + q1) + q2.
    const __m128d q =
        (q_xy + _mm_unpackhi_pd(q_xy, q_xy)) + _mm_set1_pd(d_z * d_z);
    const double length = _mm_cvtsd_f64(_mm_sqrt_sd(q, q));
    if (!HasDirection(length, min_deflection)) return LengthStatus(length);
    const double scale = tip_radius / length;
    const __m128d surface_xy = tip_xy - (_mm_set1_pd(scale) * d_xy);
    _mm_store_sd(surface, surface_xy);
    _mm_storeh_pd(surface + 1, surface_xy);
    surface[2] = tip_z - scale * d_z;
    return CoreStatus::kOk;
  }
};
#endif  // PROBECAL_CORE_APPLY_SSE2

template <typename T, bool kWithOffset>
inline CoreStatus TipLoop(const Matrix3<T>& a_in, const Vector3<T>& offset_in,
                          const T* s, const T* p, int count, T* tip_out,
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
  if constexpr (std::is_same_v<T, float> || std::is_same_v<T, double>) {
    using L = Sse2<T>;
    const Sse2Tips<T, kWithOffset> tips(a, offset);
    // Sum of the tips' coordinates: finite if they all are (an overflow of
    // huge ones only sends the call to the exact second pass).
    typename L::V sum = L::Set1(T(0));
    // Each group is loaded before it is stored: in place works.
    for (; done <= count - L::kPoints; done += L::kPoints) {
      typename L::V d[3], tip[3];
      tips.Deflections(p + 3 * done, d);
      tips.Tips(s + 3 * done, d, tip);
      L::Store(tip[0], tip[1], tip[2], tip_out + 3 * done);
      sum = L::Add(sum, L::Add(L::Add(tip[0], tip[1]), tip[2]));
    }
    if (!L::AllLanesFinite(sum)) {
      finiteness = std::numeric_limits<T>::quiet_NaN();
    }
  }
#endif
  for (int start = done; start < count; start += kBlock) {
    const int m = count - start < kBlock ? count - start : kBlock;
    const int first = 3 * start;
    for (int j = 0; j < m; ++j) {
      Vector3<T> d, tip;
      Tip<kWithOffset>(a, offset, s + first + 3 * j, p + first + 3 * j, &d,
                       &tip);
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

template <typename T, bool kWithOffset>
inline CoreStatus SurfaceLoop(const Matrix3<T>& a_in,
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
  T length_finiteness = T(0);
  bool all_defined = true;
  bool vector_sum_finite = true;
  int done = 0;  // readings the vector loop took
#if PROBECAL_CORE_APPLY_SSE2
  if constexpr (std::is_same_v<T, float> || std::is_same_v<T, double>) {
    using L = Sse2<T>;
    using V = typename L::V;
    const Sse2Tips<T, kWithOffset> tips(a, offset);
    const V radius = L::Set1(tip_radius);
    const V threshold = L::Set1(min_deflection);
    const V zero = L::Set1(T(0));
    // Sum of the surface points' coordinates and the lengths: finite only if
    // every tip and length is and every direction is defined (NaN surface
    // points); an overflow of huge ones only sends the call to the second
    // pass, which is exact.
    V sum = zero;
    // d = A p, |d| and the scale r / |d| of the group at p (all ones, a NaN,
    // where !(|d| >= min_deflection && |d| > 0)): the long chain, with the
    // square root and the division, started one group ahead (software
    // pipelining) so that the out-of-order core overlaps it with the rest.
    struct Contact {
      V d[3], length, undefined, scale;
    };
    const auto start = [&](const T* p_group, Contact* c) noexcept {
      tips.Deflections(p_group, c->d);
      // SurfaceFromTip()'s Eigen squaredNorm: (x0 + x1) + x2 vectorised
      // (double), x0 + (x1 + x2) not (float).
      const V x0 = L::Mul(c->d[0], c->d[0]);
      const V x1 = L::Mul(c->d[1], c->d[1]);
      const V x2 = L::Mul(c->d[2], c->d[2]);
      c->length =
          L::Sqrt(std::is_same_v<T, double> ? L::Add(L::Add(x0, x1), x2)
                                            : L::Add(x0, L::Add(x1, x2)));
      c->undefined =
          L::Or(L::CmpNge(c->length, threshold), L::CmpNgt(c->length, zero));
      c->scale = L::Or(L::Div(radius, c->length), c->undefined);
    };
    const auto finish = [&](const Contact& c) noexcept {
      V tip[3], surface[3];
      tips.Tips(s + 3 * done, c.d, tip);
      for (int k = 0; k < 3; ++k) {
        surface[k] = L::Sub(tip[k], L::Mul(c.scale, c.d[k]));
      }
      L::Store(surface[0], surface[1], surface[2], surface_out + 3 * done);
      if (tip_out != nullptr) {
        L::Store(tip[0], tip[1], tip[2], tip_out + 3 * done);
      }
      if (defined_out != nullptr) {
        const int bits = L::MoveMask(c.undefined);
        for (int k = 0; k < L::kPoints; ++k) {
          defined_out[done + k] =
              static_cast<unsigned char>(((bits >> k) & 1) == 0);
        }
      }
      sum = L::Add(
          sum,
          L::Add(L::Add(L::Add(surface[0], surface[1]), surface[2]), c.length));
    };
    if (count >= L::kPoints) {
      Contact c{};
      start(p, &c);
      for (; done <= count - 2 * L::kPoints; done += L::kPoints) {
        Contact next{};
        start(p + 3 * (done + L::kPoints), &next);
        finish(c);
        c = next;
      }
      finish(c);
      done += L::kPoints;
    }
    vector_sum_finite = L::AllLanesFinite(sum);
  }
#endif
  for (int i = done; i < count; ++i) {
    Vector3<T> d, tip;
    Tip<kWithOffset>(a, offset, s + 3 * i, p + 3 * i, &d, &tip);
    const T length = sqrt(d.squaredNorm());
    const bool has_direction = (length >= min_deflection) & (length > T(0));
    const T scale = tip_radius / length;
    Eigen::Map<Vector3<T>>(surface_out + 3 * i) =
        tip - (has_direction ? scale : nan) * d;
    if (tip_out != nullptr) Eigen::Map<Vector3<T>>(tip_out + 3 * i) = tip;
    if (defined_out != nullptr) defined_out[i] = has_direction;
    // x - x: NaN for a non-finite x (FinitenessSum), on purpose.
    tip_finiteness += tip - tip;           // NOLINT(misc-redundant-expression)
    length_finiteness += length - length;  // NOLINT(misc-redundant-expression)
    all_defined &= has_direction;
  }
  BatchReport found;
  if (!(AllFinite(tip_finiteness) & IsFiniteValue(length_finiteness) &
        all_defined & vector_sum_finite)) {
    for (int i = 0; i < count; ++i) {  // rare: find the exceptions
      Vector3<T> d, tip;
      const bool finite =
          Tip<kWithOffset>(a, offset, s + 3 * i, p + 3 * i, &d, &tip);
      const T length = sqrt(d.squaredNorm());
      if (!(finite & IsFiniteValue(length))) {
        if (found.first_non_finite < 0) found.first_non_finite = i;
      } else if (!(length >= min_deflection && length > T(0)) &&
                 found.num_undefined++ == 0) {
        found.first_undefined = i;
      }
    }
  }
  if (report != nullptr) *report = found;
  if (found.first_non_finite >= 0) return CoreStatus::kNonFinite;
  return found.num_undefined > 0 ? CoreStatus::kUndefinedDirection
                                 : CoreStatus::kOk;
}

}  // namespace apply_internal

// Batched forms on plain arrays, for readings of one head orientation: the
// i-th reading is scale_in_machine[3i .. 3i+2] and deflection_in_probe[3i ..
// 3i+2] (x, y, z; a std::vector<Vector3<T>>'s data() or a T[count][3]), and
// its results go to the same places of the output arrays. `offset_in_machine`
// is the orientation's offset, or null for the reference orientation (nothing
// is added). Each result is bit for bit what the per-point call
// (ProbeCalibration::TipCentre, SurfacePoint) gives for that reading: the
// same expressions in the same order (and no FMA contraction that one form
// gets and the other does not: both inline the same Tip(); the SSE2 kernels,
// built only without FMA, do Eigen's operations lane by lane).
//
// Aliasing: TipCentres may write in place (tip_in_machine ==
// scale_in_machine or deflection_in_probe); the outputs of SurfacePoints must
// not overlap its inputs (its exception pass rereads them). No other overlap.
//
// Contract: every reading is computed and its outputs written, whatever the
// others are; the status is then, by precedence,
//   kInvalidArgument     count < 0, or a null array with count > 0 (nothing
//                        written);
//   kNonFinite           some result (the tip, or |A p| for surface points)
//                        is not finite; report->first_non_finite is the
//                        lowest such index; those readings' outputs are
//                        unspecified, the others' are valid;
//   kUndefinedDirection  (surface points) every result is finite, but
//                        report->num_undefined readings, the first at
//                        report->first_undefined, have |A p| below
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
inline CoreStatus TipCentresInMachine(const Matrix3<T>& machine_from_probe,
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
  if (offset_in_machine != nullptr) {
    return apply_internal::TipLoop<T, true>(
        machine_from_probe, *offset_in_machine, scale_in_machine,
        deflection_in_probe, count, tip_in_machine, report);
  }
  return apply_internal::TipLoop<T, false>(
      machine_from_probe, Vector3<T>::Zero(), scale_in_machine,
      deflection_in_probe, count, tip_in_machine, report);
}

template <typename T>
inline CoreStatus SurfacePointsInMachine(
    const Matrix3<T>& machine_from_probe, const Vector3<T>* offset_in_machine,
    const T& tip_radius, const T* scale_in_machine,
    const T* deflection_in_probe, int count, const T& min_deflection,
    T* surface_in_machine, T* tip_in_machine = nullptr,
    unsigned char* defined = nullptr, BatchReport* report = nullptr) noexcept {
  if (report != nullptr) *report = BatchReport();
  if (count < 0) return CoreStatus::kInvalidArgument;
  if (count == 0) return CoreStatus::kOk;
  if (scale_in_machine == nullptr || deflection_in_probe == nullptr ||
      surface_in_machine == nullptr) {
    return CoreStatus::kInvalidArgument;
  }
  if (offset_in_machine != nullptr) {
    return apply_internal::SurfaceLoop<T, true>(
        machine_from_probe, *offset_in_machine, tip_radius, min_deflection,
        scale_in_machine, deflection_in_probe, count, surface_in_machine,
        tip_in_machine, defined, report);
  }
  return apply_internal::SurfaceLoop<T, false>(
      machine_from_probe, Vector3<T>::Zero(), tip_radius, min_deflection,
      scale_in_machine, deflection_in_probe, count, surface_in_machine,
      tip_in_machine, defined, report);
}

template <typename T, int kMaxOrientations = kDefaultMaxOrientations>
struct ProbeCalibration {
  static_assert(kMaxOrientations >= 1, "at least the reference orientation");
  static constexpr int kCapacity = kMaxOrientations;

  StoredMatrix3<T> machine_from_probe;
  T tip_radius = T(0);
  int num_orientations = 1;  // 1 .. kMaxOrientations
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
  // the tip centre even when the direction is undefined. A p is computed
  // once, for the tip and the direction.
  CoreStatus SurfacePoint(const Vector3<T>& scale_in_machine,
                          const Vector3<T>& deflection_in_probe,
                          int orientation, const T& min_deflection,
                          Vector3<T>* surface_in_machine,
                          Vector3<T>* tip_in_machine = nullptr) const noexcept {
    if (!HasOrientation(orientation)) return CoreStatus::kBadOrientation;
#if PROBECAL_CORE_APPLY_SSE2
    if constexpr (std::is_same_v<T, float> || std::is_same_v<T, double>) {
      return apply_internal::Sse2Point::Surface(
          machine_from_probe.data(),
          orientation > 0 ? offset_in_machine[orientation].data() : nullptr,
          tip_radius, min_deflection, scale_in_machine.data(),
          deflection_in_probe.data(), surface_in_machine->data(),
          tip_in_machine != nullptr ? tip_in_machine->data() : nullptr);
    }
#endif
    const Vector3<T> deflection_in_machine =
        machine_from_probe * deflection_in_probe;
    Vector3<T> tip = scale_in_machine + deflection_in_machine;
    if (orientation > 0) tip += offset_in_machine[orientation];
    if (!AllFinite(tip)) return CoreStatus::kNonFinite;
    if (tip_in_machine != nullptr) *tip_in_machine = tip;
    return SurfaceFromTip(tip, deflection_in_machine, tip_radius,
                          min_deflection, surface_in_machine);
  }

  // Batched forms for `count` readings of one orientation (see
  // TipCentresInMachine for the arrays and the contract): the orientation is
  // checked once (kBadOrientation: nothing written), the matrix and offset
  // are read once.
  CoreStatus TipCentres(const T* scale_in_machine, const T* deflection_in_probe,
                        int count, int orientation, T* tip_in_machine,
                        BatchReport* report = nullptr) const noexcept {
    if (!HasOrientation(orientation)) {
      if (report != nullptr) *report = BatchReport();
      return CoreStatus::kBadOrientation;
    }
    const Vector3<T> offset = offset_in_machine[orientation];
    return TipCentresInMachine<T>(
        machine_from_probe, orientation > 0 ? &offset : nullptr,
        scale_in_machine, deflection_in_probe, count, tip_in_machine, report);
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
    const Vector3<T> offset = offset_in_machine[orientation];
    return SurfacePointsInMachine<T>(
        machine_from_probe, orientation > 0 ? &offset : nullptr, tip_radius,
        scale_in_machine, deflection_in_probe, count, min_deflection,
        surface_in_machine, tip_in_machine, defined, report);
  }
};

}  // namespace core
}  // namespace probecal

#endif  // PROBECAL_CORE_APPLY_H_
