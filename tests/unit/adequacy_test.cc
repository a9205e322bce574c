// The model-adequacy checks (calibration/adequacy.h) on constructed
// residuals: each check fires on a planted effect and stays silent on white
// noise; the tail probabilities against known values; the breakdowns'
// numbers by hand.
//
// The constructed residuals sit on a noise-free simulated scan (its points
// give the depths, groups, orientations and normals) with the truth as the
// fit. A planted effect is 1 um against 0.3 um white noise: 20 standard
// errors for a group of 36 points, 60 for an orientation of 360, far beyond
// any threshold; white noise fails a check with probability alpha = 1e-3 a
// seed, and the seeds below are fixed, so the tests are deterministic.
#include "probecal/calibration/adequacy.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstddef>
#include <string>
#include <vector>

#include "probecal/calibration/calibration.h"
#include "probecal/simulation/design_study.h"
#include "probecal/simulation/simulate.h"
#include "support/sim_support.h"

namespace probecal {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kNoise = 3e-4;  // mm, the white noise of the residuals
constexpr double kEffect = 1e-3;  // mm, a planted effect

// A scan, its truth as the fit and white-noise residuals.
struct Fixture {
  Dataset data;
  CalibrationOptions options;
  CalibrationResult fit;
};

Fixture WhiteNoise(const sim::Truth& truth, const sim::ScanPlan& plan,
                   double sigma = kNoise, std::uint64_t seed = 7) {
  Fixture f;
  f.data = test::SimulateOrDie(truth, plan);
  f.options.sphere_radius = truth.sphere_radius;
  f.fit.parameters = sim::ParametersAtTruth(truth, core::ModelType::kLinear);
  f.fit.uncertainty.num_unknowns = 13;
  sim::Random random(seed);
  for (std::size_t i = 0; i < f.data.size(); ++i) {
    f.fit.point_residuals.push_back(sigma * random.Normal());
  }
  return f;
}

Fixture OneOrientation() {
  return WhiteNoise(sim::PaperTruth(), sim::ObservablePlan());
}

Fixture TwoOrientations() {
  return WhiteNoise(test::TwoOrientationTruth(), sim::ObservablePlan());
}

ModelAdequacy Assess(const Fixture& f) {
  ModelAdequacy adequacy;
  const Status status = AssessAdequacy(f.data, f.options, f.fit, &adequacy);
  EXPECT_TRUE(status.ok()) << status.message();
  return adequacy;
}

const AdequacyCheck* Find(const ModelAdequacy& a, const std::string& name) {
  for (const AdequacyCheck& check : a.checks) {
    if (check.check == name) return &check;
  }
  return nullptr;
}

bool Fails(const ModelAdequacy& a, const std::string& name) {
  const AdequacyCheck* check = Find(a, name);
  return check != nullptr && check->failed;
}

// --- Tail probabilities ----------------------------------------------------

// Q(n, x) = exp(-x) sum_{k < n} x^k / k! for integer n, summed in logs.
double PoissonQ(int n, double x) {
  double sum = 0.0;
  for (int k = 0; k < n; ++k) {
    sum += std::exp(-x + k * std::log(x) - std::lgamma(k + 1.0));
  }
  return sum;
}

TEST(AdequacyTailTest, ChiSquareAtKnownQuantiles) {
  // One degree of freedom: erfc(sqrt(x / 2)), also far in the tail; and a
  // quantile (R's qchisq(0.95, 10) = 18.307038053275146).
  for (double x : {0.01, 1.0, 3.841458820694124, 10.0, 100.0, 1000.0}) {
    EXPECT_NEAR(ChiSquareUpperTail(x, 1) / std::erfc(std::sqrt(0.5 * x)), 1.0,
                1e-12)
        << x;
  }
  EXPECT_NEAR(ChiSquareUpperTail(18.307038053275146, 10), 0.05, 1e-12);
  EXPECT_NEAR(ChiSquareUpperTail(0.0, 3), 1.0, 0.0);
  // Two degrees of freedom: exp(-x / 2), also far in the tail.
  for (double x : {0.1, 1.0, 5.0, 50.0, 500.0}) {
    EXPECT_NEAR(ChiSquareUpperTail(x, 2) / std::exp(-0.5 * x), 1.0, 1e-13)
        << x;
  }
}

TEST(AdequacyTailTest, GammaQAgainstThePoissonSum) {
  // Both branches (series below a + 1, continued fraction above), small and
  // large a (a chi-square of 2e5 points has a = 1e5).
  for (int n : {1, 3, 10, 100, 1000, 100000}) {
    for (double f : {0.5, 0.9, 1.0, 1.1, 1.5}) {
      const double x = f * n;
      const double expected = PoissonQ(n, x);
      if (expected < 1e-300) continue;
      EXPECT_NEAR(RegularizedGammaQ(n, x) / expected, 1.0, 1e-9)
          << "a " << n << " x " << x;
    }
  }
  EXPECT_TRUE(std::isnan(RegularizedGammaQ(0.0, 1.0)));
  EXPECT_TRUE(std::isnan(RegularizedGammaQ(1.0, -1.0)));
}

TEST(AdequacyTailTest, NormalAtKnownQuantiles) {
  EXPECT_NEAR(NormalUpperTail(0.0), 0.5, 1e-16);
  EXPECT_NEAR(NormalUpperTail(1.959963984540054), 0.025, 1e-15);
  EXPECT_NEAR(NormalUpperTail(3.090232306167814), 1e-3, 1e-15);
  EXPECT_NEAR(NormalUpperTail(-1.644853626951473), 0.95, 1e-15);
  // Far tail: relative accuracy (erfc, not 1 - erf).
  EXPECT_NEAR(NormalUpperTail(10.0) / 7.619853024160527e-24, 1.0, 1e-12);
}

// --- The checks on white noise and planted effects --------------------------

TEST(AdequacyTest, WhiteNoiseFitsTheModel) {
  Fixture f = TwoOrientations();
  f.options.noise.scale = kNoise;
  const ModelAdequacy a = Assess(f);
  EXPECT_TRUE(a.adequate);
  EXPECT_TRUE(a.inadequacies.empty());
  ASSERT_EQ(a.checks.size(), 5u);  // orientation, depth, group, serial, noise
  EXPECT_DOUBLE_EQ(a.p_threshold, 1e-3 / 5);
  for (const AdequacyCheck& check : a.checks) {
    EXPECT_FALSE(check.failed) << check.check << ": " << check.detail;
    EXPECT_GT(check.p_value, a.p_threshold) << check.check;
    EXPECT_NE(check.detail.find("fails below p = 0.0002"), std::string::npos)
        << check.detail;
  }
  EXPECT_EQ(a.by_orientation.size(), 2u);
  EXPECT_EQ(a.by_depth.size(), 2u);  // the plan's depths 0.05 and 0.3 mm
  EXPECT_EQ(a.by_group.size(), 20u);
}

TEST(AdequacyTest, FlagsASystematicOrientation) {
  Fixture f = TwoOrientations();
  for (std::size_t i = 0; i < f.data.size(); ++i) {
    if (f.data.orientation[i] == 1) f.fit.point_residuals[i] += kEffect;
  }
  const ModelAdequacy a = Assess(f);
  EXPECT_FALSE(a.adequate);
  ASSERT_TRUE(Fails(a, "orientation_means"));
  const std::string& detail = Find(a, "orientation_means")->detail;
  EXPECT_NE(detail.find("the residuals of orientation"), std::string::npos);
  EXPECT_NE(detail.find("rotate the probe frame"), std::string::npos);
  EXPECT_NE(detail.find("--orientations frame"),
            std::string::npos);
  EXPECT_FALSE(Fails(a, "depth_means"));
  EXPECT_FALSE(Fails(a, "serial_correlation"));
}

TEST(AdequacyTest, FlagsResidualsThatDependOnTheDepth) {
  Fixture f = OneOrientation();
  for (std::size_t i = 0; i < f.data.size(); ++i) {
    if (f.data.deflection_in_probe[i].norm() > 0.2) {
      f.fit.point_residuals[i] += kEffect;
    }
  }
  const ModelAdequacy a = Assess(f);
  EXPECT_EQ(Find(a, "orientation_means"), nullptr);  // one orientation
  ASSERT_TRUE(Fails(a, "depth_means"));
  const std::string& detail = Find(a, "depth_means")->detail;
  EXPECT_NE(detail.find("depend on the deflection depth (band 0."),
            std::string::npos)
      << detail;
  EXPECT_NE(detail.find("non-linear probe"), std::string::npos);
  EXPECT_FALSE(Fails(a, "serial_correlation"));
}

TEST(AdequacyTest, FlagsAGroupThatDisagrees) {
  Fixture f = OneOrientation();
  for (std::size_t i = 0; i < f.data.size(); ++i) {
    if (f.data.group[i] == 3) f.fit.point_residuals[i] += kEffect;
  }
  const ModelAdequacy a = Assess(f);
  ASSERT_TRUE(Fails(a, "group_means"));
  EXPECT_NE(Find(a, "group_means")->detail.find("the residuals of group 3 "),
            std::string::npos);
}

TEST(AdequacyTest, FlagsSmoothArcsAlongTheGroups) {
  // An arc of 1 um along every group, zero mean over each: the means agree,
  // the path order shows it.
  Fixture f = OneOrientation();
  std::vector<int> index(f.data.size());
  std::vector<int> count(64, 0);
  for (std::size_t i = 0; i < f.data.size(); ++i) {
    index[i] = count[f.data.group[i]]++;
  }
  for (std::size_t i = 0; i < f.data.size(); ++i) {
    const double q = 2.0 * kPi * index[i] / count[f.data.group[i]];
    f.fit.point_residuals[i] += kEffect * std::sin(2.0 * q);
  }
  const ModelAdequacy a = Assess(f);
  ASSERT_TRUE(Fails(a, "serial_correlation"));
  EXPECT_NE(Find(a, "serial_correlation")->detail.find("smooth along the scan"),
            std::string::npos);
  EXPECT_FALSE(Fails(a, "group_means"));
  EXPECT_FALSE(Fails(a, "depth_means"));
}

TEST(AdequacyTest, FlagsNoiseAboveTheStated) {
  Fixture f = WhiteNoise(sim::PaperTruth(), sim::ObservablePlan(), 2 * kNoise);
  f.options.noise.scale = kNoise;
  const ModelAdequacy a = Assess(f);
  ASSERT_TRUE(Fails(a, "noise"));
  const std::string& detail = Find(a, "noise")->detail;
  EXPECT_NE(detail.find("exceed the expected noise (0.300 um)"),
            std::string::npos)
      << detail;
  // Only the noise check: the rest test structure, whatever the level.
  EXPECT_EQ(a.inadequacies.size(), 1u);
}

TEST(AdequacyTest, NoiseCheckPredictsTheProbeNoiseThroughTheMatrix) {
  // Probe noise alone, A with gain 2: the expected sd is 2 sigma_p
  // (|A^T u| = 2 for every u), so residuals of 2 sigma_p fit it.
  sim::Truth truth = sim::PaperTruth();
  truth.machine_from_probe *= 2.0;
  Fixture f = WhiteNoise(truth, sim::ObservablePlan(), 2 * kNoise);
  f.options.noise.probe = kNoise;
  EXPECT_FALSE(Fails(Assess(f), "noise")) << Find(Assess(f), "noise")->detail;
  EXPECT_NE(Find(Assess(f), "noise")->detail.find("expected noise (0.600 um"),
            std::string::npos);
  f.fit.parameters.frame().machine_from_probe /= 2.0;
  EXPECT_TRUE(Fails(Assess(f), "noise"));
}

TEST(AdequacyTest, EffectsBelowTheFloorDoNotFail) {
  // 0.05 um on one group, at 0.01 um noise: hundreds of standard errors, but
  // below what a good reference sphere's form error leaves.
  Fixture f = WhiteNoise(sim::PaperTruth(), sim::ObservablePlan(), 1e-5);
  for (std::size_t i = 0; i < f.data.size(); ++i) {
    if (f.data.group[i] == 3) f.fit.point_residuals[i] += 5e-5;
  }
  const ModelAdequacy a = Assess(f);
  const AdequacyCheck* groups = Find(a, "group_means");
  ASSERT_NE(groups, nullptr);
  EXPECT_LT(groups->p_value, 1e-100);
  EXPECT_FALSE(groups->failed);
  EXPECT_NE(groups->detail.find("differ beyond the noise, but by less than "
                                "the floor"),
            std::string::npos)
      << groups->detail;
  EXPECT_TRUE(a.adequate);
}

TEST(AdequacyTest, OutliersTakeNoPart) {
  Fixture f = OneOrientation();
  f.options.noise.scale = kNoise;
  for (std::size_t i = 0; i < 5; ++i) {
    f.fit.point_residuals[i * 50] = 0.03;
    f.fit.outliers.push_back(i * 50);
  }
  const ModelAdequacy a = Assess(f);
  EXPECT_TRUE(a.adequate) << a.inadequacies.front().detail;
  std::size_t counted = 0;
  for (const ResidualBreakdown& b : a.by_group) counted += b.count;
  EXPECT_EQ(counted, f.data.size() - 5);
  f.fit.outliers.clear();
  EXPECT_FALSE(Assess(f).adequate);
}

TEST(AdequacyTest, OneDepthWithNoisyReadingsIsOneBand) {
  // One touch depth: |p| differs only by the probe noise, which the residual
  // shares; binning it would sort the points by that noise.
  sim::ScanPlan plan = sim::ObservablePlan();
  plan.depths_mm = {0.05};
  sim::ErrorModel errors;
  errors.probe_noise_mm = kNoise;
  Fixture f = WhiteNoise(sim::PaperTruth(), plan);
  f.data = test::SimulateOrDie(sim::PaperTruth(), plan, errors);
  const ModelAdequacy a = Assess(f);
  EXPECT_EQ(a.by_depth.size(), 1u);
  EXPECT_EQ(Find(a, "depth_means"), nullptr);
}

TEST(AdequacyTest, ContinuousDepthsAreQuantileBins) {
  Fixture f = OneOrientation();
  for (std::size_t i = 0; i < f.data.size(); ++i) {
    f.data.deflection_in_probe[i] *= 1.0 + static_cast<double>(i % 97) / 10.0;
  }
  const ModelAdequacy a = Assess(f);
  ASSERT_EQ(a.by_depth.size(), 4u);
  for (std::size_t b = 1; b < a.by_depth.size(); ++b) {
    EXPECT_LE(a.by_depth[b - 1].depth_max, a.by_depth[b].depth_min);
    EXPECT_NEAR(a.by_depth[b].count, f.data.size() / 4.0, 1.0);
  }
}

// --- The breakdowns by hand -------------------------------------------------

TEST(AdequacyTest, BreakdownsByHand) {
  // Eight points on a sphere of radius 1, two orientations, two groups, two
  // depths (0.1, 0.5 mm); one unknown, a constant (the tip radius), which
  // the parts' means include: the pooled variance has N - J dof.
  Fixture f;
  f.fit.uncertainty.num_unknowns = 1;
  f.options.sphere_radius = 1.0;
  f.fit.parameters.sphere_radius = 1.0;
  f.fit.parameters.offsets = {Eigen::Vector3d::Zero(),
                              Eigen::Vector3d::Zero()};
  const double e[8] = {1, 3, 2, 6, -1, -3, 0, 4};
  for (int i = 0; i < 8; ++i) {
    const double depth = i % 2 == 0 ? 0.1 : 0.5;
    const Eigen::Vector3d n =
        Eigen::Vector3d(std::cos(i), std::sin(i), 0.1 * i).normalized();
    f.data.Add(n, -depth * n, i / 4, (i / 2) % 2);
    f.fit.point_residuals.push_back(e[i] * 1e-3);
  }
  const ModelAdequacy a = Assess(f);
  // Orientation 0: points 0, 1, 4, 5 (e 1, 3, -1, -3); 1: 2, 3, 6, 7 (2, 6,
  // 0, 4). Within sums of squares 20 and 20, dof 8 - 2: sd sqrt(40 / 6).
  ASSERT_EQ(a.by_orientation.size(), 2u);
  const double sd = std::sqrt(40.0 / 6.0) * 1e-3;
  EXPECT_EQ(a.by_orientation[0].id, 0);
  EXPECT_EQ(a.by_orientation[0].count, 4u);
  EXPECT_NEAR(a.by_orientation[0].mean, 0.0, 1e-15);
  EXPECT_NEAR(a.by_orientation[0].rms, std::sqrt(20.0 / 4) * 1e-3, 1e-15);
  EXPECT_NEAR(a.by_orientation[0].se, sd / 2.0, 1e-15);
  EXPECT_NEAR(a.by_orientation[1].mean, 3e-3, 1e-15);
  EXPECT_NEAR(a.by_orientation[1].rms, std::sqrt(56.0 / 4) * 1e-3, 1e-15);
  // Chi-square of the means about the overall 1.5: 2 (1.5 / (sd / 2))^2.
  const AdequacyCheck* o = Find(a, "orientation_means");
  ASSERT_NE(o, nullptr);
  EXPECT_NEAR(o->statistic, 2.0 * std::pow(1.5e-3 / (sd / 2.0), 2), 1e-12);
  EXPECT_NEAR(o->p_value, ChiSquareUpperTail(o->statistic, 1), 1e-15);
  // Depths: 0.1 mm = the even points (1, 2, -1, 0), 0.5 mm the odd.
  ASSERT_EQ(a.by_depth.size(), 2u);
  EXPECT_NEAR(a.by_depth[0].depth_min, 0.1, 1e-15);
  EXPECT_NEAR(a.by_depth[0].depth_max, 0.1, 1e-15);
  EXPECT_NEAR(a.by_depth[0].mean, 0.5e-3, 1e-15);
  EXPECT_NEAR(a.by_depth[1].depth_min, 0.5, 1e-15);
  EXPECT_NEAR(a.by_depth[1].mean, 2.5e-3, 1e-15);
  // Groups: points 0-3 (mean 3) and 4-7 (mean 0).
  ASSERT_EQ(a.by_group.size(), 2u);
  EXPECT_NEAR(a.by_group[0].mean, 3e-3, 1e-15);
  EXPECT_NEAR(a.by_group[1].mean, 0.0, 1e-15);
  EXPECT_EQ(a.by_group[1].count, 4u);
  // Serial, group 0: deviations -2, 0, -1, 3: lag-1 sum 0 + 0 - 3 = -3 over
  // squares 14; group 1: -1, -3, 0, 4: 3 + 0 + 0 = 3 over 26.
  const AdequacyCheck* s = Find(a, "serial_correlation");
  ASSERT_NE(s, nullptr);
  const double z = (4.0 * (-3.0 / 14 + 0.25) + 4.0 * (3.0 / 26 + 0.25)) /
                   std::sqrt(8.0);
  EXPECT_NEAR(s->statistic, z, 1e-12);
  EXPECT_NEAR(s->p_value, NormalUpperTail(z), 1e-15);
}

TEST(AdequacyTest, RefusesResidualsOfAnotherDataset) {
  Fixture f = OneOrientation();
  f.fit.point_residuals.pop_back();
  ModelAdequacy a;
  a.p_threshold = 42.0;
  const Status status = AssessAdequacy(f.data, f.options, f.fit, &a);
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(a.p_threshold, 42.0);
}

TEST(AdequacyTest, CalibrateCarriesTheAssessment) {
  sim::ErrorModel errors;
  errors.scale_noise_mm = kNoise;
  const Dataset data =
      test::SimulateOrDie(sim::PaperTruth(), sim::ObservablePlan(), errors);
  CalibrationOptions options;
  options.sphere_radius = 25.0;
  CalibrationResult result;
  ASSERT_TRUE(Calibrate(data, options, &result).ok());
  EXPECT_TRUE(result.adequacy.adequate);
  EXPECT_EQ(result.adequacy.checks.size(), 3u);  // depth, group, serial
  EXPECT_EQ(result.adequacy.by_group.size(), 10u);
}

}  // namespace
}  // namespace probecal
