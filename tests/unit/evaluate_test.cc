// Evaluating a calibration on data (probecal/calibration/evaluate.h):
// residuals the same bits as the calibration's and zero at the truth of
// exact data, inputs refused without touching the outputs, the residual
// statistics and the outlier rule on hand-made residuals, and angles along
// a group as azimuths about its circle.
#include "probecal/calibration/evaluate.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstddef>
#include <string>
#include <vector>

#include "probecal/calibration/calibration.h"
#include "probecal/simulation/design_study.h"
#include "probecal/simulation/simulate.h"
#include "support/sim_support.h"
#include "test_tolerances.h"

namespace probecal {
namespace {

constexpr double kPi = 3.14159265358979323846;
// Angles from atan2 of exact circle points: a few ulps of 180 degrees.
constexpr double kAngleTolDeg = 1e-9;

// Two head orientations, every unknown of the linear model determined;
// exact, or with 0.5 um noise on the scales.
Dataset Exact() {
  return test::SimulateOrDie(test::TwoOrientationTruth(),
                             test::ObservablePlanWithStem(24));
}
Dataset Noisy() {
  sim::ErrorModel errors;
  errors.seed = 3;
  errors.scale_noise_mm = 0.5e-3;
  return test::SimulateOrDie(test::TwoOrientationTruth(),
                             test::ObservablePlanWithStem(24), errors);
}

TEST(ComputePointResidualsTest, SameBitsAsTheCalibration) {
  const Dataset data = Noisy();
  CalibrationOptions options;
  options.sphere_radius = test::TwoOrientationTruth().sphere_radius;
  CalibrationResult result;
  ASSERT_TRUE(Calibrate(data, options, &result).ok());
  std::vector<double> e;
  ASSERT_TRUE(ComputePointResiduals(data, result.parameters, &e).ok());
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
  const Dataset data = Exact();
  const sim::Truth truth = test::TwoOrientationTruth();
  CalibrationResult at;
  at.parameters.sphere_radius = truth.sphere_radius;
  at.parameters.frame().tip_radius = truth.tip_radius;
  at.parameters.sphere_center = truth.sphere_center;
  at.parameters.frame().machine_from_probe = truth.machine_from_probe;
  at.parameters.offsets = truth.offset_in_machine;
  std::vector<double> e;
  ASSERT_TRUE(ComputePointResiduals(data, at.parameters, &e).ok());
  for (double v : e) {
    EXPECT_LE(std::abs(v), test::RoundingTolAt(500.0));
  }
}

TEST(ComputePointResidualsTest, RefusesAnOrientationWithoutOffset) {
  const Dataset data = Exact();  // orientations 0 and 1
  CalibrationResult one_orientation;
  one_orientation.parameters.sphere_radius = 25.0;
  one_orientation.parameters.frame().tip_radius = 5.0;
  one_orientation.parameters.offsets = {Eigen::Vector3d::Zero()};
  std::vector<double> e = {42.0};
  const Status status =
      ComputePointResiduals(data, one_orientation.parameters, &e);
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(status.message().find("orientation 1"), std::string::npos)
      << status.message();
  EXPECT_EQ(e, std::vector<double>{42.0});  // untouched
  CalibrationResult untouched = one_orientation;
  EXPECT_FALSE(
      EvaluateCalibration(data, CalibrationOptions(), &untouched).ok());
  EXPECT_TRUE(untouched.point_residuals.empty());
  std::vector<double> angles;
  EXPECT_FALSE(
      ComputeGroupAngles(data, one_orientation.parameters, &angles).ok());

  CalibrationResult non_finite = one_orientation;
  non_finite.parameters.offsets.push_back(Eigen::Vector3d(NAN, 0, 0));
  EXPECT_FALSE(ComputePointResiduals(data, non_finite.parameters, &e).ok());
}

// With a frame per orientation, each point is evaluated with its own
// orientation's matrix and tip radius; the same frame twice gives the bits of
// the shared one, and too few frames are refused.
TEST(ComputePointResidualsTest, EachOrientationWithItsFrame) {
  const Dataset data = Exact();  // orientations 0 and 1
  CalibrationParameters per_orientation =
      sim::ParametersAtTruth(test::TwoOrientationTruth(),
                             core::ModelType::kLinear);
  CalibrationResult result;
  result.parameters = per_orientation;
  per_orientation.frames.push_back(per_orientation.frame());
  std::vector<double> shared, own;
  ASSERT_TRUE(ComputePointResiduals(data, result.parameters, &shared).ok());
  ASSERT_TRUE(ComputePointResiduals(data, per_orientation, &own).ok());
  EXPECT_EQ(own, shared);
  per_orientation.frames[1].tip_radius += 1e-3;
  ASSERT_TRUE(ComputePointResiduals(data, per_orientation, &own).ok());
  for (std::size_t i = 0; i < data.size(); ++i) {
    if (data.orientation[i] == 1) {
      EXPECT_NEAR(own[i], shared[i] - 1e-3, test::RoundingTolAt(500.0))
          << "point " << i;
    } else {
      EXPECT_EQ(own[i], shared[i]) << "point " << i;
    }
  }
  CalibrationParameters too_few = per_orientation;
  too_few.offsets.push_back(Eigen::Vector3d(1, 2, 3));  // three orientations
  EXPECT_EQ(ComputePointResiduals(data, too_few, &own).code(),
            StatusCode::kInvalidArgument);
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
  cal.parameters.sphere_center = c;
  cal.parameters.sphere_radius = rho;
  cal.parameters.frame().tip_radius = 0.0;
  std::vector<double> angles;
  ASSERT_TRUE(ComputeGroupAngles(data, cal.parameters, &angles).ok());
  ASSERT_EQ(angles.size(), expected.size());
  for (std::size_t i = 0; i < angles.size(); ++i) {
    EXPECT_NEAR(angles[i], expected[i], kAngleTolDeg) << "point " << i;
    EXPECT_GE(angles[i], -180.0);
    EXPECT_LT(angles[i], 180.0);
  }
}

// Three points of known residuals 1, -2 and 0.5 um at 30 mm from the center
// (A = I, no deflection): each computed to the rounding of |x| ~ 30 mm.
TEST(EvaluateCalibrationTest, StatisticsOfTheResiduals) {
  const std::vector<double> e = {1e-3, -2e-3, 0.5e-3};
  const Eigen::Vector3d c(10.0, 20.0, 30.0);
  const Eigen::Vector3d directions[] = {Eigen::Vector3d(1, 0, 0),
                                        Eigen::Vector3d(0, 0.6, 0.8),
                                        Eigen::Vector3d(0, 0, -1)};
  Dataset data;
  for (int i = 0; i < 3; ++i) {
    data.Add(c + (30.0 + e[i]) * directions[i], Eigen::Vector3d::Zero());
  }
  CalibrationResult cal;
  cal.parameters.sphere_center = c;
  cal.parameters.sphere_radius = 25.0;
  cal.parameters.frame().tip_radius = 5.0;
  ASSERT_TRUE(EvaluateCalibration(data, CalibrationOptions(), &cal).ok());
  const double tol = test::RoundingTolAt(30.0);
  ASSERT_EQ(cal.point_residuals.size(), 3u);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(cal.point_residuals[i], e[i], tol);
  EXPECT_EQ(cal.residuals.count, 3u);
  EXPECT_NEAR(cal.residuals.rms, std::sqrt((1.0 + 4.0 + 0.25) / 3.0) * 1e-3,
              tol);
  EXPECT_NEAR(cal.residuals.max_abs, 2e-3, tol);
  EXPECT_NEAR(cal.residuals.form, 3e-3, 2.0 * tol);
  EXPECT_TRUE(cal.outliers.empty());
  // No outliers: the inliers' rms is the rms, to the bit.
  EXPECT_EQ(cal.residuals.rms_inliers, cal.residuals.rms);
  // A 1 um floor and 1 robust sigma flag the -2 um point (median 0.5, MAD
  // 0.5: |-2 - 0.5| = 2.5 um): the inliers' rms leaves it out.
  CalibrationOptions tight;
  tight.outliers.sigmas = 1.0;
  tight.outliers.min_residual = 1e-3;
  ASSERT_TRUE(EvaluateCalibration(data, tight, &cal).ok());
  EXPECT_EQ(cal.outliers, (std::vector<std::size_t>{1}));
  EXPECT_NEAR(cal.residuals.rms_inliers,
              std::sqrt((1.0 + 0.25) / 2.0) * 1e-3, tol);
}

TEST(ComputeRobustSpreadTest, UpperMedianAndMad) {
  // As FindOutliersTest: upper median 1, MAD 2.
  const RobustSpread spread =
      ComputeRobustSpread({0.0, 1.0, -1.0, 2.0, -2.0, 100.0});
  EXPECT_EQ(spread.median, 1.0);
  EXPECT_EQ(spread.sigma, 1.4826 * 2.0);
  const RobustSpread none = ComputeRobustSpread({});
  EXPECT_EQ(none.median, 0.0);
  EXPECT_EQ(none.sigma, 0.0);
}

TEST(RmsExcludingTest, LeavesOutTheListedPoints) {
  const std::vector<double> e = {3.0, 100.0, 4.0, -50.0};
  EXPECT_EQ(RmsExcluding(e, {1, 3}), std::sqrt(12.5));
  EXPECT_EQ(RmsExcluding(e, {}), std::sqrt((9.0 + 1e4 + 16.0 + 2500.0) / 4));
  EXPECT_EQ(RmsExcluding(e, {0, 1, 2, 3}), 0.0);
  EXPECT_EQ(RmsExcluding({}, {}), 0.0);
}

TEST(FindOutliersTest, MedianAndMadRule) {
  // Sorted: -2 -1 0 1 2 100; the upper median is 1. |e - 1| sorted: 0 1 1 2
  // 3 99, upper median 2: robust sigma 1.4826 * 2 = 2.9652.
  const std::vector<double> e = {0.0, 1.0, -1.0, 2.0, -2.0, 100.0};
  // 5 sigmas: 14.8 -> only 100 (|100 - 1| = 99).
  EXPECT_EQ(FindOutliers(e, 5.0, 0.0), (std::vector<std::size_t>{5}));
  // 1 sigma: 2.9652 -> also -2 (|-2 - 1| = 3).
  EXPECT_EQ(FindOutliers(e, 1.0, 0.0), (std::vector<std::size_t>{4, 5}));
  // The floor min_residual above 99: none.
  EXPECT_TRUE(FindOutliers(e, 1.0, 100.0).empty());
  EXPECT_TRUE(FindOutliers({}, 5.0, 0.0).empty());
}

}  // namespace
}  // namespace probecal
