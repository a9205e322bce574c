#include "probecal/simulation/simulate.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <random>
#include <string>
#include <vector>

#include "probecal/calibration/calibration.h"
#include "probecal/core/probe_model.h"
#include "probecal/io/atomic_file.h"
#include "probecal/io/csv.h"
#include "probecal/io/truth_json.h"
#include "probecal/simulation/design_study.h"
#include "test_tolerances.h"

namespace probecal::sim {
namespace {

using probecal::test::kRoundingTol;
using probecal::test::RoundingTolAt;

constexpr double kUm = 1e-3;  // mm
constexpr double kPi = 3.14159265358979323846;
// Statistical tests compare an estimate with its expectation within this many
// standard deviations of the estimator: with fixed seeds the outcome is
// deterministic, and 5 sigma leaves room for any other seed (p ~ 6e-7).
constexpr double kStatSigmas = 5.0;

// Tip centre in the machine frame from a point's readings (docs/method.md M1, M4).
Eigen::Vector3d Tip(const Truth& truth, const Dataset& data, std::size_t i) {
  return data.scale_in_machine[i] +
         truth.machine_from_probe * data.deflection_in_probe[i] +
         truth.offset_in_machine[data.orientation[i]];
}

// The method's residual (docs/method.md M3) at the truth.
double Residual(const Truth& truth, const Dataset& data, std::size_t i) {
  return (Tip(truth, data, i) - truth.sphere_center).norm() -
         truth.sphere_radius - truth.tip_radius;
}

double ResidualRms(const Truth& truth, const Dataset& data) {
  double sum = 0.0;
  for (std::size_t i = 0; i < data.size(); ++i) {
    sum += std::pow(Residual(truth, data, i), 2);
  }
  return std::sqrt(sum / data.size());
}

bool SameBits(const Dataset& a, const Dataset& b) {
  return a.scale_in_machine == b.scale_in_machine &&
         a.deflection_in_probe == b.deflection_in_probe && a.group == b.group &&
         a.orientation == b.orientation;
}

// A truth away from every special case: gains, a centre off the origin,
// three head orientations.
Truth GeneralTruth() {
  Truth truth = PaperTruth();
  truth.machine_from_probe.col(0) *= 1.01;
  truth.machine_from_probe.col(1) *= 0.98;
  truth.machine_from_probe(0, 2) += 0.03;
  truth.sphere_center = Eigen::Vector3d(120.0, -340.0, 55.0);
  truth.sphere_radius = 12.5;
  truth.tip_radius = 2.0;
  truth.offset_in_machine = {Eigen::Vector3d::Zero(),
                             Eigen::Vector3d(31.0, -7.5, 112.0),
                             Eigen::Vector3d(-80.25, 44.0, -3.0)};
  return truth;
}

ScanPlan GeneralPlan() {
  ScanPlan plan;
  plan.points_per_circle = 24;
  plan.latitude_elevations_deg = {30.0, -45.0};
  plan.depths_mm = {0.05, 0.3};
  plan.friction_ratio = 0.2;
  return plan;
}

// --- Random --------------------------------------------------------------

TEST(RandomTest, EngineIsTheStandardOne) {
  // The C++ standard fixes the 10000th output of a default-seeded mt19937_64.
  Random random(std::mt19937_64::default_seed);
  std::uint64_t x = 0;
  for (int i = 0; i < 10000; ++i) x = random.Bits();
  EXPECT_EQ(x, 9981545732273789042ull);
}

TEST(RandomTest, UniformFromBitsIsExact) {
  EXPECT_EQ(Random::UniformFromBits(0), 0.0);
  EXPECT_EQ(Random::UniformFromBits(std::uint64_t{1} << 11), 0x1p-53);
  EXPECT_EQ(Random::UniformFromBits(~std::uint64_t{0}), 1.0 - 0x1p-53);
  EXPECT_EQ(Random::UniformFromBits(std::uint64_t{1} << 63), 0.5);
}

// Pins the normal stream: a change here changes every simulated data set.
// Values from an independent Python implementation of mt19937_64 and
// Box-Muller; tolerance: libm's log/sin/cos may differ by an ulp.
TEST(RandomTest, NormalStreamIsPinned) {
  Random random(1);
  const double expected[] = {0.35099249780849107, 0.405290193321616,
                             1.0859449105047105,  0.14429265930606544,
                             0.789188776110496,   -0.49143895425895007};
  for (const double e : expected) {
    EXPECT_NEAR(random.Normal(), e, kRoundingTol<double>);
  }
}

TEST(RandomTest, NormalMoments) {
  constexpr int kCount = 200000;
  Random random(42);
  double sum = 0.0;
  double sum2 = 0.0;
  for (int i = 0; i < kCount; ++i) {
    const double z = random.Normal();
    sum += z;
    sum2 += z * z;
  }
  const double mean = sum / kCount;
  const double var = sum2 / kCount;
  // sd(mean) = 1 / sqrt(n); sd(mean of z^2) = sqrt(2 / n).
  EXPECT_NEAR(mean, 0.0, kStatSigmas / std::sqrt(kCount));
  EXPECT_NEAR(var, 1.0, kStatSigmas * std::sqrt(2.0 / kCount));
}

// --- Simulate: structure --------------------------------------------------

TEST(SimulateTest, SameSeedSameBitsOtherSeedDiffers) {
  const Truth truth = GeneralTruth();
  const ScanPlan plan = GeneralPlan();
  ErrorModel errors = PaperErrors(4, true, 7);
  errors.path_sigma_mm = errors.touch_sigma_mm = 1 * kUm;
  Dataset a, b, c;
  ASSERT_TRUE(Simulate(truth, plan, errors, &a).ok());
  ASSERT_TRUE(Simulate(truth, plan, errors, &b).ok());
  EXPECT_TRUE(SameBits(a, b));
  errors.seed = 8;
  ASSERT_TRUE(Simulate(truth, plan, errors, &c).ok());
  ASSERT_EQ(a.size(), c.size());
  EXPECT_EQ(a.group, c.group);
  EXPECT_NE(a.scale_in_machine, c.scale_in_machine);
  EXPECT_NE(a.deflection_in_probe, c.deflection_in_probe);
}

TEST(SimulateTest, PaperPlanCounts) {
  Dataset data;
  ASSERT_TRUE(
      Simulate(PaperTruth(), PaperPlan(), PaperErrors(1, false, 1), &data)
          .ok());
  ASSERT_EQ(data.size(), 384u);  // docs/method.md M8
  for (std::size_t i = 0; i < data.size(); ++i) {
    EXPECT_EQ(data.group[i], static_cast<int>(i / 128));
    EXPECT_EQ(data.orientation[i], 0);
    EXPECT_NEAR(data.deflection_in_probe[i].norm(), 0.05, kRoundingTol<double>);
  }
}

// The observable plan: 5 circles at 2 depths, 36 points each, and it
// determines every unknown of the linear model (docs/physics.md P1): the
// Cramer-Rao bound at the paper's truth has full rank, no quantity in a
// rank-deficient direction.
TEST(SimulateTest, ObservablePlanDeterminesTheLinearModel) {
  const ScanPlan plan = ObservablePlan();
  EXPECT_EQ(plan.NumCircles(), 5);
  EXPECT_EQ(plan.stem_half_angle_deg, 0.0);
  Dataset data;
  ASSERT_TRUE(Simulate(PaperTruth(), plan, ErrorModel(), &data).ok());
  ASSERT_EQ(data.size(), 5u * 2u * 36u);
  CalibrationOptions options;
  options.model = core::ModelType::kLinear;
  options.sphere_radius = PaperTruth().sphere_radius;
  CalibrationUncertainty bound;
  ASSERT_TRUE(CramerRaoBound(data, options,
                             ParametersAtTruth(PaperTruth(), options.model),
                             NoiseAlongNormal(0.002, 0.002), &bound)
                  .ok());
  EXPECT_EQ(bound.num_unknowns, 13);
  EXPECT_EQ(bound.rank, bound.num_unknowns);
  for (const Undetermined& u : bound.undetermined) {
    EXPECT_EQ(u.reason.find("rank-deficient"), std::string::npos)
        << u.quantity << ": " << u.reason;
  }
}

TEST(SimulateTest, GroupsNumberedOrientationCircleDepth) {
  const Truth truth = GeneralTruth();
  const ScanPlan plan = GeneralPlan();
  Dataset data;
  ASSERT_TRUE(Simulate(truth, plan, ErrorModel(), &data).ok());
  const int nk = truth.NumOrientations();
  const int nc = plan.NumCircles();
  const int nd = static_cast<int>(plan.depths_mm.size());
  ASSERT_EQ(nc, 5);
  ASSERT_EQ(data.size(),
            static_cast<std::size_t>(nk * nc * nd * plan.points_per_circle));
  std::size_t i = 0;
  for (int k = 0; k < nk; ++k) {
    for (int c = 0; c < nc; ++c) {
      for (int d = 0; d < nd; ++d) {
        for (int j = 0; j < plan.points_per_circle; ++j, ++i) {
          ASSERT_EQ(data.group[i], (k * nc + c) * nd + d);
          ASSERT_EQ(data.orientation[i], k);
          // No errors: the deflection's normal part is the nominal depth.
          const Eigen::Vector3d n =
              (Tip(truth, data, i) - truth.sphere_center).normalized();
          const Eigen::Vector3d deflection =
              truth.machine_from_probe * data.deflection_in_probe[i];
          EXPECT_NEAR(deflection.dot(n), plan.depths_mm[d], 1e-14);
          if (c >= 3) {  // latitude circle at its elevation
            EXPECT_NEAR(
                n.z(),
                std::sin(plan.latitude_elevations_deg[c - 3] * kPi / 180.0),
                1e-14);
          }
        }
      }
    }
  }
}

// Orientation k repeats the path: same tip centres, scale readings shifted
// by the offset (docs/method.md M4).
TEST(SimulateTest, OrientationsRepeatThePath) {
  const Truth truth = GeneralTruth();
  ScanPlan plan = GeneralPlan();
  Dataset data;
  ASSERT_TRUE(Simulate(truth, plan, ErrorModel(), &data).ok());
  const std::size_t per_orientation = data.size() / truth.NumOrientations();
  for (std::size_t i = 0; i < per_orientation; ++i) {
    for (int k = 1; k < truth.NumOrientations(); ++k) {
      const std::size_t ik = i + k * per_orientation;
      EXPECT_EQ(data.deflection_in_probe[ik], data.deflection_in_probe[i]);
      EXPECT_LT((data.scale_in_machine[ik] + truth.offset_in_machine[k] -
                 data.scale_in_machine[i])
                    .norm(),
                RoundingTolAt(500.0));
    }
  }
}

// --- Frames per orientation and second-order terms --------------------------

// The tip centre from a point's readings with orientation k's own frame:
// s + A_k p + Q_k m(p) + offset[k].
Eigen::Vector3d TipOf(const Truth& truth, const Dataset& data, std::size_t i) {
  const int k = data.orientation[i];
  const TruthFrame frame = truth.FrameOf(k);
  const Eigen::Vector3d& p = data.deflection_in_probe[i];
  return data.scale_in_machine[i] + frame.machine_from_probe * p +
         frame.quadratic * core::QuadraticTermsOf<double>(p) +
         truth.offset_in_machine[k];
}

double ResidualOf(const Truth& truth, const Dataset& data, std::size_t i) {
  return (TipOf(truth, data, i) - truth.sphere_center).norm() -
         truth.sphere_radius - truth.FrameOf(data.orientation[i]).tip_radius;
}

// Q of 0.01 mm^-1 on the squares: 2.5 um at |p| = 0.5 mm.
Eigen::Matrix<double, 3, 6> SomeQuadratic() {
  Eigen::Matrix<double, 3, 6> q;
  q << 0.010, -0.004, 0.003, 0.002, 0.0, 0.001,  //
      0.002, 0.010, -0.003, 0.0, 0.002, -0.001,  //
      -0.003, 0.002, 0.010, 0.001, -0.002, 0.0;
  return q;
}

// A head whose angles turn the probe (HeadFrame) and a star stylus (a ball,
// an offset and a matrix per tip), with Q: each point satisfies its own
// orientation's model to rounding and not the reference's.
TEST(FramesTest, EachOrientationFollowsItsOwnFrame) {
  Truth truth = GeneralTruth();
  truth.quadratic = SomeQuadratic();
  const TruthFrame home = truth.FrameOf(0);
  truth.frames = {home, HeadFrame(home, 30.0, 0.0), HeadFrame(home, 30.0, 90.0)};
  truth.frames[2].tip_radius = 3.0;
  ScanPlan plan = GeneralPlan();
  plan.depths_mm = {0.1, 0.3, 0.5};
  ErrorModel errors;
  errors.path_sigma_mm = 0.2;
  errors.touch_sigma_mm = 0.005;
  Dataset data;
  ASSERT_TRUE(Simulate(truth, plan, errors, &data).ok());
  Truth shared = truth;
  shared.frames.clear();  // the reference frame for every orientation
  double worst_shared = 0.0;
  for (std::size_t i = 0; i < data.size(); ++i) {
    // Rounding at the coordinates' magnitude (below 500 mm).
    EXPECT_NEAR(ResidualOf(truth, data, i), 0.0, RoundingTolAt(500.0));
    if (data.orientation[i] == 0) {
      EXPECT_EQ(ResidualOf(shared, data, i), ResidualOf(truth, data, i));
    } else {
      worst_shared =
          std::max(worst_shared, std::abs(ResidualOf(shared, data, i)));
    }
  }
  EXPECT_GT(worst_shared, 0.1);  // a turned frame misplaces the tip
}

// Q's effect: the readings differ from the linear probe's by -A^-1 Q m(p)
// to first order, 2.5 um at 0.5 mm for Q = SomeQuadratic.
TEST(FramesTest, QuadraticTermsChangeTheReadings) {
  Truth truth = GeneralTruth();
  ScanPlan plan = GeneralPlan();
  plan.depths_mm = {0.5};
  Dataset linear, nonlinear;
  ASSERT_TRUE(Simulate(truth, plan, ErrorModel(), &linear).ok());
  truth.quadratic = SomeQuadratic();
  ASSERT_TRUE(Simulate(truth, plan, ErrorModel(), &nonlinear).ok());
  ASSERT_EQ(linear.size(), nonlinear.size());
  const Eigen::Matrix3d a_inverse = truth.machine_from_probe.inverse();
  double largest = 0.0;
  for (std::size_t i = 0; i < linear.size(); ++i) {
    EXPECT_EQ(linear.scale_in_machine[i], nonlinear.scale_in_machine[i]);
    const Eigen::Vector3d& p = nonlinear.deflection_in_probe[i];
    const Eigen::Vector3d first_order =
        -a_inverse * truth.quadratic * core::QuadraticTermsOf<double>(p);
    const Eigen::Vector3d change = p - linear.deflection_in_probe[i];
    // Second order: |A^-1 Q| |dm/dp| |change| ~ 0.02 * 1 * 3e-3 ~ 1e-4 um.
    EXPECT_LT((change - first_order).norm(), 1e-7);
    largest = std::max(largest, change.norm());
  }
  EXPECT_GT(largest, 2.0 * kUm);
  EXPECT_LT(largest, 6.0 * kUm);
}

TEST(FramesTest, HeadFrameTurnsAboutXThenZ) {
  TruthFrame home;
  home.machine_from_probe = GeneralTruth().machine_from_probe;
  home.quadratic = SomeQuadratic();
  const TruthFrame same = HeadFrame(home, 0.0, 0.0);
  EXPECT_EQ(same.machine_from_probe, home.machine_from_probe);
  EXPECT_EQ(same.quadratic, home.quadratic);
  const TruthFrame turned = HeadFrame(home, 90.0, 90.0);
  // Rz(90) Rx(90) maps the X axis to Y, Y to Z and Z to X: the permutation
  // below, to the rounding of cos(pi / 2).
  Eigen::Matrix3d rotation;
  rotation << 0, 0, 1, 1, 0, 0, 0, 1, 0;
  EXPECT_LT((turned.machine_from_probe - rotation * home.machine_from_probe)
                .norm(),
            kRoundingTol<double>);
  EXPECT_LT((turned.quadratic - rotation * home.quadratic).norm(),
            kRoundingTol<double>);
}

TEST(FramesTest, BadFramesAreRejected) {
  Truth truth = GeneralTruth();
  std::string error;
  truth.frames = {truth.FrameOf(0)};  // 3 orientations
  EXPECT_FALSE(truth.IsValid(&error));
  EXPECT_NE(error.find("one entry per head orientation"), std::string::npos);
  truth.frames.assign(3, truth.FrameOf(0));
  EXPECT_TRUE(truth.IsValid(&error)) << error;
  truth.frames[1].machine_from_probe.col(2) =
      truth.frames[1].machine_from_probe.col(0);
  EXPECT_FALSE(truth.IsValid(&error));
  EXPECT_NE(error.find("frames[1].machine_from_probe"), std::string::npos);
  truth.frames[1] = truth.frames[0];
  truth.frames[2].tip_radius = 0.04;  // below the plan's 0.05 mm depth
  Dataset data;
  const Status status = Simulate(truth, GeneralPlan(), ErrorModel(), &data);
  EXPECT_FALSE(status.ok());
  EXPECT_NE(status.message().find("not below the tip radius 0.04"),
            std::string::npos);
  truth.frames[2].tip_radius = 2.0;
  truth.frames[2].quadratic = 100.0 * SomeQuadratic();  // p ~ 1/Q: no reading
  ScanPlan deep = GeneralPlan();
  deep.depths_mm = {1.5};
  const Status too_large = Simulate(truth, deep, ErrorModel(), &data);
  EXPECT_FALSE(too_large.ok());
  EXPECT_NE(too_large.message().find("quadratic terms too large"),
            std::string::npos);
  EXPECT_TRUE(data.empty());
}

// --- Simulate: the two readings of docs/physics.md P3 -------------------------

// Positioning error only: every point satisfies the model exactly, whatever
// the error's size. Tolerance: rounding at the coordinates' magnitude
// (|c| + R + r + |offset| < 500 mm).
TEST(SimulateTest, PositioningErrorKeepsDataConsistent) {
  const Truth truth = GeneralTruth();
  const ScanPlan plan = GeneralPlan();
  ErrorModel errors;
  errors.seed = 3;
  errors.path_sigma_mm = 0.5;  // large on purpose
  errors.touch_sigma_mm = 0.005;
  Dataset data, nominal;
  ASSERT_TRUE(Simulate(truth, plan, errors, &data).ok());
  ASSERT_TRUE(Simulate(truth, plan, ErrorModel(), &nominal).ok());
  ASSERT_EQ(data.size(), nominal.size());
  double max_shift = 0.0;
  for (std::size_t i = 0; i < data.size(); ++i) {
    EXPECT_NEAR(Residual(truth, data, i), 0.0, RoundingTolAt(500.0));
    max_shift = std::max(max_shift,
                         (Tip(truth, data, i) - Tip(truth, nominal, i)).norm());
  }
  EXPECT_GT(max_shift, 0.5);  // the errors did move the points
}

TEST(SimulateTest, PaperPositioningReadingIsConsistent) {
  const Truth truth = PaperTruth();
  for (const int experiment : {1, 2, 3}) {
    Dataset data;
    ASSERT_TRUE(
        Simulate(truth, PaperPlan(), PaperErrors(experiment, false, 11), &data)
            .ok());
    for (std::size_t i = 0; i < data.size(); ++i) {
      ASSERT_NEAR(Residual(truth, data, i), 0.0, RoundingTolAt(30.0))
          << "experiment " << experiment << " point " << i;
    }
  }
}

// Measurement noise of sigma per axis shows as a residual RMS of sigma (the
// residual is n . noise to first order; the second-order term is
// sigma^2 / (R + r) ~ 1e-10 mm). The RMS estimator's standard deviation is
// sigma / sqrt(2 N) for N points: tolerance kStatSigmas of it.
void ExpectNoiseRms(const ErrorModel& errors, double expected_sigma) {
  const Truth truth = PaperTruth();
  ScanPlan plan = PaperPlan();
  plan.points_per_circle = 1024;
  Dataset data;
  ASSERT_TRUE(Simulate(truth, plan, errors, &data).ok());
  const double n = static_cast<double>(data.size());
  EXPECT_NEAR(ResidualRms(truth, data), expected_sigma,
              kStatSigmas * expected_sigma / std::sqrt(2.0 * n));
  double mean = 0.0;
  for (std::size_t i = 0; i < data.size(); ++i) {
    mean += Residual(truth, data, i) / n;
  }
  EXPECT_NEAR(mean, 0.0, kStatSigmas * expected_sigma / std::sqrt(n));
}

TEST(SimulateTest, ScaleNoiseGivesItsSigma) {
  ErrorModel errors;
  errors.seed = 5;
  errors.scale_noise_mm = 2 * kUm;
  ExpectNoiseRms(errors, 2 * kUm);
}

TEST(SimulateTest, ProbeNoiseGivesItsSigma) {
  ErrorModel errors;  // A is a rotation: sigma per probe axis = per normal
  errors.seed = 6;
  errors.probe_noise_mm = 2 * kUm;
  ExpectNoiseRms(errors, 2 * kUm);
}

TEST(SimulateTest, FormErrorGivesItsSigma) {
  ErrorModel errors;
  errors.seed = 7;
  errors.form_error_mm = 2 * kUm;
  ExpectNoiseRms(errors, 2 * kUm);
}

TEST(SimulateTest, PaperExperimentFourNoise) {
  // Noise reading: scale, probe and form, independent: sqrt(3) sigma.
  ExpectNoiseRms(PaperErrors(4, true, 9), std::sqrt(3.0) * 2 * kUm);
  // Positioning reading: the form error is left (docs/physics.md P3).
  ExpectNoiseRms(PaperErrors(4, false, 9), 2 * kUm);
}

// --- Simulate: geometry options ------------------------------------------

// D = d (n - f t): the tangential part is f d against the scan direction
// t = a x n / |a x n| (a: the circle's axis), and opposite to the travel.
TEST(SimulateTest, FrictionDeflectsAgainstTheScanDirection) {
  const Truth truth = PaperTruth();
  ScanPlan plan = PaperPlan();
  plan.points_per_circle = 64;
  plan.latitude_elevations_deg = {40.0};
  plan.depths_mm = {0.1};
  plan.friction_ratio = 0.25;
  Dataset data;
  ASSERT_TRUE(Simulate(truth, plan, ErrorModel(), &data).ok());
  ASSERT_EQ(data.size(), 4u * 64u);
  const double d = 0.1;
  const double f = 0.25;
  for (std::size_t i = 0; i < data.size(); ++i) {
    const int circle = data.group[i];
    const Eigen::Vector3d axis = Eigen::Vector3d::Unit(circle < 3 ? circle : 2);
    const Eigen::Vector3d x = Tip(truth, data, i);
    const Eigen::Vector3d n = (x - truth.sphere_center).normalized();
    const Eigen::Vector3d t = axis.cross(n).normalized();
    const Eigen::Vector3d deflection =
        truth.machine_from_probe * data.deflection_in_probe[i];
    EXPECT_NEAR(deflection.dot(n), d, 1e-14);
    const Eigen::Vector3d tangential = deflection - deflection.dot(n) * n;
    EXPECT_LT((tangential + f * d * t).norm(), 1e-14) << "point " << i;
    // The travel to the next point of the circle goes along +t.
    const std::size_t next = (i % 64 == 63) ? i - 63 : i + 1;
    EXPECT_LT(tangential.dot(Tip(truth, data, next) - x), 0.0);
  }
}

// The stem at -Z with a 30 degree half angle blocks, on the 128-point X and
// Y great circles, the 21 points within 30 degrees of the south pole
// (q in (240, 300) and (150, 210) degrees, steps of 2.8125); the equator is
// clear. The rest are the unblocked run's points, errors included.
TEST(SimulateTest, StemBlocksTheCone) {
  const Truth truth = PaperTruth();
  const ErrorModel errors = PaperErrors(4, true, 21);
  ScanPlan plan = PaperPlan();
  Dataset full, blocked;
  ASSERT_TRUE(Simulate(truth, plan, errors, &full).ok());
  plan.stem_half_angle_deg = 30.0;
  ASSERT_TRUE(Simulate(truth, plan, errors, &blocked).ok());
  EXPECT_EQ(blocked.size(), 384u - 2u * 21u);
  const double cos_cone = std::cos(30.0 * kPi / 180.0);
  std::size_t b = 0;
  for (std::size_t i = 0; i < full.size(); ++i) {
    const Eigen::Vector3d n =
        (Tip(truth, full, i) - truth.sphere_center).normalized();
    // Noise tilts n by ~1e-4 rad; the nearest point is 0.9 degree off the
    // cone's edge.
    if (n.dot(Eigen::Vector3d(0, 0, -1)) > cos_cone) continue;
    ASSERT_LT(b, blocked.size());
    EXPECT_EQ(blocked.scale_in_machine[b], full.scale_in_machine[i]);
    EXPECT_EQ(blocked.deflection_in_probe[b], full.deflection_in_probe[i]);
    EXPECT_EQ(blocked.group[b], full.group[i]);
    ++b;
  }
  EXPECT_EQ(b, blocked.size());
}

// R(n) = R + a Re((n_x + i n_y)^3): a cos(3 q) on the Z great circle,
// a Re((i cos q)^3) = 0 on the X great circle.
TEST(SimulateTest, LobingFollowsItsFormula) {
  const Truth truth = PaperTruth();
  ErrorModel errors;
  errors.lobing_amplitude_mm = 1.5 * kUm;
  errors.lobing_order = 3;
  Dataset data;
  ASSERT_TRUE(Simulate(truth, PaperPlan(), errors, &data).ok());
  for (int j = 0; j < 128; ++j) {
    const double q = 2.0 * kPi * j / 128;
    EXPECT_NEAR(Residual(truth, data, j), 0.0, RoundingTolAt(30.0));
    EXPECT_NEAR(Residual(truth, data, 256 + j), 1.5 * kUm * std::cos(3 * q),
                RoundingTolAt(30.0));
  }
}

// --- Simulate: stiffness anisotropy (simulate.h top) ----------------------

// The simulator before stiffness anisotropy existed (simulate.h top with
// D = d (n - f t)), restated expression for expression from that version.
// With isotropic compliance Simulate must reproduce it bit for bit.
double ReferenceSectoral(double x, double y, int m) {
  double re = 1.0;
  double im = 0.0;
  for (int i = 0; i < m; ++i) {
    const double next_re = re * x - im * y;
    im = re * y + im * x;
    re = next_re;
  }
  return re;
}

Dataset ReferenceSimulate(const Truth& truth, const ScanPlan& plan,
                          const ErrorModel& errors) {
  const Eigen::Matrix3d probe_from_machine = truth.machine_from_probe.inverse();
  const Eigen::Vector3d stem = plan.stem_direction.normalized();
  const bool has_stem = plan.stem_half_angle_deg > 0.0;
  const double cos_stem = std::cos(plan.stem_half_angle_deg * kPi / 180.0);
  const double big_r = truth.sphere_radius;
  const double f = plan.friction_ratio;
  Random random(errors.seed);
  Dataset data;
  int group = 0;
  for (int k = 0; k < truth.NumOrientations(); ++k) {
    const Eigen::Vector3d& offset = truth.offset_in_machine[k];
    for (int circle = 0; circle < plan.NumCircles(); ++circle) {
      for (std::size_t di = 0; di < plan.depths_mm.size(); ++di, ++group) {
        const double depth = plan.depths_mm[di];
        for (int j = 0; j < plan.points_per_circle; ++j) {
          const Eigen::Vector3d path_draw = random.Normal3();
          const double touch_draw = random.Normal();
          const double form_draw = random.Normal();
          const Eigen::Vector3d scale_draw = random.Normal3();
          const Eigen::Vector3d probe_draw = random.Normal3();

          const double q = 2.0 * kPi * j / plan.points_per_circle;
          const double cq = std::cos(q);
          const double sq = std::sin(q);
          Eigen::Vector3d normal = Eigen::Vector3d::Zero();
          Eigen::Vector3d tangent = Eigen::Vector3d::Zero();
          if (plan.great_circles && circle < 3) {
            normal((circle + 1) % 3) = cq;
            normal((circle + 2) % 3) = sq;
            tangent((circle + 1) % 3) = -sq;
            tangent((circle + 2) % 3) = cq;
          } else {
            const int latitude = circle - (plan.great_circles ? 3 : 0);
            const double e =
                plan.latitude_elevations_deg[latitude] * kPi / 180.0;
            const double ce = std::cos(e);
            normal = Eigen::Vector3d(ce * cq, ce * sq, std::sin(e));
            tangent = Eigen::Vector3d(-sq, cq, 0.0);
          }
          if (has_stem && normal.dot(stem) > cos_stem) continue;

          const Eigen::Vector3d g = errors.path_sigma_mm * path_draw;
          const Eigen::Vector3d shift = g - g.dot(normal) * normal;
          normal = (normal + shift / big_r).normalized();
          tangent = (tangent - tangent.dot(normal) * normal).normalized();
          const double d = depth + errors.touch_sigma_mm * touch_draw;
          const double local_r = big_r + errors.form_error_mm * form_draw +
                                 errors.lobing_amplitude_mm *
                                     ReferenceSectoral(normal.x(), normal.y(),
                                                       errors.lobing_order);
          const Eigen::Vector3d tip =
              truth.sphere_center + (local_r + truth.tip_radius) * normal;
          const Eigen::Vector3d deflection = d * (normal - f * tangent);
          const Eigen::Vector3d p = probe_from_machine * deflection +
                                    errors.probe_noise_mm * probe_draw;
          const Eigen::Vector3d s =
              tip - deflection - offset + errors.scale_noise_mm * scale_draw;
          data.Add(s, p, group, k);
        }
      }
    }
  }
  return data;
}

// Every error on, a stem, friction, latitude circles, three orientations.
ErrorModel EveryError(std::uint64_t seed) {
  ErrorModel errors = PaperErrors(4, true, seed);
  errors.path_sigma_mm = 0.02;
  errors.touch_sigma_mm = 1 * kUm;
  errors.lobing_amplitude_mm = 0.5 * kUm;
  errors.lobing_order = 5;
  return errors;
}

TEST(ComplianceTest, IsotropicIsThePreviousModelBitForBit) {
  const Truth truth = GeneralTruth();
  ScanPlan plan = GeneralPlan();
  plan.stem_half_angle_deg = 25.0;
  const ErrorModel errors = EveryError(17);
  const Dataset reference = ReferenceSimulate(truth, plan, errors);
  ASSERT_GT(reference.size(), 0u);
  for (const double c : {1.0, 2.5, 1e-3}) {
    plan.compliance_in_probe = Eigen::Vector3d::Constant(c);
    ASSERT_TRUE(plan.IsotropicCompliance());
    Dataset data;
    ASSERT_TRUE(Simulate(truth, plan, errors, &data).ok());
    EXPECT_TRUE(SameBits(data, reference)) << "compliance " << c;
  }
  // The paper's data sets too.
  for (const int experiment : {1, 2, 3, 4}) {
    for (const bool noise : {false, true}) {
      const ErrorModel e = PaperErrors(experiment, noise, 42);
      Dataset data;
      ASSERT_TRUE(Simulate(PaperTruth(), PaperPlan(), e, &data).ok());
      EXPECT_TRUE(
          SameBits(data, ReferenceSimulate(PaperTruth(), PaperPlan(), e)))
          << "experiment " << experiment << " noise " << noise;
    }
  }
}

// Anisotropic: the data stay exactly consistent under any positioning error
// (the tip centre is on the sphere, x = s + A p + offset), and the normal
// part of the deflection is the touch depth.
TEST(ComplianceTest, AnisotropicKeepsDataConsistent) {
  const Truth truth = GeneralTruth();
  ScanPlan plan = GeneralPlan();
  plan.compliance_in_probe = Eigen::Vector3d(1.0, 0.6, 1.8);
  ErrorModel errors;
  errors.seed = 3;
  errors.path_sigma_mm = 0.5;  // large on purpose
  errors.touch_sigma_mm = 0.005;
  Dataset data, nominal, isotropic;
  ASSERT_TRUE(Simulate(truth, plan, errors, &data).ok());
  ASSERT_TRUE(Simulate(truth, plan, ErrorModel(), &nominal).ok());
  for (std::size_t i = 0; i < data.size(); ++i) {
    EXPECT_NEAR(Residual(truth, data, i), 0.0, RoundingTolAt(500.0));
  }
  // Error-free: the normal part is the nominal depth.
  const int nd = static_cast<int>(plan.depths_mm.size());
  for (std::size_t i = 0; i < nominal.size(); ++i) {
    const Eigen::Vector3d n =
        (Tip(truth, nominal, i) - truth.sphere_center).normalized();
    const Eigen::Vector3d deflection =
        truth.machine_from_probe * nominal.deflection_in_probe[i];
    EXPECT_NEAR(deflection.dot(n), plan.depths_mm[nominal.group[i] % nd],
                1e-14);
  }
  // Same tip centres as the isotropic model: only the split of x between
  // s and A p changes.
  plan.compliance_in_probe.setOnes();
  ASSERT_TRUE(Simulate(truth, plan, ErrorModel(), &isotropic).ok());
  ASSERT_EQ(isotropic.size(), nominal.size());
  double max_change = 0.0;
  for (std::size_t i = 0; i < nominal.size(); ++i) {
    EXPECT_LT((Tip(truth, nominal, i) - Tip(truth, isotropic, i)).norm(),
              RoundingTolAt(500.0));
    max_change = std::max(max_change, (nominal.deflection_in_probe[i] -
                                       isotropic.deflection_in_probe[i])
                                          .norm());
  }
  EXPECT_GT(max_change, 0.01);  // mm: the anisotropy did change the readings
}

// A = identity, C = diag(1, 1, c), no friction. On the X great circle
// n = (0, cos q, sin q): D = d (0, cos q, c sin q) / (cos^2 q + c sin^2 q),
// off the normal by d |(c - 1) sin q cos q| / (cos^2 q + c sin^2 q) (d / 3 at
// q = 45 degrees for c = 0.5). On the Z great circle (n in XY) D = d n.
TEST(ComplianceTest, FollowsItsFormula) {
  Truth truth = PaperTruth();
  truth.machine_from_probe.setIdentity();
  ScanPlan plan = PaperPlan();
  plan.points_per_circle = 64;
  const double c = 0.5;
  const double d = 0.05;
  plan.compliance_in_probe = Eigen::Vector3d(1.0, 1.0, c);
  Dataset data;
  ASSERT_TRUE(Simulate(truth, plan, ErrorModel(), &data).ok());
  ASSERT_EQ(data.size(), 3u * 64u);
  double off_normal_45 = 0.0;
  for (int j = 0; j < 64; ++j) {
    const double q = 2.0 * kPi * j / 64;
    const double cq = std::cos(q);
    const double sq = std::sin(q);
    const double w = cq * cq + c * sq * sq;
    const Eigen::Vector3d expected = d * Eigen::Vector3d(0.0, cq, c * sq) / w;
    EXPECT_LT((data.deflection_in_probe[j] - expected).norm(),
              kRoundingTol<double> * d);
    const Eigen::Vector3d n(0.0, cq, sq);
    const Eigen::Vector3d& p = data.deflection_in_probe[j];
    const double off_normal = (p - p.dot(n) * n).norm();
    EXPECT_NEAR(off_normal, d * std::abs((c - 1.0) * sq * cq) / w,
                kRoundingTol<double> * d);
    if (j == 8) off_normal_45 = off_normal;  // q = 45 degrees

    const Eigen::Vector3d n_z(cq, sq, 0.0);  // Z great circle, group 2
    EXPECT_LT((data.deflection_in_probe[128 + j] - d * n_z).norm(),
              kRoundingTol<double> * d);
  }
  EXPECT_NEAR(off_normal_45, d / 3.0, kRoundingTol<double> * d);
}

// M = A C A^-1: for A = Q G (unit axes times gains) M = Q C Q^T, so the
// machine-frame deflection does not depend on the gains, and it is the
// documented D = d M F / (n . M F) with F = n - f t.
TEST(ComplianceTest, MachineDeflectionIsSymmetricComplianceOfTheAxes) {
  const Truth rotation = PaperTruth();
  Truth gains = rotation;
  gains.machine_from_probe = rotation.machine_from_probe *
                             Eigen::Vector3d(1.02, 0.97, 1.1).asDiagonal();
  ScanPlan plan = GeneralPlan();
  plan.friction_ratio = 0.3;
  plan.compliance_in_probe = Eigen::Vector3d(0.7, 1.0, 2.0);
  Dataset a, b;
  ASSERT_TRUE(Simulate(rotation, plan, ErrorModel(), &a).ok());
  ASSERT_TRUE(Simulate(gains, plan, ErrorModel(), &b).ok());
  ASSERT_EQ(a.size(), b.size());
  const Eigen::Matrix3d& q = rotation.machine_from_probe;
  const Eigen::Matrix3d m =
      q * plan.compliance_in_probe.asDiagonal() * q.transpose();
  const int nd = static_cast<int>(plan.depths_mm.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    const Eigen::Vector3d da = q * a.deflection_in_probe[i];
    const Eigen::Vector3d db =
        gains.machine_from_probe * b.deflection_in_probe[i];
    EXPECT_LT((da - db).norm(), kRoundingTol<double>);
    // Rebuild n and t from the circle (simulate.h ScanPlan).
    const Eigen::Vector3d n =
        (Tip(rotation, a, i) - rotation.sphere_center).normalized();
    const int circle = (a.group[i] / nd) % plan.NumCircles();
    const Eigen::Vector3d axis = Eigen::Vector3d::Unit(circle < 3 ? circle : 2);
    const Eigen::Vector3d t = axis.cross(n).normalized();
    const Eigen::Vector3d mf = m * (n - plan.friction_ratio * t);
    const double depth = plan.depths_mm[a.group[i] % nd];
    EXPECT_LT((da - depth * mf / n.dot(mf)).norm(), 1e-13) << "point " << i;
  }
}

TEST(ComplianceTest, RejectsExtremeTilt) {
  std::string error;
  ScanPlan plan;
  for (const Eigen::Vector3d& c :
       {Eigen::Vector3d(1, 1, 0), Eigen::Vector3d(1, -1, 1),
        Eigen::Vector3d(1, NAN, 1), Eigen::Vector3d(1, 1, 101)}) {
    plan.compliance_in_probe = c;
    EXPECT_FALSE(plan.IsValid(&error)) << c.transpose();
    EXPECT_NE(error.find("compliance_in_probe"), std::string::npos) << error;
  }
  plan.compliance_in_probe = Eigen::Vector3d(1, 1, 100);
  EXPECT_TRUE(plan.IsValid(&error)) << error;

  // Valid alone, but with full friction some deflection leans beyond
  // acos(kMinNormalFraction): rejected, output untouched.
  plan.compliance_in_probe = Eigen::Vector3d(1, 1, 0.02);
  plan.friction_ratio = 1.0;
  Dataset data;
  data.Add({1, 2, 3}, {4, 5, 6});
  const Status status = Simulate(PaperTruth(), plan, ErrorModel(), &data);
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(status.message().find("off the surface normal"), std::string::npos)
      << status.message();
  EXPECT_EQ(data.size(), 1u);
}

// --- Truth JSON (io/truth_json.h) ------------------------------------------

// format_version 2: Q and a frame per orientation; the top-level keys are
// orientation 0's.
TEST(TruthJsonTest, PerOrientationFramesAndQuadratic) {
  Truth truth = GeneralTruth();
  truth.quadratic = SomeQuadratic();
  const nlohmann::json shared =
      nlohmann::json::parse(TruthToJson(truth, GeneralPlan(), ErrorModel()));
  EXPECT_EQ(shared.at("version"), 1);
  EXPECT_EQ(shared.at("format_version"), 2);
  EXPECT_EQ(shared.at("orientation_model"), "offset");
  ASSERT_EQ(shared.at("orientations").size(), 3u);
  const TruthFrame home = truth.FrameOf(0);
  truth.frames = {home, HeadFrame(home, 0.0, 30.0), HeadFrame(home, 0.0, 90.0)};
  const nlohmann::json head =
      nlohmann::json::parse(TruthToJson(truth, GeneralPlan(), ErrorModel()));
  EXPECT_EQ(head.at("orientation_model"), "frame");
  truth.frames[1].tip_radius = 1.5;
  const nlohmann::json star =
      nlohmann::json::parse(TruthToJson(truth, GeneralPlan(), ErrorModel()));
  EXPECT_EQ(star.at("orientation_model"), "tip");
  for (int k = 0; k < 3; ++k) {
    const nlohmann::json& o = star.at("orientations").at(k);
    const TruthFrame frame = truth.FrameOf(k);
    EXPECT_EQ(o.at("index"), k);
    EXPECT_EQ(o.at("tip_radius").get<double>(), frame.tip_radius);
    for (int r = 0; r < 3; ++r) {
      EXPECT_EQ(o.at("offset").at(r).get<double>(),
                truth.offset_in_machine[k](r));
      for (int c = 0; c < 3; ++c) {
        EXPECT_EQ(o.at("matrix").at(r).at(c).get<double>(),
                  frame.machine_from_probe(r, c));
      }
      for (int c = 0; c < 6; ++c) {
        EXPECT_EQ(o.at("quadratic").at(r).at(c).get<double>(),
                  frame.quadratic(r, c));
        EXPECT_EQ(star.at("quadratic").at(r).at(c).get<double>(),
                  home.quadratic(r, c));
      }
    }
  }
  EXPECT_EQ(star.at("matrix"), star.at("orientations").at(0).at("matrix"));
  EXPECT_EQ(star.at("tip_radius"), star.at("orientations").at(0).at("tip_radius"));
}

TEST(TruthJsonTest, HasEveryKeyWithTheExactValues) {
  const Truth truth = GeneralTruth();
  ScanPlan plan = GeneralPlan();
  plan.compliance_in_probe = Eigen::Vector3d(1.0, 0.8, 1.25);
  plan.stem_half_angle_deg = 30.0;
  ErrorModel errors = EveryError((std::uint64_t{1} << 63) + 5);
  const nlohmann::json doc =
      nlohmann::json::parse(TruthToJson(truth, plan, errors));
  EXPECT_EQ(doc.at("format"), "probecal-truth");
  EXPECT_EQ(doc.at("sphere_radius").get<double>(), truth.sphere_radius);
  EXPECT_EQ(doc.at("tip_radius").get<double>(), truth.tip_radius);
  const Eigen::Matrix3d& a = truth.machine_from_probe;
  for (int r = 0; r < 3; ++r) {
    EXPECT_EQ(doc.at("sphere_center").at(r).get<double>(),
              truth.sphere_center(r));
    for (int c = 0; c < 3; ++c) {  // row-major, bit for bit
      EXPECT_EQ(doc.at("matrix").at(r).at(c).get<double>(), a(r, c));
    }
  }
  const char* axis_names[3] = {"x", "y", "z"};
  for (int c = 0; c < 3; ++c) {
    const auto& axis = doc.at("axes").at(axis_names[c]);
    const Eigen::Vector3d v(axis.at(0), axis.at(1), axis.at(2));
    EXPECT_NEAR(v.norm(), 1.0, kRoundingTol<double>);
    EXPECT_LT((v - a.col(c).normalized()).norm(), kRoundingTol<double>);
    EXPECT_NEAR(doc.at("gains").at(c).get<double>(), a.col(c).norm(),
                kRoundingTol<double>);
  }
  ASSERT_EQ(doc.at("offsets").size(), 3u);
  for (int k = 0; k < 3; ++k) {
    for (int i = 0; i < 3; ++i) {
      EXPECT_EQ(doc.at("offsets").at(k).at(i).get<double>(),
                truth.offset_in_machine[k](i));
    }
  }
  const auto& p = doc.at("plan");
  EXPECT_EQ(p.at("points_per_circle"), plan.points_per_circle);
  EXPECT_EQ(p.at("great_circles"), plan.great_circles);
  EXPECT_EQ(p.at("latitude_elevations_deg").get<std::vector<double>>(),
            plan.latitude_elevations_deg);
  EXPECT_EQ(p.at("depths_mm").get<std::vector<double>>(), plan.depths_mm);
  EXPECT_EQ(p.at("friction_ratio").get<double>(), plan.friction_ratio);
  EXPECT_EQ(p.at("compliance_in_probe").at(1).get<double>(), 0.8);
  EXPECT_EQ(p.at("stem_direction").at(2).get<double>(), -1.0);
  EXPECT_EQ(p.at("stem_half_angle_deg").get<double>(), 30.0);
  EXPECT_EQ(p.at("num_circles"), 5);
  const auto& e = doc.at("errors");
  EXPECT_EQ(e.at("seed").get<std::uint64_t>(), errors.seed);
  EXPECT_EQ(e.at("path_sigma_mm").get<double>(), errors.path_sigma_mm);
  EXPECT_EQ(e.at("touch_sigma_mm").get<double>(), errors.touch_sigma_mm);
  EXPECT_EQ(e.at("scale_noise_mm").get<double>(), errors.scale_noise_mm);
  EXPECT_EQ(e.at("probe_noise_mm").get<double>(), errors.probe_noise_mm);
  EXPECT_EQ(e.at("form_error_mm").get<double>(), errors.form_error_mm);
  EXPECT_EQ(e.at("lobing_amplitude_mm").get<double>(),
            errors.lobing_amplitude_mm);
  EXPECT_EQ(e.at("lobing_order"), errors.lobing_order);
  EXPECT_EQ(e.at("exactly_consistent"), false);
  EXPECT_EQ(
      nlohmann::json::parse(TruthToJson(truth, plan, PaperErrors(3, false, 1)))
          .at("errors")
          .at("exactly_consistent"),
      true);
}

// A fresh directory for the file tests, removed afterwards.
class TruthFilesTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("probecal_simulate_test_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::remove_all(dir_);
    ASSERT_TRUE(std::filesystem::create_directory(dir_));
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string Path(const std::string& name) const { return dir_ / name; }
  // Files in the directory (staging leftovers would show here).
  std::size_t NumFiles() const {
    std::size_t n = 0;
    for (const auto& entry : std::filesystem::directory_iterator(dir_)) {
      (void)entry;
      ++n;
    }
    return n;
  }

  std::filesystem::path dir_;
};

TEST_F(TruthFilesTest, WritesThePair) {
  const Truth truth = PaperTruth();
  const ScanPlan plan = PaperPlan();
  const ErrorModel errors = PaperErrors(2, false, 5);
  Dataset data;
  ASSERT_TRUE(Simulate(truth, plan, errors, &data).ok());
  const Status status = WriteSimulationFiles(
      Path("d.csv"), data, Path("t.json"), truth, plan, errors);
  ASSERT_TRUE(status.ok()) << status.message();
  EXPECT_EQ(NumFiles(), 2u);
  Dataset back;
  ASSERT_TRUE(ReadDatasetCsv(Path("d.csv"), &back).ok());
  EXPECT_TRUE(SameBits(back, data));
  std::string text;
  ASSERT_TRUE(ReadFile(Path("t.json"), &text).ok());
  EXPECT_EQ(text, TruthToJson(truth, plan, errors));

  // Without a truth path only the data set is written; WriteTruthJson alone.
  ASSERT_TRUE(
      WriteSimulationFiles(Path("only.csv"), data, "", truth, plan, errors)
          .ok());
  ASSERT_TRUE(WriteTruthJson(Path("alone.json"), truth, plan, errors).ok());
  EXPECT_EQ(NumFiles(), 4u);
}

TEST_F(TruthFilesTest, FailureLeavesNeitherFileChanged) {
  const Truth truth = PaperTruth();
  const ScanPlan plan = PaperPlan();
  const ErrorModel errors;
  Dataset data;
  ASSERT_TRUE(Simulate(truth, plan, errors, &data).ok());
  ASSERT_TRUE(WriteFileAtomically(Path("d.csv"), "old data\n").ok());
  ASSERT_TRUE(WriteFileAtomically(Path("t.json"), "old truth\n").ok());
  auto expect_unchanged = [&] {
    std::string text;
    ASSERT_TRUE(ReadFile(Path("d.csv"), &text).ok());
    EXPECT_EQ(text, "old data\n");
    ASSERT_TRUE(ReadFile(Path("t.json"), &text).ok());
    EXPECT_EQ(text, "old truth\n");
    EXPECT_EQ(NumFiles(), 2u);  // no staged or temporary file left
  };
  // The truth's directory does not exist: the data set is not written.
  EXPECT_EQ(WriteSimulationFiles(Path("d.csv"), data, Path("none/t.json"),
                                 truth, plan, errors)
                .code(),
            StatusCode::kIoError);
  expect_unchanged();
  // The data set's directory does not exist: the truth is not written.
  EXPECT_EQ(WriteSimulationFiles(Path("none/d.csv"), data, Path("t.json"),
                                 truth, plan, errors)
                .code(),
            StatusCode::kIoError);
  expect_unchanged();
  // The same file twice, also spelled differently.
  EXPECT_EQ(WriteSimulationFiles(Path("d.csv"), data, Path("./d.csv"), truth,
                                 plan, errors)
                .code(),
            StatusCode::kInvalidArgument);
  expect_unchanged();
  // Invalid settings.
  Truth bad = truth;
  bad.tip_radius = -1.0;
  EXPECT_EQ(WriteSimulationFiles(Path("d.csv"), data, Path("t.json"), bad, plan,
                                 errors)
                .code(),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(WriteTruthJson(Path("t.json"), bad, plan, errors).code(),
            StatusCode::kInvalidArgument);
  expect_unchanged();
}

// --- Validation -----------------------------------------------------------

TEST(SimulateTest, BadOptionsGiveErrors) {
  std::string error;
  EXPECT_TRUE(Truth().IsValid(&error));
  EXPECT_TRUE(ScanPlan().IsValid(&error));
  EXPECT_TRUE(ErrorModel().IsValid(&error));

  auto bad_truth = [](auto edit) {
    Truth truth;
    edit(truth);
    std::string message;
    EXPECT_FALSE(truth.IsValid(&message));
    EXPECT_FALSE(message.empty());
  };
  bad_truth([](Truth& t) { t.sphere_radius = 0.0; });
  bad_truth([](Truth& t) { t.tip_radius = -1.0; });
  bad_truth([](Truth& t) { t.sphere_center.x() = NAN; });
  bad_truth([](Truth& t) {
    t.machine_from_probe.col(2) = t.machine_from_probe.col(0);
  });
  bad_truth([](Truth& t) { t.offset_in_machine.clear(); });
  bad_truth(
      [](Truth& t) { t.offset_in_machine[0] = Eigen::Vector3d(1, 0, 0); });
  bad_truth([](Truth& t) {
    t.offset_in_machine.push_back(Eigen::Vector3d(INFINITY, 0, 0));
  });

  auto bad_plan = [](auto edit) {
    ScanPlan plan;
    edit(plan);
    std::string message;
    EXPECT_FALSE(plan.IsValid(&message));
    EXPECT_FALSE(message.empty());
  };
  bad_plan([](ScanPlan& p) { p.points_per_circle = 0; });
  bad_plan([](ScanPlan& p) { p.great_circles = false; });
  bad_plan([](ScanPlan& p) { p.latitude_elevations_deg = {90.0}; });
  bad_plan([](ScanPlan& p) { p.depths_mm.clear(); });
  bad_plan([](ScanPlan& p) { p.depths_mm = {0.05, 0.0}; });
  bad_plan([](ScanPlan& p) { p.friction_ratio = -0.1; });
  bad_plan([](ScanPlan& p) { p.friction_ratio = 1.5; });
  bad_plan([](ScanPlan& p) { p.stem_direction.setZero(); });
  bad_plan([](ScanPlan& p) { p.stem_half_angle_deg = 90.0; });

  auto bad_errors = [](auto edit) {
    ErrorModel errors;
    edit(errors);
    std::string message;
    EXPECT_FALSE(errors.IsValid(&message));
    EXPECT_FALSE(message.empty());
  };
  bad_errors([](ErrorModel& e) { e.path_sigma_mm = -1e-3; });
  bad_errors([](ErrorModel& e) { e.scale_noise_mm = NAN; });
  bad_errors([](ErrorModel& e) { e.lobing_amplitude_mm = INFINITY; });
  bad_errors([](ErrorModel& e) { e.lobing_order = 0; });
  EXPECT_FALSE(PaperErrors(0, false, 1).IsValid(&error));
  EXPECT_FALSE(PaperErrors(5, true, 1).IsValid(&error));
}

TEST(SimulateTest, SimulateRejectsAndLeavesOutputUntouched) {
  Dataset data;
  data.Add({1, 2, 3}, {4, 5, 6});
  auto expect_rejected = [&data](const Truth& truth, const ScanPlan& plan,
                                 const ErrorModel& errors) {
    const Status status = Simulate(truth, plan, errors, &data);
    EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
    EXPECT_FALSE(status.message().empty());
    EXPECT_EQ(data.size(), 1u);
  };
  Truth truth;
  truth.tip_radius = 0.0;
  expect_rejected(truth, ScanPlan(), ErrorModel());
  ScanPlan plan;
  plan.depths_mm = {5.0};  // not below the 5 mm tip radius
  expect_rejected(Truth(), plan, ErrorModel());
  ErrorModel errors;
  errors.touch_sigma_mm = 0.01;  // 8 sigma above the 0.05 mm depth
  expect_rejected(Truth(), ScanPlan(), errors);
  errors = ErrorModel();
  errors.form_error_mm = 4.0;  // 8 sigma above R = 25
  expect_rejected(Truth(), ScanPlan(), errors);
  expect_rejected(Truth(), ScanPlan(), PaperErrors(7, true, 1));
  plan = ScanPlan();
  plan.points_per_circle = 1 << 30;  // beyond kMaxSimulatedPoints
  expect_rejected(Truth(), plan, ErrorModel());
  EXPECT_EQ(Simulate(Truth(), ScanPlan(), ErrorModel(), nullptr).code(),
            StatusCode::kInvalidArgument);
}

// --- The paper's set-up (docs/method.md M8) -------------------------------------

TEST(PaperTest, TruthAxesAreOrthonormal) {
  const Truth truth = PaperTruth();
  std::string error;
  EXPECT_TRUE(truth.IsValid(&error)) << error;
  const Eigen::Matrix3d& a = truth.machine_from_probe;
  EXPECT_LT(
      (a.transpose() * a - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff(),
      kRoundingTol<double>);
  EXPECT_NEAR(a.determinant(), 1.0, kRoundingTol<double>);
  // Within the 6-digit print resolution of the paper's axes.
  EXPECT_LT((a.col(0) - Eigen::Vector3d(0.998062, 0.019898, 0.058962))
                .cwiseAbs()
                .maxCoeff(),
            5e-7);
  EXPECT_LT((a.col(1) - Eigen::Vector3d(-0.017928, 0.999269, -0.033759))
                .cwiseAbs()
                .maxCoeff(),
            5e-7);
  EXPECT_EQ(truth.sphere_radius, 25.0);
  EXPECT_EQ(truth.tip_radius, 5.0);
  EXPECT_EQ(truth.sphere_center, Eigen::Vector3d::Zero());
  EXPECT_EQ(truth.NumOrientations(), 1);
}

TEST(PaperTest, PlanAndErrors) {
  const ScanPlan plan = PaperPlan();
  EXPECT_EQ(plan.NumCircles(), 3);
  EXPECT_EQ(plan.points_per_circle, 128);
  EXPECT_EQ(plan.depths_mm, std::vector<double>{0.05});
  EXPECT_EQ(plan.friction_ratio, 0.0);

  const ErrorModel e1 = PaperErrors(1, true, 3);
  EXPECT_EQ(e1.seed, 3u);
  EXPECT_EQ(e1.scale_noise_mm + e1.probe_noise_mm + e1.form_error_mm +
                e1.path_sigma_mm + e1.touch_sigma_mm,
            0.0);
  const ErrorModel p4 = PaperErrors(4, false, 3);
  EXPECT_EQ(p4.path_sigma_mm, 2 * kUm);
  EXPECT_EQ(p4.touch_sigma_mm, 2 * kUm);
  EXPECT_EQ(p4.form_error_mm, 2 * kUm);
  EXPECT_EQ(p4.scale_noise_mm + p4.probe_noise_mm, 0.0);
  const ErrorModel n3 = PaperErrors(3, true, 3);
  EXPECT_EQ(n3.scale_noise_mm, 2 * kUm);
  EXPECT_EQ(n3.probe_noise_mm, 2 * kUm);
  EXPECT_EQ(n3.form_error_mm + n3.path_sigma_mm + n3.touch_sigma_mm, 0.0);
  const ErrorModel n2 = PaperErrors(2, true, 3);
  EXPECT_EQ(n2.scale_noise_mm, 2 * kUm);
  EXPECT_EQ(n2.probe_noise_mm, 0.0);
}

}  // namespace
}  // namespace probecal::sim
