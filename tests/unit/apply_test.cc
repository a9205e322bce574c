// Applying a calibration (docs/method.md M1, M4): tip center and surface
// point in float and double against hand-computed values, per point and
// batched. The batched loops and their SSE2 kernels (internal/apply_loops.h,
// internal/apply_sse2.h) are internal and tested here, through the batched
// forms.
#include "probecal/core/apply.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

#if defined(__SSE2__)
#include <xmmintrin.h>
#endif

#include "test_tolerances.h"

namespace probecal::core {
namespace {

using test::RoundingTolAt;

template <typename T>
class ApplyTest : public ::testing::Test {
 protected:
  // A = [[0,-1,0],[1,0,0],[0,0,2]] (probe turned 90 degrees about Z, Z gain
  // 2), r = 2 mm, orientation 1 offset (10, 20, 30) mm.
  void SetUp() override {
    cal_.SetIdentity();
    Matrix3<T> a;
    a << T(0), T(-1), T(0), T(1), T(0), T(0), T(0), T(0), T(2);
    cal_.SetSharedFrame(a, T(2));
    cal_.num_orientations = 2;
    cal_.offset_in_machine[1] = StoredVector3<T>(T(10), T(20), T(30));
  }
  ProbeCalibration<T> cal_;
};
using Scalars = ::testing::Types<float, double>;
TYPED_TEST_SUITE(ApplyTest, Scalars);

TYPED_TEST(ApplyTest, TipCenterHandComputed) {
  using T = TypeParam;
  const Vector3<T> s(T(100), T(200), T(300));
  const Vector3<T> p(T(0.03), T(0.04), T(0.05));
  // A p = (-0.04, 0.03, 0.10).
  Vector3<T> tip;
  ASSERT_EQ(this->cal_.TipCenter(s, p, 0, &tip), CoreStatus::kOk);
  const T tol = RoundingTolAt(T(300));
  EXPECT_NEAR(tip(0), T(99.96), tol);
  EXPECT_NEAR(tip(1), T(200.03), tol);
  EXPECT_NEAR(tip(2), T(300.10), tol);
  ASSERT_EQ(this->cal_.TipCenter(s, p, 1, &tip), CoreStatus::kOk);
  EXPECT_NEAR(tip(0), T(109.96), tol);
  EXPECT_NEAR(tip(1), T(220.03), tol);
  EXPECT_NEAR(tip(2), T(330.10), tol);
}

TYPED_TEST(ApplyTest, SurfacePointOppositeTheDeflection) {
  using T = TypeParam;
  const Vector3<T> s(T(0), T(0), T(25));
  // Deflection along probe +X -> machine +Y (A's first column), 0.05 mm:
  // the contact lies r = 2 mm along machine -Y from the tip center.
  const Vector3<T> p(T(0.05), T(0), T(0));
  Vector3<T> surface, tip;
  ASSERT_EQ(this->cal_.SurfacePoint(s, p, 0, T(kDefaultMinDeflection), &surface,
                                    &tip),
            CoreStatus::kOk);
  const T tol = RoundingTolAt(T(25));
  EXPECT_NEAR(tip(1), T(0.05), tol);
  EXPECT_NEAR(surface(0), T(0), tol);
  EXPECT_NEAR(surface(1), T(0.05) - T(2), tol);
  EXPECT_NEAR(surface(2), T(25), tol);
  EXPECT_NEAR((surface - tip).norm(), this->cal_.tip_radius[0], tol);
}

TYPED_TEST(ApplyTest, SmallDeflectionHasNoDirection) {
  using T = TypeParam;
  const Vector3<T> s(T(1), T(2), T(3));
  const Vector3<T> p(T(0.0004), T(0), T(0));  // 0.4 um < 1 um threshold
  Vector3<T> surface(T(-1), T(-1), T(-1)), tip;
  EXPECT_EQ(this->cal_.SurfacePoint(s, p, 0, T(kDefaultMinDeflection), &surface,
                                    &tip),
            CoreStatus::kUndefinedDirection);
  EXPECT_EQ(surface, Vector3<T>(T(-1), T(-1), T(-1))) << "left untouched";
  EXPECT_NEAR(tip(1), T(2.0004), RoundingTolAt(T(3)));
  const Vector3<T> zero = Vector3<T>::Zero();
  EXPECT_EQ(this->cal_.SurfacePoint(s, zero, 0, T(0), &surface),
            CoreStatus::kUndefinedDirection);
}

TYPED_TEST(ApplyTest, BadOrientationAndNonFinite) {
  using T = TypeParam;
  const Vector3<T> s(T(1), T(2), T(3));
  const Vector3<T> p(T(0.05), T(0), T(0));
  Vector3<T> tip;
  EXPECT_EQ(this->cal_.TipCenter(s, p, 2, &tip), CoreStatus::kBadOrientation);
  EXPECT_EQ(this->cal_.TipCenter(s, p, -1, &tip), CoreStatus::kBadOrientation);
  const Vector3<T> bad(std::numeric_limits<T>::quiet_NaN(), T(0), T(0));
  EXPECT_EQ(this->cal_.TipCenter(bad, p, 0, &tip), CoreStatus::kNonFinite);
  Vector3<T> surface;
  EXPECT_EQ(this->cal_.SurfacePoint(s, bad, 0, T(0), &surface),
            CoreStatus::kNonFinite);
}

// --- Batched forms ---------------------------------------------------------

// Bitwise equality (EXPECT_EQ on values would let -0 == +0 pass).
template <typename T>
bool SameBits(const Vector3<T>& a, const T* b) {
  return std::memcmp(a.data(), b, 3 * sizeof(T)) == 0;
}

// Readings of a scan with a few deflections below the 1 um threshold; 1003
// of them, so the tip loop's last block of 16 is partial.
template <typename T>
struct Readings {
  std::vector<Vector3<T>> scale, deflection;
  explicit Readings(int n) {
    std::mt19937 engine(7);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (int i = 0; i < n; ++i) {
      Eigen::Vector3d dir(u(engine), u(engine), u(engine));
      dir.normalize();
      const double depth = i % 97 == 5 ? 4e-4 : 0.05 + 0.125 * (1 + u(engine));
      scale.push_back(
          (Eigen::Vector3d(250, -120, -380) + 30 * dir - depth * dir)
              .cast<T>());
      deflection.push_back((depth * dir).cast<T>());
    }
  }
  int size() const { return static_cast<int>(scale.size()); }
};

TYPED_TEST(ApplyTest, BatchEqualsPerPointBitForBit) {
  using T = TypeParam;
  const Readings<T> r(1003);
  const int n = r.size();
  const T min_deflection = T(kDefaultMinDeflection);
  for (int k = 0; k < 2; ++k) {  // without and with the offset
    std::vector<Vector3<T>> tips(n), surfaces(n), surface_tips(n);
    std::vector<unsigned char> defined(n, 7);
    BatchReport report;
    ASSERT_EQ(this->cal_.TipCenters(r.scale[0].data(), r.deflection[0].data(),
                                    n, k, tips[0].data(), &report),
              CoreStatus::kOk);
    EXPECT_EQ(report.first_non_finite, -1);
    EXPECT_EQ(this->cal_.SurfacePoints(
                  r.scale[0].data(), r.deflection[0].data(), n, k,
                  min_deflection, surfaces[0].data(), surface_tips[0].data(),
                  defined.data(), &report),
              CoreStatus::kUndefinedDirection);
    int undefined = 0, first_undefined = -1;
    for (int i = 0; i < n; ++i) {
      Vector3<T> tip, surface, tip2;
      ASSERT_EQ(this->cal_.TipCenter(r.scale[i], r.deflection[i], k, &tip),
                CoreStatus::kOk);
      EXPECT_TRUE(SameBits(tip, tips[i].data())) << i;
      EXPECT_TRUE(SameBits(tip, surface_tips[i].data())) << i;
      const CoreStatus status = this->cal_.SurfacePoint(
          r.scale[i], r.deflection[i], k, min_deflection, &surface, &tip2);
      EXPECT_TRUE(SameBits(tip2, tips[i].data())) << i;
      if (status == CoreStatus::kOk) {
        EXPECT_EQ(defined[i], 1) << i;
        EXPECT_TRUE(SameBits(surface, surfaces[i].data())) << i;
      } else {
        ASSERT_EQ(status, CoreStatus::kUndefinedDirection) << i;
        EXPECT_EQ(defined[i], 0) << i;
        EXPECT_TRUE(surfaces[i].array().isNaN().all()) << i;
        if (undefined++ == 0) first_undefined = i;
      }
    }
    EXPECT_EQ(undefined, 11);  // i % 97 == 5 for i < 1003
    EXPECT_EQ(report.num_undefined, undefined);
    EXPECT_EQ(report.first_undefined, first_undefined);
    EXPECT_EQ(report.first_non_finite, -1);
  }
}

TYPED_TEST(ApplyTest, PerPointAndBatchEqualTheEigenExpressionsBitForBit) {
  // Per point and batched (SSE2 kernels for float and double where they are
  // built), tip and surface must have the bits of the Eigen expressions of
  // the header comment, for a matrix with no zero entries (so that the
  // summation order shows), with and without the offset; with one shared
  // frame, and with a frame and second-order terms Q per orientation (d =
  // A_k p + Q_k m(p), the scalar loops: no SSE2 kernel for Q).
  using T = TypeParam;
  ProbeCalibration<T> cal;
  cal.SetIdentity();
  Matrix3<T> full;
  full << T(1.0123), T(-0.0217), T(0.0431), T(0.0189), T(0.9871), T(-0.0333),
      T(-0.0521), T(0.0277), T(1.0049);
  cal.SetSharedFrame(full, T(2.5));
  cal.num_orientations = 2;
  cal.offset_in_machine[1] = StoredVector3<T>(T(10.25), T(-20.5), T(30.125));
  const Readings<T> r(1003);
  const int n = r.size();
  const T min_deflection = T(kDefaultMinDeflection);
  for (const bool own_frames : {false, true}) {
    if (own_frames) {
      cal.machine_from_probe[1] = full.transpose();
      cal.tip_radius[1] = T(1.75);
      cal.has_quadratic = true;
      for (int k = 0; k < 2; ++k) {
        for (int j = 0; j < 18; ++j) {
          cal.quadratic[k](j / 6, j % 6) = T(0.01) * T(j % 5 - 2 + k);
        }
      }
    }
    for (int k = 0; k < 2; ++k) {
      const Matrix3<T> a = cal.machine_from_probe[k];
      const QuadraticMatrix<T> q = cal.quadratic[k];
      std::vector<Vector3<T>> tips(n), surfaces(n), surface_tips(n);
      ASSERT_EQ(cal.TipCenters(r.scale[0].data(), r.deflection[0].data(), n, k,
                               tips[0].data()),
                CoreStatus::kOk);
      ASSERT_EQ(cal.SurfacePoints(r.scale[0].data(), r.deflection[0].data(), n,
                                  k, min_deflection, surfaces[0].data(),
                                  surface_tips[0].data()),
                CoreStatus::kUndefinedDirection);
      int undefined = 0;
      for (int i = 0; i < n; ++i) {
        Vector3<T> d = a * r.deflection[i];
        if (own_frames) d += q * QuadraticTermsOf<T>(r.deflection[i]);
        Vector3<T> tip = r.scale[i] + d;
        if (k > 0) tip += cal.offset_in_machine[k];
        Vector3<T> expected;
        const CoreStatus expected_status =
            SurfaceFromTip(tip, d, cal.tip_radius[k], min_deflection,
                           &expected);
        EXPECT_TRUE(SameBits(tip, tips[i].data())) << i;
        EXPECT_TRUE(SameBits(tip, surface_tips[i].data())) << i;
        Vector3<T> surface, surface_tip;
        const CoreStatus status =
            cal.SurfacePoint(r.scale[i], r.deflection[i], k, min_deflection,
                             &surface, &surface_tip);
        ASSERT_EQ(status, expected_status) << i;
        EXPECT_TRUE(SameBits(tip, surface_tip.data())) << i;
        if (status == CoreStatus::kOk) {
          EXPECT_TRUE(SameBits(expected, surface.data())) << i;
          EXPECT_TRUE(SameBits(expected, surfaces[i].data())) << i;
        } else {
          EXPECT_TRUE(surfaces[i].array().isNaN().all()) << i;
          ++undefined;
        }
      }
      EXPECT_EQ(undefined, 11);  // i % 97 == 5 for i < 1003
    }
  }
  // Non-finite input, and a deflection whose squared length overflows.
  Vector3<T> surface, tip;
  const Vector3<T> s(T(1), T(2), T(3));
  EXPECT_EQ(cal.SurfacePoint(
                Vector3<T>(T(1), std::numeric_limits<T>::infinity(), T(3)),
                Vector3<T>(T(0.1), T(0), T(0)), 0, min_deflection, &surface),
            CoreStatus::kNonFinite);
  const T huge = std::sqrt(std::numeric_limits<T>::max());
  EXPECT_EQ(cal.SurfacePoint(s, Vector3<T>(huge, huge, T(0)), 0, min_deflection,
                             &surface, &tip),
            CoreStatus::kNonFinite);
  EXPECT_EQ(
      cal.SurfacePoint(s, Vector3<T>(T(0), T(0), T(0)), 1, T(0), &surface),
      CoreStatus::kUndefinedDirection);
}

#if defined(__SSE2__)
TYPED_TEST(ApplyTest, ZeroDeflectionHasNoDirectionWithDenormalsAreZero) {
  // Controller firmware often runs with denormals-are-zero and
  // flush-to-zero (MXCSR DAZ | FTZ). A zero deflection must still have no
  // direction at min_deflection 0, per point and batched, not give r / 0
  // (a NaN surface point) with kOk.
  using T = TypeParam;
  ProbeCalibration<T> cal;
  cal.SetIdentity();
  cal.SetSharedFrame(Matrix3<T>::Identity(), T(2));
  cal.num_orientations = 2;
  const Vector3<T> s(T(1), T(2), T(3));
  const Vector3<T> zero = Vector3<T>::Zero();
  const unsigned int saved = _mm_getcsr();
  _mm_setcsr(saved | 0x8040u);  // FTZ (bit 15) | DAZ (bit 6)
  Vector3<T> surface, tip;
  const CoreStatus per_point =
      cal.SurfacePoint(s, zero, 1, T(0), &surface, &tip);
  Vector3<T> batch_surface;
  unsigned char defined = 1;
  const CoreStatus batch =
      cal.SurfacePoints(s.data(), zero.data(), 1, 1, T(0), batch_surface.data(),
                        nullptr, &defined);
  _mm_setcsr(saved);
  EXPECT_EQ(per_point, CoreStatus::kUndefinedDirection);
  EXPECT_EQ(batch, CoreStatus::kUndefinedDirection);
  EXPECT_EQ(defined, 0);
  EXPECT_TRUE(SameBits(tip, s.data()));
}
#endif

TYPED_TEST(ApplyTest, BatchInPlaceTipCenters) {
  using T = TypeParam;
  const Readings<T> r(40);
  std::vector<Vector3<T>> in_place = r.scale;
  ASSERT_EQ(this->cal_.TipCenters(in_place[0].data(), r.deflection[0].data(),
                                  r.size(), 1, in_place[0].data()),
            CoreStatus::kOk);
  for (int i = 0; i < r.size(); ++i) {
    Vector3<T> tip;
    ASSERT_EQ(this->cal_.TipCenter(r.scale[i], r.deflection[i], 1, &tip),
              CoreStatus::kOk);
    EXPECT_TRUE(SameBits(tip, in_place[i].data())) << i;
  }
}

TYPED_TEST(ApplyTest, BatchReportsTheFirstNonFiniteReading) {
  using T = TypeParam;
  const Readings<T> good(50);
  Readings<T> r = good;
  r.scale[37](1) = std::numeric_limits<T>::quiet_NaN();
  r.deflection[41](2) = std::numeric_limits<T>::infinity();
  const int n = r.size();
  std::vector<Vector3<T>> tips(n), surfaces(n);
  BatchReport report;
  EXPECT_EQ(this->cal_.TipCenters(r.scale[0].data(), r.deflection[0].data(), n,
                                  1, tips[0].data(), &report),
            CoreStatus::kNonFinite);
  EXPECT_EQ(report.first_non_finite, 37);
  EXPECT_EQ(
      this->cal_.SurfacePoints(r.scale[0].data(), r.deflection[0].data(), n, 0,
                               T(kDefaultMinDeflection), surfaces[0].data(),
                               tips[0].data(), nullptr, &report),
      CoreStatus::kNonFinite);
  EXPECT_EQ(report.first_non_finite, 37);
  // The other readings are still computed, and right.
  for (int i : {0, 36, 38, 49}) {
    Vector3<T> surface;
    ASSERT_EQ(this->cal_.SurfacePoint(r.scale[i], r.deflection[i], 0,
                                      T(kDefaultMinDeflection), &surface),
              CoreStatus::kOk);
    EXPECT_TRUE(SameBits(surface, surfaces[i].data())) << i;
  }
  // Without a report the status still says so.
  EXPECT_EQ(this->cal_.TipCenters(r.scale[0].data(), r.deflection[0].data(), n,
                                  0, tips[0].data()),
            CoreStatus::kNonFinite);
  // One non-finite reading in a batch of one, in the tip loop's tail.
  EXPECT_EQ(this->cal_.TipCenters(r.scale[41].data(), r.deflection[41].data(),
                                  1, 0, tips[0].data(), &report),
            CoreStatus::kNonFinite);
  EXPECT_EQ(report.first_non_finite, 0);
}

TYPED_TEST(ApplyTest, BatchBadArguments) {
  using T = TypeParam;
  const Readings<T> r(3);
  std::vector<Vector3<T>> out(3, Vector3<T>::Constant(T(-1)));
  BatchReport report;
  report.num_undefined = 9;
  EXPECT_EQ(this->cal_.TipCenters(r.scale[0].data(), r.deflection[0].data(), 3,
                                  2, out[0].data(), &report),
            CoreStatus::kBadOrientation);
  EXPECT_EQ(report.num_undefined, 0) << "the report is reset";
  EXPECT_EQ(this->cal_.SurfacePoints(r.scale[0].data(), r.deflection[0].data(),
                                     3, -1, T(0), out[0].data()),
            CoreStatus::kBadOrientation);
  EXPECT_EQ(out[0], Vector3<T>::Constant(T(-1))) << "nothing written";
  EXPECT_EQ(this->cal_.TipCenters(r.scale[0].data(), r.deflection[0].data(), -1,
                                  0, out[0].data()),
            CoreStatus::kInvalidArgument);
  EXPECT_EQ(this->cal_.TipCenters(nullptr, r.deflection[0].data(), 3, 0,
                                  out[0].data()),
            CoreStatus::kInvalidArgument);
  EXPECT_EQ(this->cal_.SurfacePoints(r.scale[0].data(), r.deflection[0].data(),
                                     3, 0, T(0), nullptr),
            CoreStatus::kInvalidArgument);
  EXPECT_EQ(this->cal_.TipCenters(nullptr, nullptr, 0, 0, nullptr),
            CoreStatus::kOk);
  EXPECT_EQ(this->cal_.SurfacePoints(nullptr, nullptr, 0, 0, T(0), nullptr),
            CoreStatus::kOk);
}

}  // namespace
}  // namespace probecal::core
