// Plausibility (calibration/plausibility.h): a file in micrometres or in
// inches, swapped s and p columns, deflections beyond a probe's range and a
// wrong sphere radius are refused with their likely cause; real scans (the
// sample data, small caps, a hemisphere behind a stem, several head
// orientations, tiny and large tips, the largest probe ranges) pass; and a
// calibration with gains far from 1, a tip above R or an offset beyond any
// head's reach is refused.
#include "calibration/plausibility.h"

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <utility>

#include "probecal/calibration/calibration.h"
#include "probecal/io/csv.h"
#include "probecal/simulation/simulate.h"
#include "support/sim_support.h"

namespace probecal::internal {
namespace {

using test::SimulateOrDie;

Dataset Sample() {
  Dataset data;
  const Status status = ReadDatasetCsv(
      std::string(PROBECAL_SOURCE_DIR) + "/data/sample.csv", &data);
  EXPECT_TRUE(status.ok()) << status.message();
  return data;
}
constexpr double kSampleSphereRadius = 25.0;  // data/sample.truth.json
constexpr double kSampleTipRadius = 2.5;

CalibrationOptions Options(double sphere_radius) {
  CalibrationOptions options;
  options.sphere_radius = sphere_radius;
  return options;
}

// Every coordinate of s and p times `factor`.
Dataset Scaled(Dataset data, double scale_factor, double deflection_factor) {
  for (Eigen::Vector3d& s : data.scale_in_machine) s *= scale_factor;
  for (Eigen::Vector3d& p : data.deflection_in_probe) p *= deflection_factor;
  return data;
}

Dataset Swapped(Dataset data) {
  std::swap(data.scale_in_machine, data.deflection_in_probe);
  return data;
}

// The status of the input rules, with its message shown on failure.
::testing::AssertionResult Refused(const Dataset& data, double sphere_radius,
                                   const std::string& cause) {
  const Status status =
      CheckInputPlausibility(data, Options(sphere_radius));
  if (status.ok()) return ::testing::AssertionFailure() << "accepted";
  if (status.code() != StatusCode::kInvalidArgument ||
      status.message().find(cause) == std::string::npos) {
    return ::testing::AssertionFailure()
           << "code " << StatusCodeName(status.code()) << ": "
           << status.message();
  }
  std::printf("refused: %s\n", status.message().c_str());
  return ::testing::AssertionSuccess();
}

::testing::AssertionResult Accepted(const Dataset& data, double sphere_radius) {
  const Status status = ValidateCalibrationInput(data, Options(sphere_radius));
  if (status.ok()) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << status.message();
}

// --- The two files of the problem report and their relatives ---------------

TEST(InputPlausibility, SampleDataPass) {
  const Dataset data = Sample();
  EXPECT_TRUE(Accepted(data, kSampleSphereRadius));
  // Pushing s outward by |p| along the normal u puts it where s + A p is up
  // to |p| |gain - 1| (gains within 1.2% here) and, as friction f = 0.2
  // tilts the deflection d (n - f t) off the normal, |p| overshoots its
  // radial part d by d (sqrt(1 + f^2) - 1) = 0.0198 d: at 0.3 mm at most
  // 0.0095 mm; the 0.1 um noise adds nothing at this count.
  const ScaleSphere cloud = FitScaleSphere(data);
  EXPECT_TRUE(cloud.fitted);
  EXPECT_EQ(cloud.orientation, 0);
  EXPECT_EQ(cloud.count, data.size());
  EXPECT_NEAR(cloud.tip_center_radius, kSampleSphereRadius + kSampleTipRadius,
              0.3 * (0.012 + 0.0198));
  // The s themselves lie between R + r - 0.3 and R + r - 0.05.
  EXPECT_GT(cloud.radius, kSampleSphereRadius + kSampleTipRadius - 0.3);
  EXPECT_LT(cloud.radius, kSampleSphereRadius + kSampleTipRadius - 0.05);
}

TEST(InputPlausibility, MicrometresAreNamed) {
  EXPECT_TRUE(Refused(Scaled(Sample(), 1e3, 1e3), kSampleSphereRadius,
                      "the values look like micrometres; convert the file "
                      "to mm"));
  // Only the deflections in micrometres.
  EXPECT_TRUE(Refused(Scaled(Sample(), 1.0, 1e3), kSampleSphereRadius,
                      "the deflections look like micrometres"));
  // Only the scale readings: the deflections are a probe's, the cloud is not.
  EXPECT_TRUE(Refused(Scaled(Sample(), 1e3, 1.0), kSampleSphereRadius,
                      "the values look like micrometres"));
}

TEST(InputPlausibility, SwappedColumnsAreNamed) {
  EXPECT_TRUE(Refused(Swapped(Sample()), kSampleSphereRadius,
                      "s and p may be swapped: the s cloud is not a sphere "
                      "of radius R + r"));
  // The sphere at the machine's origin: the swapped deflections are then
  // only R + r long (27 mm), still beyond any probe.
  Dataset at_origin = Sample();
  const Eigen::Vector3d center(312.5, -148.25, -402.75);  // the truth's
  for (Eigen::Vector3d& s : at_origin.scale_in_machine) s -= center;
  EXPECT_TRUE(Accepted(at_origin, kSampleSphereRadius));
  EXPECT_TRUE(Refused(Swapped(at_origin), kSampleSphereRadius,
                      "s and p may be swapped"));
  // Deflections within a probe's range (here 0.03 mm) and a sub-mm s cloud
  // that no unit explains (pushed out it is a sphere of 0.25 mm, 6.4 mm read
  // as inches): the s cloud alone says it.
  Dataset short_p = Swapped(at_origin);
  for (Eigen::Vector3d& p : short_p.deflection_in_probe) p *= 1e-3;
  EXPECT_TRUE(Refused(short_p, kSampleSphereRadius,
                      "s and p may be swapped: the s cloud is not a sphere "
                      "of radius R + r: the scale readings lie on a sphere "
                      "of radius 0.2"));
}

TEST(InputPlausibility, NeitherCloudNorDeflectionsAProbes) {
  // Deflections in micrometres and a sphere radius the s cloud cannot have
  // (R + r = 27.5 mm for R = 5 mm): no single unit explains both.
  EXPECT_TRUE(Refused(Scaled(Sample(), 1.0, 1e3), 5.0,
                      "neither is a probe's; check the file's units and "
                      "columns"));
}

TEST(InputPlausibility, InchesAreNamed) {
  EXPECT_TRUE(Refused(Scaled(Sample(), 1.0 / 25.4, 1.0 / 25.4),
                      kSampleSphereRadius,
                      "the values look like inches; convert the file to mm"));
}

TEST(InputPlausibility, DeflectionsBeyondAProbesRange) {
  // The largest probe ranges (3 mm) pass; 5 mm is the limit.
  sim::Truth truth = sim::PaperTruth();
  sim::ScanPlan plan = sim::ObservablePlan();
  plan.depths_mm = {1.0, 3.0};
  const Dataset deep = SimulateOrDie(truth, plan);
  EXPECT_TRUE(Accepted(deep, truth.sphere_radius));
  // One reading beyond the limit is refused, naming the point.
  Dataset one_bad = deep;
  one_bad.deflection_in_probe[17] *= (kMaxPlausibleDeflection + 0.01) /
                                     one_bad.deflection_in_probe[17].norm();
  EXPECT_TRUE(Refused(one_bad, truth.sphere_radius,
                      "the deflections reach 5.01 (point 17), beyond any "
                      "analog probe's range (5 mm), at 1 of"));
  // Just inside it passes.
  Dataset inside = deep;
  inside.deflection_in_probe[17] *= (kMaxPlausibleDeflection - 0.01) /
                                    inside.deflection_in_probe[17].norm();
  EXPECT_TRUE(Accepted(inside, truth.sphere_radius));
}

TEST(InputPlausibility, ASphereRadiusTheDataCannotHave) {
  // R + r = 27.5 mm: R given as 5 mm would need r = 22.5 > R; R given as
  // 100 mm a negative tip radius.
  EXPECT_TRUE(Refused(Sample(), 5.0, "check --sphere-radius"));
  EXPECT_TRUE(Refused(Sample(), 100.0, "check --sphere-radius"));
  // The edges of the band: R + r / R from 0.5 to 3 passes.
  EXPECT_TRUE(Accepted(Sample(), 27.5 / kMaxScaleSphereRatio + 0.2));
  EXPECT_TRUE(Accepted(Sample(), 27.5 / kMinScaleSphereRatio - 0.2));
}

// --- Real scans that must pass ------------------------------------------

// 0.3 um noise on s and p, `truth` on `plan` (gains 1), must pass, the
// tip-center radius within the bias of pushing by |p| (SampleDataPass: the
// largest depth times sqrt(1 + f^2) - 1) plus 5 sds of the fitted radius,
// sd ~ sigma / ((1 - cos t) sqrt N) on a cap of half angle t (the radius
// trades against the center along the cap's axis), sigma the radial noise.
void ExpectPasses(const sim::Truth& truth, const sim::ScanPlan& plan,
                  double cap_half_angle_deg, const char* label) {
  sim::ErrorModel errors;
  errors.seed = 5;
  errors.scale_noise_mm = 0.3e-3;
  errors.probe_noise_mm = 0.3e-3;
  const Dataset data = SimulateOrDie(truth, plan, errors);
  EXPECT_TRUE(Accepted(data, truth.sphere_radius)) << label;
  const ScaleSphere cloud = FitScaleSphere(data);
  double depth = 0.0;
  for (double d : plan.depths_mm) depth = std::max(depth, d);
  const double f = plan.friction_ratio;
  const double sigma = std::hypot(errors.scale_noise_mm, errors.probe_noise_mm);
  const double cap = 1.0 - std::cos(cap_half_angle_deg * M_PI / 180.0);
  const double tol =
      depth * (std::sqrt(1.0 + f * f) - 1.0) +
      5.0 * sigma / (cap * std::sqrt(static_cast<double>(data.size())));
  EXPECT_NEAR(cloud.tip_center_radius, truth.sphere_radius + truth.tip_radius,
              tol)
      << label;
  std::printf("%-32s R + r = %g mm, from the s cloud %.4f mm (tol %.4f)\n",
              label, truth.sphere_radius + truth.tip_radius,
              cloud.tip_center_radius, tol);
}

TEST(InputPlausibility, RealScansPass) {
  const sim::Truth paper = sim::PaperTruth();
  ExpectPasses(paper, sim::ObservablePlan(), 90.0, "observable plan");

  sim::ScanPlan hemisphere = sim::ObservablePlan();
  hemisphere.stem_half_angle_deg = 89.0;  // the upper hemisphere only
  ExpectPasses(paper, hemisphere, 90.0, "upper hemisphere behind a stem");

  // A cap of 30 degrees half angle about the pole: three latitude circles.
  sim::ScanPlan cap;
  cap.great_circles = false;
  cap.latitude_elevations_deg = {60.0, 70.0, 80.0};
  cap.depths_mm = {0.05, 0.3};
  cap.friction_ratio = 0.2;
  cap.points_per_circle = 36;
  ExpectPasses(paper, cap, 30.0, "30 degree cap");
  // A 10 degree cap.
  cap.latitude_elevations_deg = {80.0, 85.0};
  ExpectPasses(paper, cap, 10.0, "10 degree cap");

  // Three head orientations tens of mm apart, sphere off the origin.
  sim::Truth heads = test::TwoOrientationTruth();
  heads.offset_in_machine.push_back(Eigen::Vector3d(-40.0, 25.0, 60.0));
  ExpectPasses(heads, test::ObservablePlanWithStem(), 90.0,
               "three orientations");

  // Small and large spheres and tips: R = 1 with r = 0.5; a 0.15 mm tip;
  // a tip as large as the sphere; a sphere 2 m from the origin.
  sim::Truth small = paper;
  small.sphere_radius = 1.0;
  small.tip_radius = 0.5;
  ExpectPasses(small, sim::ObservablePlan(), 90.0, "R = 1 mm, r = 0.5 mm");
  sim::Truth tiny_tip = paper;
  tiny_tip.tip_radius = 0.15;
  sim::ScanPlan shallow = sim::ObservablePlan();
  shallow.depths_mm = {0.03, 0.1};
  ExpectPasses(tiny_tip, shallow, 90.0, "r = 0.15 mm");
  sim::Truth big_tip = paper;
  big_tip.tip_radius = 25.0;
  ExpectPasses(big_tip, sim::ObservablePlan(), 90.0, "r = R = 25 mm");
  sim::Truth far = paper;
  far.sphere_center = Eigen::Vector3d(1200.0, -900.0, -1300.0);
  ExpectPasses(far, sim::ObservablePlan(), 90.0, "2 m from the origin");
}

TEST(InputPlausibility, DepthsChangingFromCircleToCircleOnASmallCap) {
  // The worst case for the s cloud itself: a 15 degree cap whose inner
  // circle is scanned at 0.05 mm and outer at 0.3 mm. The s lie on two
  // concentric spheres 0.25 mm apart, which a free fit of two circles turns
  // into a sphere of a quite different radius; pushed out by |p| they are
  // one sphere again.
  const sim::Truth truth = sim::PaperTruth();
  sim::ScanPlan inner;
  inner.great_circles = false;
  inner.latitude_elevations_deg = {85.0};
  inner.depths_mm = {0.05};
  inner.points_per_circle = 36;
  sim::ScanPlan outer = inner;
  outer.latitude_elevations_deg = {75.0};
  outer.depths_mm = {0.3};
  Dataset data = SimulateOrDie(truth, inner);
  const Dataset more = SimulateOrDie(truth, outer);
  for (std::size_t i = 0; i < more.size(); ++i) data.AddPointOf(more, i);
  EXPECT_TRUE(Accepted(data, truth.sphere_radius));
  const ScaleSphere cloud = FitScaleSphere(data);
  std::printf("s cloud radius %.4f mm, tip centers %.4f mm, R + r = %g mm\n",
              cloud.radius, cloud.tip_center_radius,
              truth.sphere_radius + truth.tip_radius);
  // Exact data, deflections along the normal, gains 1: the pushed points
  // are the tip centers to rounding.
  EXPECT_NEAR(cloud.tip_center_radius, truth.sphere_radius + truth.tip_radius,
              1e-6);
}

TEST(InputPlausibility, TheLargestOrientationIsFitted) {
  sim::Truth truth = test::TwoOrientationTruth();
  sim::ScanPlan plan = test::ObservablePlanWithStem();
  Dataset data = SimulateOrDie(truth, plan);
  // Orientation 1 gets more points than orientation 0.
  Dataset more = data;
  for (std::size_t i = 0; i < more.size(); ++i) {
    if (more.orientation[i] == 1) data.AddPointOf(more, i);
  }
  const ScaleSphere cloud = FitScaleSphere(data);
  EXPECT_EQ(cloud.orientation, 1);
  EXPECT_TRUE(cloud.fitted);
}

TEST(InputPlausibility, ALargeScanIsFittedFromPointsSpreadOverIt) {
  // 12 000 points, circle after circle: 4096 of them spread over all ten
  // circles (the first 4096 would be four circles, two of them one great
  // circle at two depths) give R + r as all of them do, within the bias of
  // SampleDataPass (0.3 mm (sqrt(1 + 0.2^2) - 1) = 0.006 mm); exact data.
  sim::ScanPlan plan = sim::ObservablePlan();
  plan.points_per_circle = 1200;
  const sim::Truth truth = sim::PaperTruth();
  const Dataset data = SimulateOrDie(truth, plan);
  ASSERT_EQ(data.size(), 12000u);
  const ScaleSphere cloud = FitScaleSphere(data);
  EXPECT_EQ(cloud.count, data.size());
  EXPECT_TRUE(cloud.fitted);
  EXPECT_NEAR(cloud.tip_center_radius, truth.sphere_radius + truth.tip_radius,
              0.3 * (std::sqrt(1.0 + 0.2 * 0.2) - 1.0));
}

TEST(InputPlausibility, ThroughCalibrate) {
  CalibrationResult result;
  const Status status =
      Calibrate(Scaled(Sample(), 1e3, 1e3), Options(kSampleSphereRadius),
                &result);
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(status.message().find("micrometres"), std::string::npos)
      << status.message();
}

// --- The result -------------------------------------------------------------

CalibrationResult SampleCalibration() {
  CalibrationResult result;
  const Status status =
      Calibrate(Sample(), Options(kSampleSphereRadius), &result);
  EXPECT_TRUE(status.ok()) << status.message();
  return result;
}

::testing::AssertionResult ResultRefused(const CalibrationResult& result,
                                         const std::string& cause) {
  const Status status = CheckResultPlausibility(result);
  if (status.ok()) return ::testing::AssertionFailure() << "accepted";
  if (status.code() != StatusCode::kNumericalError ||
      status.message().find(cause) == std::string::npos) {
    return ::testing::AssertionFailure() << status.message();
  }
  std::printf("refused: %s\n", status.message().c_str());
  return ::testing::AssertionSuccess();
}

TEST(ResultPlausibility, TheSampleCalibrationPasses) {
  EXPECT_TRUE(CheckResultPlausibility(SampleCalibration()).ok());
}

TEST(ResultPlausibility, GainsFarFromOne) {
  const CalibrationResult good = SampleCalibration();
  for (int j = 0; j < 3; ++j) {
    for (double gain : {kMinPlausibleGain, kMaxPlausibleGain}) {
      for (double nudge : {0.999, 1.001}) {
        CalibrationResult r = good;
        Eigen::Matrix3d& a = r.parameters.frame().machine_from_probe;
        a.col(j) *= gain * nudge / a.col(j).norm();
        const bool inside = (gain == kMinPlausibleGain) == (nudge > 1.0);
        if (inside) {
          EXPECT_TRUE(CheckResultPlausibility(r).ok()) << gain * nudge;
        } else {
          EXPECT_TRUE(ResultRefused(
              r, std::string("the gain of probe axis ") + "XYZ"[j]));
        }
      }
    }
  }
}

TEST(ResultPlausibility, TipRadiusAboveTheSpheres) {
  CalibrationResult r = SampleCalibration();
  r.parameters.frame().tip_radius = kSampleSphereRadius;
  EXPECT_TRUE(CheckResultPlausibility(r).ok());
  r.parameters.frame().tip_radius = kSampleSphereRadius * 1.001;
  EXPECT_TRUE(ResultRefused(r, "exceeds the reference sphere's R = 25 mm"));
  // The micrometre file's 27 m tip.
  r.parameters.frame().tip_radius = 27475.0;
  EXPECT_TRUE(ResultRefused(r, "the tip radius 27475 mm"));
}

TEST(ResultPlausibility, OffsetsBeyondAnyHead) {
  CalibrationResult r = SampleCalibration();
  r.parameters.offsets.push_back(Eigen::Vector3d(0.0, 0.0, 1999.0));
  EXPECT_TRUE(CheckResultPlausibility(r).ok());
  r.parameters.offsets.push_back(Eigen::Vector3d(1200.0, -1200.0, 1200.0));
  EXPECT_TRUE(ResultRefused(r, "the offset of orientation 2"));
}

}  // namespace
}  // namespace probecal::internal
