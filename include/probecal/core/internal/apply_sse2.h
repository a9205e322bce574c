// SSE2 kernels of the batched apply loops (internal/apply_loops.h): several
// readings of one orientation at once in vector registers, for the bits of
// the per-point expressions (probecal/core/apply.h).
//
// Only where scalar float and double arithmetic is SSE2 too (not x87:
// __SSE2_MATH__), not with FMA (the compiler and Eigen's pmadd may fuse
// a * b + c in the per-point path), and with the Eigen whose summation order
// for A p they mirror (3.4, SSE vectorisation, no AVX; see
// Sse2Tips::Deflections): elsewhere the bits could differ, and
// PROBECAL_CORE_APPLY_SSE2 is 0.
#ifndef PROBECAL_CORE_INTERNAL_APPLY_SSE2_H_
#define PROBECAL_CORE_INTERNAL_APPLY_SSE2_H_

// First, before Eigen: it decides eigen_assert (see there).
#include "probecal/core/ensure.h"

#include <Eigen/Core>
#include <type_traits>

#include "probecal/core/types.h"

#if defined(__SSE2__) && defined(__SSE2_MATH__) && !defined(__FMA__) && \
    defined(EIGEN_VECTORIZE_SSE2) && !defined(EIGEN_VECTORIZE_AVX) &&   \
    EIGEN_VERSION_AT_LEAST(3, 4, 0) && !EIGEN_VERSION_AT_LEAST(3, 4, 90)
#include <emmintrin.h>
#define PROBECAL_CORE_APPLY_SSE2 1
#else
#define PROBECAL_CORE_APPLY_SSE2 0
#endif

#if PROBECAL_CORE_APPLY_SSE2
namespace probecal {
namespace core {
namespace internal {

// kPoints readings in three SSE2 registers, transposed to x, y and z
// registers (one reading a lane), so that each lane does the scalar
// operations of the per-point expressions in their order. SSE2 add, sub,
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

// d = A p and tip = s + d (+ offset) on L::kPoints readings: the matrix and
// offset broadcast once.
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

// The tip centers of the first readings of `count`, kPoints at a time, into
// tip_out; returns how many it took (the rest is the caller's). Each group is
// loaded before it is stored: in place works. *sum_finite says whether the
// sum of their coordinates is finite: it is if they all are (an overflow of
// huge ones only sends the caller to its exact second pass).
template <typename T, bool kWithOffset>
inline int Sse2TipLoop(const Matrix3<T>& a, const Vector3<T>& offset,
                       const T* s, const T* p, int count, T* tip_out,
                       bool* sum_finite) noexcept {
  using L = Sse2<T>;
  const Sse2Tips<T, kWithOffset> tips(a, offset);
  typename L::V sum = L::Set1(T(0));
  int done = 0;
  for (; done <= count - L::kPoints; done += L::kPoints) {
    typename L::V d[3], tip[3];
    tips.Deflections(p + 3 * done, d);
    tips.Tips(s + 3 * done, d, tip);
    L::Store(tip[0], tip[1], tip[2], tip_out + 3 * done);
    sum = L::Add(sum, L::Add(L::Add(tip[0], tip[1]), tip[2]));
  }
  *sum_finite = L::AllLanesFinite(sum);
  return done;
}

// The surface points (and tips, and defined flags, where those are not null)
// of the first readings of `count`, kPoints at a time; returns how many it
// took. A reading without a direction (!(|d| >= min_deflection && |d| > 0))
// gets a NaN surface point and defined 0. *sum_finite says whether the sum of
// the surface points' coordinates and the lengths is finite: only if every
// tip and length is and every direction is defined (an overflow of huge ones
// only sends the caller to its exact second pass).
template <typename T, bool kWithOffset>
inline int Sse2SurfaceLoop(const Matrix3<T>& a, const Vector3<T>& offset,
                           T tip_radius, T min_deflection, const T* s,
                           const T* p, int count, T* surface_out, T* tip_out,
                           unsigned char* defined_out,
                           bool* sum_finite) noexcept {
  using L = Sse2<T>;
  using V = typename L::V;
  const Sse2Tips<T, kWithOffset> tips(a, offset);
  const V radius = L::Set1(tip_radius);
  const V threshold = L::Set1(min_deflection);
  const V zero = L::Set1(T(0));
  V sum = zero;
  int done = 0;
  // d = A p, |d| and the scale r / |d| of the group at p (all ones, a NaN,
  // where there is no direction): the long chain, with the square root and
  // the division, started one group ahead (software pipelining) so that the
  // out-of-order core overlaps it with the rest.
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
  *sum_finite = L::AllLanesFinite(sum);
  return done;
}

}  // namespace internal
}  // namespace core
}  // namespace probecal
#endif  // PROBECAL_CORE_APPLY_SSE2

#endif  // PROBECAL_CORE_INTERNAL_APPLY_SSE2_H_
