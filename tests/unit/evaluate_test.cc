// The evaluation of a calibration (calibration/evaluate.h): residuals
// recomputed exactly as the calibration computes them, angles along a group
// as azimuths about its circle.
#include "probecal/calibration/evaluate.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "probecal/calibration/calibration.h"
#include "support/small_scan.h"
#include "test_tolerances.h"

namespace probecal {
namespace {

using test::CalibrateOrFail;
using test::Simulated;
using test::SmallTruth;

constexpr double kPi = 3.14159265358979323846;
// Angles from atan2 of exact circle points: a few ulps of 180 degrees.
constexpr double kAngleTolDeg = 1e-9;

TEST(ComputePointResidualsTest, SameBitsAsTheCalibration) {
  const Dataset data = Simulated(3, 0.5e-3);
  const CalibrationResult result = CalibrateOrFail(data);
  std::vector<double> e;
  ASSERT_TRUE(ComputePointResiduals(data, result, &e).ok());
  ASSERT_EQ(e.size(), data.size());
  for (std::size_t i = 0; i < e.size(); ++i) {
    ASSERT_EQ(e[i], result.point_residuals[i]) << "point " << i;
  }
  // Re-evaluated on the same data: the same statistics and outliers.
  CalibrationResult again = result;
  again.point_residuals.clear();
  again.outliers = {1, 2, 3};
  ASSERT_TRUE(EvaluateCalibration(data, CalibrationOptions(), &again).ok());
  EXPECT_EQ(again.point_residuals, result.point_residuals);
  EXPECT_EQ(again.outliers, result.outliers);
  EXPECT_EQ(again.residuals.count, result.residuals.count);
  EXPECT_EQ(again.residuals.rms, result.residuals.rms);
  EXPECT_EQ(again.residuals.max_abs, result.residuals.max_abs);
  EXPECT_EQ(again.residuals.form, result.residuals.form);
}

TEST(ComputePointResidualsTest, ZeroAtTheTruthOnExactData) {
  const Dataset data = Simulated(1, 0.0);
  const sim::Truth truth = SmallTruth();
  CalibrationResult at;
  at.sphere_radius = truth.sphere_radius;
  at.tip_radius = truth.tip_radius;
  at.sphere_center = truth.sphere_center;
  at.machine_from_probe = truth.machine_from_probe;
  at.offsets = truth.offset_in_machine;
  std::vector<double> e;
  ASSERT_TRUE(ComputePointResiduals(data, at, &e).ok());
  for (double v : e) {
    EXPECT_LE(std::abs(v), testing::RoundingTolAt(500.0));
  }
}

TEST(ComputePointResidualsTest, RefusesAnOrientationWithoutOffset) {
  const Dataset data = Simulated(1, 0.0);  // orientations 0 and 1
  CalibrationResult one_orientation;
  one_orientation.sphere_radius = 25.0;
  one_orientation.tip_radius = 5.0;
  one_orientation.offsets = {Eigen::Vector3d::Zero()};
  std::vector<double> e = {42.0};
  const Status status = ComputePointResiduals(data, one_orientation, &e);
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(status.message().find("orientation 1"), std::string::npos)
      << status.message();
  EXPECT_EQ(e, std::vector<double>{42.0});  // untouched
  CalibrationResult untouched = one_orientation;
  EXPECT_FALSE(
      EvaluateCalibration(data, CalibrationOptions(), &untouched).ok());
  EXPECT_TRUE(untouched.point_residuals.empty());
  std::vector<double> angles;
  EXPECT_FALSE(ComputeGroupAngles(data, one_orientation, &angles).ok());

  CalibrationResult non_finite = one_orientation;
  non_finite.offsets.push_back(Eigen::Vector3d(NAN, 0, 0));
  EXPECT_FALSE(ComputePointResiduals(data, non_finite, &e).ok());
}

// Points on two circles, 10 degrees apart, of known azimuth: a latitude
// circle about +z (angle zero at +x, growing towards +y) and a great circle
// about +x (zero at +y, towards +z); the angles are those azimuths.
TEST(ComputeGroupAnglesTest, AzimuthAboutTheCircleAxis) {
  const Eigen::Vector3d c(100.0, -50.0, 20.0);
  const double rho = 30.0;
  Dataset data;
  std::vector<double> expected;
  for (int j = 0; j < 36; ++j) {
    const double q = -180.0 + 10.0 * j;
    const double t = q * kPi / 180.0;
    const double e = 40.0 * kPi / 180.0;
    // The deflection carries part of the position: the angle is of the tip
    // centre s + A p, not of s.
    const Eigen::Vector3d p(0.1, -0.2, 0.05);
    data.Add(c +
                 rho * Eigen::Vector3d(std::cos(e) * std::cos(t),
                                       std::cos(e) * std::sin(t), std::sin(e)) -
                 p,
             p, /*group_id=*/4);
    data.Add(c + rho * Eigen::Vector3d(0.0, std::cos(t), std::sin(t)),
             Eigen::Vector3d::Zero(), /*group_id=*/9);
    expected.push_back(q);
    expected.push_back(q);
  }
  data.Add(c + Eigen::Vector3d(rho, 0, 0), Eigen::Vector3d::Zero(), 11);
  expected.push_back(0.0);  // a group of one point has no plane
  CalibrationResult cal;
  cal.sphere_center = c;
  cal.sphere_radius = rho;
  cal.tip_radius = 0.0;
  std::vector<double> angles;
  ASSERT_TRUE(ComputeGroupAngles(data, cal, &angles).ok());
  ASSERT_EQ(angles.size(), expected.size());
  for (std::size_t i = 0; i < angles.size(); ++i) {
    EXPECT_NEAR(angles[i], expected[i], kAngleTolDeg) << "point " << i;
    EXPECT_GE(angles[i], -180.0);
    EXPECT_LT(angles[i], 180.0);
  }
}

}  // namespace
}  // namespace probecal
