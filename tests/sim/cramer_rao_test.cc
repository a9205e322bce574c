// The Cramer-Rao bound (docs/physics.md P2) checked against figures derived
// independently of the code: docs/physics.md P2's numbers for the paper's set-up
// and for two depths with tangential deflection, closed forms of the bound
// for those plans, and its scaling in sigma, N and the tangential deflection.
// Also the identifiability claims of docs/physics.md P1 as properties of J, and
// the design study built on the bound (simulation/design_study.h).
//
// The noise: the paper's errors (docs/method.md M8) read as measurement noise
// (docs/physics.md P3 reading 2) are 2 um per machine axis on the scale reading s
// and 2 um per probe axis on the deflection reading p. The residual
// e = |s + A p - c| - (R + r) moves by n . (ds + A dp) to first order; with A
// a rotation, A dp is isotropic 2 um, so the residual noise along the normal
// is sigma = sqrt(2^2 + 2^2) um = 2.83 um at every point (the tangential
// components enter at second order, |dt|^2 / (2 (R + r)) = 0.3 nm).
//
// Closed forms (derived here, not taken from the code). At the truth the tip
// centre is x = c + (R + r) n, so de/dc = -n, de/dr = -1 and, for a rotation
// w of the frame in machine coordinates (A -> (I + [w]x) A), de/dw =
// n . (w x D) with D = A p the deflection. With D = d (n - f t) (simulate.h)
// the radial part drops out (docs/physics.md P1) and, on a great circle about the
// unit axis a (t = a x n, so t x n = -a), de/dw = d f a: a constant along the
// circle. Over a full circle of equally spaced points sum n = 0, so the
// centre decouples from the rotation and the tip radius, and
//   J^T J / M = [ f^2 S2 I3      -f S1 1 ]      M points per circle and depth
//               [ -f S1 1^T      3 K     ]      S1 = sum_k d_k, S2 = sum d_k^2
// over (w, r) for K depths d_k. With f = 0 the rotation columns vanish: rank
// deficient (the paper's plan), and Var r = sigma^2 / N, N = 3 K M.
//
// Tolerances: the closed forms are exact at first order, so the code's bound
// must match them to the rounding of its eigen-decomposition of J^T J
// (condition numbers below 1e4 here: ~1e-12 relative); kClosedFormRelTol =
// 1e-8 leaves a wide margin and still catches any factor or sign error.
// docs/physics.md quotes its figures to one or two significant digits: they are
// checked to that rounding (kQuotedFigureRelTol).
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "probecal/calibration/calibration.h"
#include "probecal/core/probe_model.h"
#include "probecal/simulation/design_study.h"
#include "probecal/simulation/simulate.h"
#include "support/sim_support.h"

namespace probecal {
namespace {

using test::SimulateOrDie;

constexpr double kClosedFormRelTol = 1e-8;
// A figure quoted as "about 0.14" or "about 5e-3" is checked to within 10%
// (5.28e-3 rounds to 5e-3 at one digit; 0.144 to 0.14 at two).
constexpr double kQuotedFigureRelTol = 0.1;
// Scaling in sigma is exact: sd = sigma sqrt(diag(J^T J)^-1) multiplies by
// the factor up to rounding of one multiplication and one square root.
constexpr double kScalingRelTol = 1e-12;

// The paper's noise along the normal: 2 um scale + 2 um probe per axis.
const double kPaperSigma = std::sqrt(2.0) * 0.002;  // mm

CalibrationUncertainty Bound(const sim::ScanPlan& plan, core::ModelType model,
                             double sigma,
                             const sim::Truth& truth = sim::PaperTruth()) {
  const Dataset data = SimulateOrDie(truth, plan);
  CalibrationOptions options;
  options.model = model;
  options.sphere_radius = truth.sphere_radius;
  CalibrationUncertainty bound;
  const Status status = CramerRaoBound(
      data, options, sim::ParametersAtTruth(truth, model), sigma, &bound);
  EXPECT_TRUE(status.ok()) << status.message();
  return bound;
}

bool Flagged(const CalibrationUncertainty& bound, const std::string& prefix) {
  for (const Undetermined& u : bound.undetermined) {
    if (u.quantity.rfind(prefix, 0) == 0) return true;
  }
  return false;
}

int CountFlagged(const CalibrationUncertainty& bound,
                 const std::string& prefix) {
  int count = 0;
  for (const Undetermined& u : bound.undetermined) {
    count += u.quantity.rfind(prefix, 0) == 0 ? 1 : 0;
  }
  return count;
}

sim::ScanPlan TwoDepthsWithFriction(int points_per_circle = 128,
                                    double friction = 0.2) {
  sim::ScanPlan plan = sim::PaperPlan();
  plan.points_per_circle = points_per_circle;
  plan.depths_mm = {0.05, 0.3};
  plan.friction_ratio = friction;
  return plan;
}

// The closed form above: the inverse of J^T J over (w, r) for three great
// circles of M points at each depth, friction ratio f, times sigma^2.
Eigen::Matrix4d RotationTipCovariance(const std::vector<double>& depths,
                                      double friction, int points_per_circle,
                                      double sigma) {
  double s1 = 0.0, s2 = 0.0;
  for (double d : depths) {
    s1 += d;
    s2 += d * d;
  }
  Eigen::Matrix4d fisher = Eigen::Matrix4d::Zero();
  fisher.topLeftCorner<3, 3>() =
      friction * friction * s2 * Eigen::Matrix3d::Identity();
  fisher.block<3, 1>(0, 3).setConstant(-friction * s1);
  fisher.block<1, 3>(3, 0).setConstant(-friction * s1);
  fisher(3, 3) = 3.0 * static_cast<double>(depths.size());
  fisher *= points_per_circle / (sigma * sigma);
  return fisher.inverse();
}

// sd of unit-axis component (i, j) for a rotation covariance: axis e_j moves
// by w x e_j, component i by w . (e_j x u_i).
Eigen::Matrix3d UnitAxesSd(const Eigen::Matrix3d& axes,
                           const Eigen::Matrix3d& rotation_covariance) {
  Eigen::Matrix3d sd;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      const Eigen::Vector3d v = axes.col(j).cross(Eigen::Vector3d::Unit(i));
      sd(i, j) = std::sqrt(v.dot(rotation_covariance * v));
    }
  }
  return sd;
}

TEST(CramerRao, PaperSetUpLeavesTheFrameUndetermined) {
  // docs/physics.md P2: frame undetermined, tip radius bound about 0.14 um.
  const sim::ScanPlan plan = sim::PaperPlan();
  for (core::ModelType model :
       {core::ModelType::kRigid, core::ModelType::kPaper5,
        core::ModelType::kLinear}) {
    const CalibrationUncertainty bound = Bound(plan, model, kPaperSigma);
    std::printf(
        "paper set-up %-6s: rank %d of %d, condition %.3g, tip radius sd "
        "%.4f um, largest unit-axis sd %.3g, %zu quantities flagged\n",
        core::ModelName(model), bound.rank, bound.num_unknowns,
        bound.condition_number, bound.frame().tip_radius_sd * 1e3,
        bound.frame().unit_axes_sd.maxCoeff(), bound.undetermined.size());
    EXPECT_LT(bound.rank, bound.num_unknowns) << core::ModelName(model);
    EXPECT_FALSE(bound.determined) << core::ModelName(model);
    // The rotation is invisible to radial deflection: at least the two
    // off-axis components of every unit axis are flagged.
    EXPECT_GE(CountFlagged(bound, "axes."), 6) << core::ModelName(model);
  }
  // The rigid model: the rotation columns of J are zero, the centre is
  // orthogonal to the constant tip-radius column, so Var r = sigma^2 / N.
  const CalibrationUncertainty rigid =
      Bound(plan, core::ModelType::kRigid, kPaperSigma);
  EXPECT_EQ(rigid.rank, rigid.num_unknowns - 3);
  EXPECT_EQ(CountFlagged(rigid, "axes."), 9);
  EXPECT_FALSE(Flagged(rigid, "tip_radius"));
  const double closed_form = kPaperSigma / std::sqrt(384.0);  // 0.1443 um
  EXPECT_NEAR(rigid.frame().tip_radius_sd, closed_form,
              kClosedFormRelTol * closed_form);
  EXPECT_NEAR(rigid.frame().tip_radius_sd, 0.14e-3,
              kQuotedFigureRelTol * 0.14e-3);
  // The linear model's isotropic gain moves every residual by (g - 1) d at
  // one depth, exactly as the tip radius does (docs/physics.md P1).
  EXPECT_TRUE(Flagged(Bound(plan, core::ModelType::kLinear, kPaperSigma),
                      "tip_radius"));
}

TEST(CramerRao, TwoDepthsAndFrictionDetermineTheRotation) {
  // docs/physics.md P2: two depths (0.05, 0.3 mm) and a 20% tangential
  // deflection bring the rigid-rotation bound to about 5e-3 rad.
  const sim::Truth truth = sim::PaperTruth();
  const CalibrationUncertainty bound =
      Bound(TwoDepthsWithFriction(), core::ModelType::kRigid, kPaperSigma);
  EXPECT_EQ(bound.rank, bound.num_unknowns);
  const Eigen::Matrix4d closed_form =
      RotationTipCovariance({0.05, 0.3}, 0.2, 128, kPaperSigma);
  const Eigen::Matrix3d cov = closed_form.topLeftCorner<3, 3>();
  Eigen::Matrix3d axes;
  ASSERT_EQ(core::UnitAxes<double>(truth.machine_from_probe, &axes),
            core::CoreStatus::kOk);
  const Eigen::Matrix3d expected = UnitAxesSd(axes, cov);
  std::printf("rotation sd (closed form) %.4e rad per machine axis\n",
              std::sqrt(cov(0, 0)));
  for (int i = 0; i < 3; ++i) {
    std::printf(
        "unit axes sd row %d: bound %.4e %.4e %.4e | closed form "
        "%.4e %.4e %.4e\n",
        i, bound.frame().unit_axes_sd(i, 0), bound.frame().unit_axes_sd(i, 1),
        bound.frame().unit_axes_sd(i, 2), expected(i, 0), expected(i, 1),
        expected(i, 2));
    for (int j = 0; j < 3; ++j) {
      EXPECT_NEAR(bound.frame().unit_axes_sd(i, j), expected(i, j),
                  kClosedFormRelTol * expected.maxCoeff())
          << i << "," << j;
    }
  }
  // The off-axis components of the (near machine-aligned) unit axes are the
  // rotation angles about the machine axes: 5.3e-3 rad.
  EXPECT_NEAR(std::sqrt(cov(0, 0)), 5e-3, kQuotedFigureRelTol * 5e-3);
  EXPECT_NEAR(bound.frame().unit_axes_sd.maxCoeff(), 5e-3,
              kQuotedFigureRelTol * 5e-3);
  // The tip radius from the same closed form (the (r, r) entry).
  const double tip_sd = std::sqrt(closed_form(3, 3));
  EXPECT_NEAR(bound.frame().tip_radius_sd, tip_sd, kClosedFormRelTol * tip_sd);
  // With the default 1 um threshold the frame is still flagged: 5e-3 rad at
  // 0.3 mm is 1.6 um on a point. Observable, but not to 1 um.
  EXPECT_TRUE(Flagged(bound, "axes."));
}

TEST(CramerRao, TipRadiusBoundScalesAsSigmaOverSqrtN) {
  // A pure sphere-radius problem (radial deflection, rigid frame: the frame
  // drops out, the centre decouples): sd r = sigma / sqrt(N) exactly.
  for (int points : {32, 128, 512}) {
    sim::ScanPlan plan = sim::PaperPlan();
    plan.points_per_circle = points;
    const CalibrationUncertainty bound =
        Bound(plan, core::ModelType::kRigid, kPaperSigma);
    const double n = 3.0 * points;
    EXPECT_NEAR(bound.frame().tip_radius_sd * std::sqrt(n) / kPaperSigma, 1.0,
                kClosedFormRelTol)
        << points;
    // The centre: each great circle of M points adds (M / 2) to the two
    // machine axes in its plane, so sum n n^T = M I = (N / 3) I and
    // sd c_j = sigma / sqrt(N / 3).
    for (int j = 0; j < 3; ++j) {
      EXPECT_NEAR(bound.sphere_center_sd(j) * std::sqrt(n / 3.0) / kPaperSigma,
                  1.0, kClosedFormRelTol)
          << points << " centre " << j;
    }
  }
}

TEST(CramerRao, BoundScalesLinearlyInSigma) {
  for (core::ModelType model :
       {core::ModelType::kRigid, core::ModelType::kLinear}) {
    sim::ScanPlan plan = TwoDepthsWithFriction(32);
    plan.latitude_elevations_deg = {30.0, 60.0};
    const CalibrationUncertainty one = Bound(plan, model, kPaperSigma);
    const CalibrationUncertainty three = Bound(plan, model, 3.0 * kPaperSigma);
    EXPECT_EQ(one.rank, three.rank);
    auto expect_scaled = [&](double a, double b, const char* what) {
      EXPECT_NEAR(b, 3.0 * a, kScalingRelTol * 3.0 * a)
          << core::ModelName(model) << " " << what;
    };
    expect_scaled(one.frame().tip_radius_sd, three.frame().tip_radius_sd,
                  "tip radius");
    for (int i = 0; i < 3; ++i) {
      expect_scaled(one.sphere_center_sd(i), three.sphere_center_sd(i),
                    "centre");
      for (int j = 0; j < 3; ++j) {
        expect_scaled(one.frame().matrix_sd(i, j),
                      three.frame().matrix_sd(i, j), "matrix");
        expect_scaled(one.frame().unit_axes_sd(i, j),
                      three.frame().unit_axes_sd(i, j), "unit axes");
      }
    }
  }
}

TEST(CramerRao, RotationBoundScalesAsSigmaOverTangentialDeflectionSqrtN) {
  // docs/physics.md P2: sd w ~ sigma / (d_tangential sqrt(N)). Exact for the
  // closed form above: J^T J scales as f^2 d^2 M in the rotation block and
  // the Schur complement keeps that factor.
  const double reference = [] {
    const CalibrationUncertainty b = Bound(
        TwoDepthsWithFriction(32, 0.1), core::ModelType::kRigid, kPaperSigma);
    return b.frame().unit_axes_sd.maxCoeff() * 0.1 * std::sqrt(32.0) /
           kPaperSigma;
  }();
  for (double friction : {0.1, 0.2, 0.4}) {
    for (int points : {32, 128}) {
      for (double depth_scale : {1.0, 2.0}) {
        sim::ScanPlan plan = TwoDepthsWithFriction(points, friction);
        for (double& d : plan.depths_mm) d *= depth_scale;
        const CalibrationUncertainty b =
            Bound(plan, core::ModelType::kRigid, kPaperSigma);
        const double normalised = b.frame().unit_axes_sd.maxCoeff() * friction *
                                  depth_scale * std::sqrt(points) / kPaperSigma;
        EXPECT_NEAR(normalised, reference, kClosedFormRelTol * reference)
            << "friction " << friction << ", " << points << " points, depths x"
            << depth_scale;
      }
    }
  }
}

TEST(CramerRao, GreatCirclesCannotFixAGeneralMatrix) {
  // docs/physics.md P1: three great circles, even with two depths and friction,
  // leave one direction of the linear model unobservable; latitude circles
  // remove it. The rigid model has no such direction.
  sim::ScanPlan plan = TwoDepthsWithFriction(64);
  const CalibrationUncertainty linear =
      Bound(plan, core::ModelType::kLinear, kPaperSigma);
  EXPECT_EQ(linear.rank, linear.num_unknowns - 1);
  EXPECT_TRUE(Flagged(linear, "matrix["));
  const CalibrationUncertainty rigid =
      Bound(plan, core::ModelType::kRigid, kPaperSigma);
  EXPECT_EQ(rigid.rank, rigid.num_unknowns);
  plan.latitude_elevations_deg = {30.0, 60.0};
  const CalibrationUncertainty with_latitudes =
      Bound(plan, core::ModelType::kLinear, kPaperSigma);
  EXPECT_EQ(with_latitudes.rank, with_latitudes.num_unknowns);
}

TEST(CramerRao, RejectsBadInput) {
  const sim::Truth truth = sim::PaperTruth();
  const Dataset data = SimulateOrDie(truth, sim::PaperPlan());
  CalibrationOptions options;
  options.model = core::ModelType::kRigid;
  options.sphere_radius = truth.sphere_radius;
  CalibrationUncertainty bound;
  EXPECT_EQ(
      CramerRaoBound(data, options,
                     sim::ParametersAtTruth(truth, options.model), 0.0, &bound)
          .code(),
      StatusCode::kInvalidArgument);
  CalibrationParameters sheared = sim::ParametersAtTruth(truth, options.model);
  sheared.frame().machine_from_probe(0, 1) += 0.1;  // not a rotation
  EXPECT_EQ(CramerRaoBound(data, options, sheared, kPaperSigma, &bound).code(),
            StatusCode::kInvalidArgument);
}

// --- The design study (simulation/design_study.h) --------------------------

TEST(DesignStudy, NoiseAlongNormalIsThePaperFigure) {
  EXPECT_NEAR(sim::NoiseAlongNormal(0.002, 0.002), kPaperSigma, 1e-15);
  EXPECT_DOUBLE_EQ(sim::NoiseAlongNormal(0.003, 0.004), 0.005);
}

TEST(DesignStudy, ClassifiesThePlans) {
  const sim::Truth truth = sim::PaperTruth();
  sim::DesignBound paper;
  ASSERT_TRUE(sim::EvaluateDesign(truth, sim::PaperPlan(),
                                  core::ModelType::kRigid, kPaperSigma, 1e-3,
                                  &paper)
                  .ok());
  EXPECT_EQ(paper.num_points, 384u);
  EXPECT_EQ(paper.frame, sim::Determination::kRankDeficient);
  EXPECT_EQ(paper.tip_radius, sim::Determination::kDetermined);
  EXPECT_NEAR(paper.tip_radius_sd, kPaperSigma / std::sqrt(384.0),
              kClosedFormRelTol * paper.tip_radius_sd);

  sim::DesignBound two_depths;
  ASSERT_TRUE(sim::EvaluateDesign(truth, TwoDepthsWithFriction(),
                                  core::ModelType::kRigid, kPaperSigma, 1e-3,
                                  &two_depths)
                  .ok());
  EXPECT_EQ(two_depths.frame, sim::Determination::kAboveThreshold);
  const CalibrationUncertainty direct =
      Bound(TwoDepthsWithFriction(), core::ModelType::kRigid, kPaperSigma);
  EXPECT_DOUBLE_EQ(two_depths.unit_axes_sd,
                   direct.frame().unit_axes_sd.maxCoeff());
  EXPECT_DOUBLE_EQ(two_depths.axis_angle_sd,
                   direct.frame().unit_axes_sd.colwise().norm().maxCoeff());
  // A 10 um threshold accepts it.
  ASSERT_TRUE(sim::EvaluateDesign(truth, TwoDepthsWithFriction(),
                                  core::ModelType::kRigid, kPaperSigma, 1e-2,
                                  &two_depths)
                  .ok());
  EXPECT_EQ(two_depths.frame, sim::Determination::kDetermined);
}

TEST(DesignStudy, SweepTable) {
  sim::DesignSweep sweep;
  sweep.points_per_circle = {32};
  sweep.friction_ratios = {0.0, 0.2};
  std::vector<sim::DesignBound> bounds;
  ASSERT_TRUE(sim::RunDesignSweep(sim::PaperTruth(), sweep, &bounds).ok());
  ASSERT_EQ(bounds.size(), 2u * 2u * 2u);
  // Order: depth set, latitudes, friction (innermost before points).
  EXPECT_EQ(bounds[0].plan.depths_mm.size(), 1u);
  EXPECT_TRUE(bounds[0].plan.latitude_elevations_deg.empty());
  EXPECT_EQ(bounds[1].plan.friction_ratio, 0.2);
  EXPECT_EQ(bounds[2].plan.latitude_elevations_deg.size(), 2u);
  EXPECT_EQ(bounds[4].plan.depths_mm.size(), 2u);
  // One depth, no friction: rank deficient; two depths with friction: not.
  EXPECT_EQ(bounds[0].frame, sim::Determination::kRankDeficient);
  EXPECT_NE(bounds[5].frame, sim::Determination::kRankDeficient);
  const std::string table = sim::FormatDesignTable(bounds);
  std::printf("%s", table.c_str());
  EXPECT_NE(table.find("| depths (mm) |"), std::string::npos);
  EXPECT_NE(table.find("undetermined"), std::string::npos);
  EXPECT_NE(table.find("| 0.05, 0.3 | 30, 60 | 0.2 | 320 |"),
            std::string::npos);

  sweep.depth_sets = {{}};
  std::string error;
  EXPECT_FALSE(sweep.IsValid(&error));
  EXPECT_EQ(sim::RunDesignSweep(sim::PaperTruth(), sweep, &bounds).code(),
            StatusCode::kInvalidArgument);
}

TEST(DesignStudy, ParsesNumberLists) {
  std::vector<double> values;
  ASSERT_TRUE(sim::ParseNumberList("0.05, 0.3", &values));
  ASSERT_EQ(values.size(), 2u);
  EXPECT_EQ(values[1], 0.3);
  ASSERT_TRUE(sim::ParseNumberList("none", &values));
  EXPECT_TRUE(values.empty());
  EXPECT_FALSE(sim::ParseNumberList("0.05,", &values));
  EXPECT_FALSE(sim::ParseNumberList("0.05;0.3", &values));
  EXPECT_FALSE(sim::ParseNumberList("nan", &values));
}

}  // namespace
}  // namespace probecal
