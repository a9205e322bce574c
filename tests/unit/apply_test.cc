// Applying a calibration (method.md M1, M4): tip centre and surface point in
// float and double against hand-computed values.
#include "probecal/core/apply.h"

#include <gtest/gtest.h>

#include <limits>

#include "test_tolerances.h"

namespace probecal::core {
namespace {

using testing::RoundingTolAt;

template <typename T>
class ApplyTest : public ::testing::Test {
 protected:
  // A = [[0,-1,0],[1,0,0],[0,0,2]] (probe turned 90 degrees about Z, Z gain
  // 2), r = 2 mm, orientation 1 offset (10, 20, 30) mm.
  void SetUp() override {
    cal_.SetIdentity();
    cal_.machine_from_probe << T(0), T(-1), T(0), T(1), T(0), T(0), T(0), T(0),
        T(2);
    cal_.tip_radius = T(2);
    cal_.num_orientations = 2;
    cal_.offset_in_machine[1] = StoredVector3<T>(T(10), T(20), T(30));
  }
  ProbeCalibration<T> cal_;
};
using Scalars = ::testing::Types<float, double>;
TYPED_TEST_SUITE(ApplyTest, Scalars);

TYPED_TEST(ApplyTest, TipCentreHandComputed) {
  using T = TypeParam;
  const Vector3<T> s(T(100), T(200), T(300));
  const Vector3<T> p(T(0.03), T(0.04), T(0.05));
  // A p = (-0.04, 0.03, 0.10).
  Vector3<T> tip;
  ASSERT_EQ(this->cal_.TipCentre(s, p, 0, &tip), CoreStatus::kOk);
  const T tol = RoundingTolAt(T(300));
  EXPECT_NEAR(tip(0), T(99.96), tol);
  EXPECT_NEAR(tip(1), T(200.03), tol);
  EXPECT_NEAR(tip(2), T(300.10), tol);
  ASSERT_EQ(this->cal_.TipCentre(s, p, 1, &tip), CoreStatus::kOk);
  EXPECT_NEAR(tip(0), T(109.96), tol);
  EXPECT_NEAR(tip(1), T(220.03), tol);
  EXPECT_NEAR(tip(2), T(330.10), tol);
}

TYPED_TEST(ApplyTest, SurfacePointOppositeTheDeflection) {
  using T = TypeParam;
  const Vector3<T> s(T(0), T(0), T(25));
  // Deflection along probe +X -> machine +Y (A's first column), 0.05 mm:
  // the contact lies r = 2 mm along machine -Y from the tip centre.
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
  EXPECT_NEAR((surface - tip).norm(), this->cal_.tip_radius, tol);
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
  EXPECT_EQ(this->cal_.TipCentre(s, p, 2, &tip), CoreStatus::kBadOrientation);
  EXPECT_EQ(this->cal_.TipCentre(s, p, -1, &tip), CoreStatus::kBadOrientation);
  const Vector3<T> bad(std::numeric_limits<T>::quiet_NaN(), T(0), T(0));
  EXPECT_EQ(this->cal_.TipCentre(bad, p, 0, &tip), CoreStatus::kNonFinite);
  Vector3<T> surface;
  EXPECT_EQ(this->cal_.SurfacePoint(s, bad, 0, T(0), &surface),
            CoreStatus::kNonFinite);
}

}  // namespace
}  // namespace probecal::core
