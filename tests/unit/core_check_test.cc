// Validation of a calibration (ProbeCalibration::Check) and the apply calls'
// refusal of non-finite results: a NaN, negative or huge tip radius, a NaN
// scale reading, non-finite matrix entries and offsets, a singular matrix,
// an orientation count beyond the capacity.
#include <gtest/gtest.h>

#include <limits>
#include <type_traits>

#include "probecal/core/apply.h"

namespace probecal::core {
namespace {

template <typename T>
class CoreCheckTest : public ::testing::Test {
 protected:
  // A probe turned 90 degrees about X with gains 1.01 and 0.98, r = 1.5 mm,
  // orientation 1 offset (-5, 15, 40) mm.
  void SetUp() override {
    cal_.SetIdentity();
    Matrix3<T> a = Matrix3<T>::Zero();
    a(0, 0) = T(1.01);
    a(2, 1) = T(0.98);
    a(1, 2) = T(-1);
    cal_.SetSharedFrame(a, T(1.5));
    cal_.num_orientations = 2;
    cal_.offset_in_machine[1] = StoredVector3<T>(T(-5), T(15), T(40));
  }

  // Per point and batched (two readings, the bad one second), surface
  // points and tip centers.
  // Every orientation's tip radius (the fixture's frame is shared).
  void SetTipRadius(const T& r) {
    cal_.SetSharedFrame(cal_.machine_from_probe[0], r);
  }

  CoreStatus Surface(const Vector3<T>& s) {
    Vector3<T> surface;
    const CoreStatus single =
        cal_.SurfacePoint(s, p_, 1, T(1e-3), &surface, nullptr);
    const T scale[2][3] = {{T(1), T(2), T(3)}, {s(0), s(1), s(2)}};
    const T deflection[2][3] = {{p_(0), p_(1), p_(2)}, {p_(0), p_(1), p_(2)}};
    T surfaces[2][3];
    BatchReport report;
    const CoreStatus batch =
        cal_.SurfacePoints(scale[0], deflection[0], 2, 1, T(1e-3),
                           surfaces[0], nullptr, nullptr, &report);
    EXPECT_EQ(single, batch);
    first_non_finite_ = report.first_non_finite;
    Vector3<double> surface_mixed;
    if constexpr (std::is_same_v<T, float>) {
      const Vector3<double> s_d = s.template cast<double>();
      EXPECT_EQ(cal_.SurfacePointMixed(s_d, p_, 1, T(1e-3), &surface_mixed),
                single);
    }
    return single;
  }

  ProbeCalibration<T> cal_;
  int first_non_finite_ = -1;  // of the last Surface() batch
  const Vector3<T> p_{T(0.05), T(0.01), T(-0.02)};
  const Vector3<T> s_{T(100), T(200), T(300)};
};
using Scalars = ::testing::Types<float, double>;
TYPED_TEST_SUITE(CoreCheckTest, Scalars);

TYPED_TEST(CoreCheckTest, ValidCalibrationPasses) {
  EXPECT_EQ(this->cal_.Check(), CoreStatus::kOk);
  EXPECT_EQ(this->Surface(this->s_), CoreStatus::kOk);
}

TYPED_TEST(CoreCheckTest, SetIdentityIsInvalidUntilTheRadiusIsSet) {
  ProbeCalibration<TypeParam> cal;
  cal.SetIdentity();
  EXPECT_EQ(cal.Check(), CoreStatus::kInvalidCalibration);
  cal.tip_radius[0] = TypeParam(1);
  EXPECT_EQ(cal.Check(), CoreStatus::kOk);
}

TYPED_TEST(CoreCheckTest, NanTipRadiusIsInvalidAndNeverOk) {
  using T = TypeParam;
  this->SetTipRadius(std::numeric_limits<T>::quiet_NaN());
  EXPECT_EQ(this->cal_.Check(), CoreStatus::kInvalidCalibration);
  EXPECT_EQ(this->Surface(this->s_), CoreStatus::kNonFinite);
  EXPECT_EQ(this->first_non_finite_, 0);
}

TYPED_TEST(CoreCheckTest, NegativeOrZeroTipRadiusIsInvalid) {
  using T = TypeParam;
  for (const T r : {T(-2), T(0), -std::numeric_limits<T>::infinity(),
                    std::numeric_limits<T>::infinity()}) {
    this->SetTipRadius(r);
    EXPECT_EQ(this->cal_.Check(), CoreStatus::kInvalidCalibration) << r;
  }
}

TYPED_TEST(CoreCheckTest, HugeTipRadiusGivesNonFiniteSurfaceNotOk) {
  using T = TypeParam;
  // Finite, so Check passes, but r / |A p| overflows.
  this->SetTipRadius(std::numeric_limits<T>::max());
  EXPECT_EQ(this->cal_.Check(), CoreStatus::kOk);
  EXPECT_EQ(this->Surface(this->s_), CoreStatus::kNonFinite);
  EXPECT_EQ(this->first_non_finite_, 0);
}

TYPED_TEST(CoreCheckTest, NanScaleReadingIsNonFinite) {
  using T = TypeParam;
  const Vector3<T> s(std::numeric_limits<T>::quiet_NaN(), T(0), T(0));
  EXPECT_EQ(this->Surface(s), CoreStatus::kNonFinite);
  EXPECT_EQ(this->first_non_finite_, 1);  // the other reading is fine
  Vector3<T> tip;
  EXPECT_EQ(this->cal_.TipCenter(s, this->p_, 0, &tip),
            CoreStatus::kNonFinite);
  Vector3<T> correction;
  EXPECT_EQ(this->cal_.TipCorrection(this->p_, 1, &correction),
            CoreStatus::kOk);  // no scale reading in it
}

TYPED_TEST(CoreCheckTest, NonFiniteMatrixOrOffsetIsInvalid) {
  using T = TypeParam;
  ProbeCalibration<T> cal = this->cal_;
  cal.machine_from_probe[0](1, 2) = std::numeric_limits<T>::infinity();
  EXPECT_EQ(cal.Check(), CoreStatus::kInvalidCalibration);
  cal = this->cal_;
  cal.offset_in_machine[1](2) = std::numeric_limits<T>::quiet_NaN();
  EXPECT_EQ(cal.Check(), CoreStatus::kInvalidCalibration);
  // Offsets beyond num_orientations are not part of the calibration.
  cal = this->cal_;
  cal.offset_in_machine[2](0) = std::numeric_limits<T>::quiet_NaN();
  EXPECT_EQ(cal.Check(), CoreStatus::kOk);
}

TYPED_TEST(CoreCheckTest, SingularMatrixIsInvalid) {
  using T = TypeParam;
  this->cal_.machine_from_probe[0].col(1) =
      -this->cal_.machine_from_probe[0].col(0);
  EXPECT_EQ(this->cal_.Check(), CoreStatus::kInvalidCalibration);
}

TYPED_TEST(CoreCheckTest, OrientationCountOutsideTheCapacityIsInvalid) {
  for (const int n : {0, -1, ProbeCalibration<TypeParam>::kCapacity + 1}) {
    this->cal_.num_orientations = n;
    EXPECT_EQ(this->cal_.Check(), CoreStatus::kInvalidCalibration) << n;
  }
  this->cal_.num_orientations = ProbeCalibration<TypeParam>::kCapacity;
  EXPECT_EQ(this->cal_.Check(), CoreStatus::kOk);
}

TEST(CoreStatusNameTest, NewStatusesHaveNames) {
  EXPECT_STREQ(CoreStatusName(CoreStatus::kInvalidCalibration),
               "invalid calibration");
  EXPECT_STREQ(CoreStatusName(CoreStatus::kVersionMismatch),
               "calibration struct of another size, version or capacity");
  EXPECT_EQ(static_cast<int>(CoreStatus::kInvalidCalibration), 7);
  EXPECT_EQ(static_cast<int>(CoreStatus::kVersionMismatch), 8);
}

}  // namespace
}  // namespace probecal::core
