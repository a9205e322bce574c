// The calibration engine through Calibrate (docs/method.md M1-M4,
// docs/physics.md P1-P4): noise-free recovery over seeded random truths,
// noisy recovery against the reported standard deviations, identifiability
// flags, robust loss and outliers, and every bad input rejected before
// solving. Each mechanism's own tests are in its unit's file (problem,
// stopping_rules, ceres_solve, normal_matrix, covariance, calibrate_once).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "probecal/calibration/calibration.h"
#include "probecal/core/probe_model.h"
#include "probecal/simulation/simulate.h"
#include "support/sim_support.h"

namespace probecal {
namespace {

using test::ObservablePlanWithStem;
using test::SimulateOrDie;

// Exact data: residuals are computed to ~2 eps |x| ~ 2e-13 mm (coordinates up
// to ~500 mm); a parameter is then known to that times the condition number
// (10-1000 for these plans) over its effect on a point (0.05-0.3 mm for frame
// entries, 1 for lengths). 1e-9 holds with a factor >10 to spare.
constexpr double kExactMatrixTol = 1e-9;  // matrix entries, unit axes
constexpr double kExactLengthTol = 1e-9;  // mm: tip radius, centre, offsets
// Noisy data: an estimate differs from the truth by its sd times a normal
// draw; 5 sd fails by chance with p ~ 6e-7 per quantity.
constexpr double kSdMultiple = 5.0;

Eigen::Matrix3d RandomRotation(std::mt19937_64& rng) {
  std::normal_distribution<double> normal;
  double q[4] = {normal(rng), normal(rng), normal(rng), normal(rng)};
  Eigen::Matrix3d r;
  EXPECT_EQ(core::RigidModel::MatrixFromParameters(q, &r),
            core::CoreStatus::kOk);
  return r;
}

double MaxAbs(const Eigen::MatrixXd& m) { return m.cwiseAbs().maxCoeff(); }

struct RecoveryCase {
  core::ModelType model;
  int orientations;
};

class NoiseFreeRecovery : public ::testing::TestWithParam<RecoveryCase> {};

TEST_P(NoiseFreeRecovery, RandomTruths) {
  const RecoveryCase c = GetParam();
  std::mt19937_64 rng(1000 + static_cast<int>(c.model) * 10 + c.orientations);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 6; ++trial) {
    sim::Truth truth;
    truth.sphere_radius = 5.0 + 45.0 * (0.5 + 0.5 * u(rng));  // 5..50 mm
    truth.tip_radius = 0.5 + 4.5 * (0.5 + 0.5 * u(rng));
    truth.sphere_center =
        Eigen::Vector3d(400 * u(rng), 400 * u(rng), -300 + 200 * u(rng));
    Eigen::Matrix3d a = RandomRotation(rng);
    if (c.model == core::ModelType::kLinear) {
      // Gains within 5% and cross-talk within 1%.
      Eigen::Matrix3d g = Eigen::Matrix3d::Identity();
      for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) g(i, j) += (i == j ? 0.05 : 0.01) * u(rng);
      }
      a = a * g;
    }
    truth.machine_from_probe = a;
    truth.offset_in_machine.assign(1, Eigen::Vector3d::Zero());
    for (int k = 1; k < c.orientations; ++k) {
      truth.offset_in_machine.push_back(
          Eigen::Vector3d(20 * u(rng), 20 * u(rng), 50 * u(rng)));
    }
    sim::ErrorModel errors;
    errors.seed = 77 + trial;
    errors.path_sigma_mm = 0.002;  // positioning error: data stay exact
    errors.touch_sigma_mm = 0.002;
    const Dataset data = SimulateOrDie(truth, ObservablePlanWithStem(), errors);

    CalibrationOptions options;
    options.model = c.model;
    options.sphere_radius = truth.sphere_radius;
    CalibrationResult result;
    const Status status = Calibrate(data, options, &result);
    ASSERT_TRUE(status.ok()) << status.message();
    SCOPED_TRACE("trial " + std::to_string(trial) + ", start " +
                 StartKindName(result.summary.start));
    EXPECT_LE(MaxAbs(result.parameters.frame().machine_from_probe - a),
              kExactMatrixTol);
    EXPECT_NEAR(result.parameters.frame().tip_radius, truth.tip_radius,
                kExactLengthTol);
    EXPECT_LE(MaxAbs(result.parameters.sphere_center - truth.sphere_center),
              kExactLengthTol);
    for (int k = 1; k < c.orientations; ++k) {
      EXPECT_LE(
          MaxAbs(result.parameters.offsets[k] - truth.offset_in_machine[k]),
          kExactLengthTol);
    }
    EXPECT_LT(result.residuals.rms, 1e-12);
    EXPECT_TRUE(result.uncertainty.determined);
    EXPECT_EQ(result.uncertainty.rank, result.uncertainty.num_unknowns);
    EXPECT_TRUE(result.outliers.empty());
  }
}

INSTANTIATE_TEST_SUITE_P(
    Models, NoiseFreeRecovery,
    ::testing::Values(RecoveryCase{core::ModelType::kRigid, 1},
                      RecoveryCase{core::ModelType::kRigid, 3},
                      RecoveryCase{core::ModelType::kLinear, 1},
                      RecoveryCase{core::ModelType::kLinear, 3}),
    [](const ::testing::TestParamInfo<RecoveryCase>& info) {
      return std::string(core::ModelName(info.param.model)) + "_" +
             std::to_string(info.param.orientations) + "orientations";
    });

// Exact data of a probe whose frame, tip radius and offset differ per
// orientation: orientation k simulated alone on the sphere c - offset_k
// (so that s + A_k p + offset_k lies on the sphere about c), the datasets
// concatenated with their orientation ids.
struct PerOrientationTruth {
  Eigen::Vector3d center = Eigen::Vector3d(250, -120, -380);
  double sphere_radius = 25.0;
  std::vector<Eigen::Matrix3d> frames;
  std::vector<double> tip_radii;
  std::vector<Eigen::Vector3d> offsets;
};

Dataset SimulatePerOrientation(const PerOrientationTruth& truth,
                               const sim::ScanPlan& plan,
                               const sim::ErrorModel& errors = {}) {
  Dataset all;
  for (std::size_t k = 0; k < truth.frames.size(); ++k) {
    sim::Truth one;
    one.sphere_radius = truth.sphere_radius;
    one.sphere_center = truth.center - truth.offsets[k];
    one.machine_from_probe = truth.frames[k];
    one.tip_radius = truth.tip_radii[k];
    sim::ErrorModel e = errors;
    e.seed += k;
    const Dataset part = SimulateOrDie(one, plan, e);
    for (std::size_t i = 0; i < part.size(); ++i) {
      all.scale_in_machine.push_back(part.scale_in_machine[i]);
      all.deflection_in_probe.push_back(part.deflection_in_probe[i]);
      all.group.push_back(part.group[i] + static_cast<int>(100 * k));
      all.orientation.push_back(static_cast<int>(k));
    }
  }
  return all;
}

Eigen::Matrix3d RotationAboutZ(double degrees) {
  const double t = degrees * 3.14159265358979323846 / 180.0;
  Eigen::Matrix3d r;
  r << std::cos(t), -std::sin(t), 0, std::sin(t), std::cos(t), 0, 0, 0, 1;
  return r;
}

// A head at three angles: the probe frame turned 30 and 90 degrees, one
// stylus (tip radius 2 mm); orientation 0's frame has gains.
PerOrientationTruth RotatingHead() {
  PerOrientationTruth truth;
  Eigen::Matrix3d gains = Eigen::Matrix3d::Identity();
  gains(0, 0) = 1.02;
  gains(1, 1) = 0.985;
  gains(0, 1) = 0.004;
  const Eigen::Matrix3d a0 = sim::PaperTruth().machine_from_probe * gains;
  truth.frames = {a0, RotationAboutZ(30) * a0, RotationAboutZ(90) * a0};
  truth.tip_radii = {2.0, 2.0, 2.0};
  truth.offsets = {Eigen::Vector3d::Zero(), Eigen::Vector3d(12, -4, 20),
                   Eigen::Vector3d(-8, 15, 35)};
  return truth;
}

void ExpectRecovered(const PerOrientationTruth& truth,
                     const CalibrationResult& result) {
  const CalibrationParameters& p = result.parameters;
  ASSERT_EQ(p.frames.size(), truth.frames.size());
  for (std::size_t k = 0; k < truth.frames.size(); ++k) {
    SCOPED_TRACE("orientation " + std::to_string(k));
    EXPECT_LE(MaxAbs(p.frames[k].machine_from_probe - truth.frames[k]),
              kExactMatrixTol);
    EXPECT_NEAR(p.frames[k].tip_radius, truth.tip_radii[k], kExactLengthTol);
    EXPECT_LE(MaxAbs(p.offsets[k] - truth.offsets[k]), kExactLengthTol);
  }
  EXPECT_LE(MaxAbs(p.sphere_center - truth.center), kExactLengthTol);
  EXPECT_LT(result.residuals.rms, 1e-12);
}

// Calibrate with the orientation model and model, failing the test on an
// error.
CalibrationResult CalibrateWith(
    const Dataset& data, double sphere_radius, OrientationModel orientations,
    ProgressiveOrder progressive = ProgressiveOrder::kNone,
    core::ModelType model = core::ModelType::kLinear) {
  CalibrationOptions options;
  options.model = model;
  options.sphere_radius = sphere_radius;
  options.orientations = orientations;
  options.progressive = progressive;
  CalibrationResult result;
  const Status status = Calibrate(data, options, &result);
  EXPECT_TRUE(status.ok()) << status.message();
  return result;
}

TEST(CalibrateOrientations, AFramePerHeadAngleRecoversEachFrame) {
  const PerOrientationTruth truth = RotatingHead();
  sim::ErrorModel errors;
  errors.path_sigma_mm = 0.002;  // positioning error: data stay exact
  const Dataset data =
      SimulatePerOrientation(truth, ObservablePlanWithStem(), errors);
  const CalibrationResult result =
      CalibrateWith(data, truth.sphere_radius, OrientationModel::kFrame);
  ExpectRecovered(truth, result);
  EXPECT_EQ(result.parameters.orientation_model, OrientationModel::kFrame);
  // Three frames of 9, the center, one radius, two offsets.
  EXPECT_EQ(result.uncertainty.num_unknowns, 27 + 3 + 1 + 6);
  EXPECT_EQ(result.uncertainty.rank, result.uncertainty.num_unknowns);
  EXPECT_TRUE(result.uncertainty.determined);
  ASSERT_EQ(result.uncertainty.frames.size(), 3u);
  // One shared radius: every frame reports its sd.
  EXPECT_GT(result.uncertainty.frames[2].tip_radius_sd, 0.0);
  EXPECT_EQ(result.uncertainty.frames[2].tip_radius_sd,
            result.uncertainty.frames[0].tip_radius_sd);
}

TEST(CalibrateOrientations, ProgressiveStagesSeedEveryFrame) {
  // Each stage starts from the previous stage's whole solution (every
  // frame, radius and offset) and the last reaches the direct solve's.
  const PerOrientationTruth truth = RotatingHead();
  const Dataset data = SimulatePerOrientation(truth, ObservablePlanWithStem());
  const CalibrationResult result =
      CalibrateWith(data, truth.sphere_radius, OrientationModel::kFrame,
                    ProgressiveOrder::kSpread);
  EXPECT_GE(result.summary.stages.size(), 2u);
  ExpectRecovered(truth, result);
}

TEST(CalibrateOrientations, OneSharedFrameDoesNotFitARotatingHead) {
  // The same data with one frame: the 30 and 90 degree turns cannot be
  // absorbed by offsets, the residuals are far above the data's (exact)
  // level and the adequacy checks say so.
  const PerOrientationTruth truth = RotatingHead();
  const Dataset data = SimulatePerOrientation(truth, ObservablePlanWithStem());
  const CalibrationResult result =
      CalibrateWith(data, truth.sphere_radius, OrientationModel::kOffset);
  EXPECT_GT(result.residuals.rms, 1e-3);
  EXPECT_FALSE(result.adequacy.adequate);
}

TEST(CalibrateOrientations, ATipPerOrientationForAStarStylus) {
  // Five tips of 1 to 3 mm balls, each with its own frame (bending) and
  // offset.
  PerOrientationTruth truth;
  const Eigen::Matrix3d a0 = sim::PaperTruth().machine_from_probe;
  for (int k = 0; k < 5; ++k) {
    Eigen::Matrix3d bend = Eigen::Matrix3d::Identity();
    bend(0, 0) += 0.01 * k;
    bend(2, 1) = 0.003 * k;
    truth.frames.push_back(RotationAboutZ(72.0 * k) * a0 * bend);
    truth.tip_radii.push_back(0.5 + 0.25 * k);
    truth.offsets.push_back(
        k == 0 ? Eigen::Vector3d::Zero()
               : Eigen::Vector3d(20 * std::cos(1.2 * k), 20 * std::sin(1.2 * k),
                                 -5.0 * k));
  }
  const Dataset data = SimulatePerOrientation(truth, ObservablePlanWithStem());
  const CalibrationResult result =
      CalibrateWith(data, truth.sphere_radius, OrientationModel::kTip);
  ExpectRecovered(truth, result);
  EXPECT_EQ(result.uncertainty.num_unknowns, 45 + 3 + 5 + 12);
  EXPECT_TRUE(result.uncertainty.determined);
  // The Cramer-Rao bound of the same problem has the same unknowns.
  CalibrationOptions options;
  options.sphere_radius = truth.sphere_radius;
  options.orientations = OrientationModel::kTip;
  CalibrationUncertainty bound;
  ASSERT_TRUE(
      CramerRaoBound(data, options, result.parameters, 1e-4, &bound).ok());
  EXPECT_EQ(bound.num_unknowns, result.uncertainty.num_unknowns);
  EXPECT_GT(bound.frames[4].tip_radius_sd, 0.0);
}

// Q of a probe 2.5 um off linear at 0.5 mm along its axes, with cross terms.
Eigen::Matrix<double, 3, 6> NonLinearity() {
  Eigen::Matrix<double, 3, 6> q;
  q << 0.01, -0.004, 0.002, 0.003, 0.0, -0.002,  //
      -0.003, 0.01, 0.001, 0.0, 0.002, 0.003,    //
      0.002, 0.001, -0.01, -0.002, 0.003, 0.0;
  return q;
}

// The simulator's linear data with each scale reading moved by -Q m(p): the
// same tip centers from a non-linear probe.
Dataset WithNonLinearity(Dataset data, const Eigen::Matrix<double, 3, 6>& q) {
  for (std::size_t i = 0; i < data.size(); ++i) {
    data.scale_in_machine[i] -=
        q * core::QuadraticTermsOf<double>(data.deflection_in_probe[i]);
  }
  return data;
}

TEST(CalibrateQuadratic, RecoversQFromThreeDepths) {
  sim::Truth truth = test::TwoOrientationTruth();
  sim::ScanPlan plan = ObservablePlanWithStem();
  plan.depths_mm = {0.1, 0.3, 0.5};
  const Dataset data =
      WithNonLinearity(SimulateOrDie(truth, plan), NonLinearity());
  CalibrationOptions options;
  options.model = core::ModelType::kQuadratic;
  options.sphere_radius = truth.sphere_radius;
  CalibrationResult result;
  const Status status = Calibrate(data, options, &result);
  ASSERT_TRUE(status.ok()) << status.message();
  const ProbeFrame& frame = result.parameters.frame();
  EXPECT_LE(MaxAbs(frame.machine_from_probe - truth.machine_from_probe),
            kExactMatrixTol);
  // A unit of Q moves a point by |p|^2 <= 0.25 mm^2: 4x the matrix' bound.
  EXPECT_LE(MaxAbs(frame.quadratic - NonLinearity()), 4 * kExactMatrixTol);
  EXPECT_NEAR(frame.tip_radius, truth.tip_radius, kExactLengthTol);
  EXPECT_LT(result.residuals.rms, 1e-12);
  EXPECT_EQ(result.uncertainty.num_unknowns, 27 + 4 + 3);
  EXPECT_TRUE(result.uncertainty.determined);
  EXPECT_GT(result.uncertainty.frame().quadratic_sd.minCoeff(), 0.0);
}

TEST(CalibrateQuadratic, ALinearFitOfANonLinearProbeIsInadequate) {
  // With noise of 0.2 um the 2.5 um non-linearity is 12 sigma: the linear
  // model's depth means show it.
  sim::Truth truth = test::TwoOrientationTruth();
  sim::ScanPlan plan = ObservablePlanWithStem();
  plan.depths_mm = {0.1, 0.3, 0.5};
  sim::ErrorModel errors;
  errors.scale_noise_mm = 2e-4;
  errors.seed = 5;
  const Dataset data =
      WithNonLinearity(SimulateOrDie(truth, plan, errors), NonLinearity());
  CalibrationOptions options;
  options.sphere_radius = truth.sphere_radius;
  CalibrationResult linear;
  ASSERT_TRUE(Calibrate(data, options, &linear).ok());
  EXPECT_FALSE(linear.adequacy.adequate);
  options.model = core::ModelType::kQuadratic;
  CalibrationResult quadratic;
  ASSERT_TRUE(Calibrate(data, options, &quadratic).ok());
  EXPECT_TRUE(quadratic.adequacy.adequate);
}

TEST(CalibrateQuadratic, OneDepthLeavesQUndetermined) {
  // On the sphere Q m(p) moves a point along its normal n by a cubic form
  // in n, whose degree-1 part (as n_x) a shift of the sphere center gives
  // too: at one depth d they trade; at two, d^2 and a constant separate
  // (docs/identifiability.md). The degree-1 part is flagged.
  sim::Truth truth = sim::PaperTruth();
  sim::ScanPlan plan = ObservablePlanWithStem();
  plan.depths_mm = {0.3};
  const CalibrationResult result = CalibrateWith(
      SimulateOrDie(truth, plan), truth.sphere_radius,
      OrientationModel::kOffset, ProgressiveOrder::kNone,
      core::ModelType::kQuadratic);
  EXPECT_FALSE(result.uncertainty.determined);
  bool q_flagged = false;
  for (const Undetermined& u : result.uncertainty.undetermined) {
    q_flagged |= u.quantity.rfind("quadratic[", 0) == 0;
  }
  EXPECT_TRUE(q_flagged);
}

TEST(CalibrateOrientationsBadInput, TooFewPointsForAFrameOfItsOwn) {
  Dataset data = SimulateOrDie(test::TwoOrientationTruth(),
                               ObservablePlanWithStem());
  // Orientation 1 keeps 12 points: enough for an offset, not for a linear
  // frame, an offset and a center of its own (13 + 1).
  Dataset few;
  int kept = 0;
  for (std::size_t i = 0; i < data.size(); ++i) {
    if (data.orientation[i] == 1 && ++kept > 12) continue;
    few.scale_in_machine.push_back(data.scale_in_machine[i]);
    few.deflection_in_probe.push_back(data.deflection_in_probe[i]);
    few.group.push_back(data.group[i]);
    few.orientation.push_back(data.orientation[i]);
  }
  CalibrationOptions options;
  options.sphere_radius = 25.0;
  options.orientations = OrientationModel::kFrame;
  const Status status = ValidateCalibrationInput(few, options);
  EXPECT_FALSE(status.ok());
  EXPECT_EQ(status.message(),
            "orientation 1 has 12 points; every orientation from 0 to 1 needs "
            "at least 14 (a linear frame of its own, --orientations frame)");
  options.orientations = OrientationModel::kOffset;
  EXPECT_TRUE(ValidateCalibrationInput(few, options).ok());
  options.orientations = OrientationModel::kTip;
  options.solver = SolverType::kSimplexGa;
  std::string error;
  EXPECT_FALSE(options.IsValid(&error));
  EXPECT_NE(error.find("simplex-ga"), std::string::npos) << error;
}

TEST(Calibrate, Paper5RecoversAFrameNearTheMachineAxes) {
  sim::Truth truth = sim::PaperTruth();
  truth.sphere_center = Eigen::Vector3d(250, -120, -380);
  const Dataset data = SimulateOrDie(truth, ObservablePlanWithStem(), {});
  CalibrationOptions options;
  options.model = core::ModelType::kPaper5;
  options.sphere_radius = truth.sphere_radius;
  CalibrationResult result;
  ASSERT_TRUE(Calibrate(data, options, &result).ok());
  EXPECT_LE(MaxAbs(result.parameters.frame().machine_from_probe -
                   truth.machine_from_probe),
            kExactMatrixTol);
  EXPECT_NEAR(result.parameters.frame().tip_radius, truth.tip_radius,
              kExactLengthTol);
  EXPECT_TRUE(result.uncertainty.determined);
}

TEST(Calibrate, ProbeTurned90DegreesAboutZ) {
  // A probe on an articulating head turned 90 degrees: X -> machine Y.
  sim::Truth truth;
  truth.machine_from_probe << 0, -1, 0, 1, 0, 0, 0, 0, 1;
  truth.sphere_center = Eigen::Vector3d(100, 200, -300);
  const Dataset data = SimulateOrDie(truth, ObservablePlanWithStem(), {});
  for (core::ModelType model :
       {core::ModelType::kRigid, core::ModelType::kLinear}) {
    CalibrationOptions options;
    options.model = model;
    options.sphere_radius = truth.sphere_radius;
    CalibrationResult result;
    ASSERT_TRUE(Calibrate(data, options, &result).ok())
        << core::ModelName(model);
    EXPECT_EQ(result.summary.start, StartKind::kClosedForm);
    EXPECT_LE(MaxAbs(result.parameters.frame().machine_from_probe -
                     truth.machine_from_probe),
              kExactMatrixTol)
        << core::ModelName(model);
  }
  // paper5 cannot represent it (Xi = 0, docs/method.md M2) and says so.
  CalibrationOptions options;
  options.model = core::ModelType::kPaper5;
  options.sphere_radius = truth.sphere_radius;
  CalibrationResult result;
  const Status status = Calibrate(data, options, &result);
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(status.message().find("Xi = 0"), std::string::npos)
      << status.message();
  EXPECT_NE(status.message().find("rigid or linear"), std::string::npos);
}

TEST(Calibrate, NoisyEstimatesAgreeWithTheirStandardDeviations) {
  sim::Truth truth = sim::PaperTruth();
  truth.machine_from_probe *= 1.01;
  truth.sphere_center = Eigen::Vector3d(-50, 80, -200);
  sim::ErrorModel errors;
  errors.seed = 5;
  errors.scale_noise_mm = 0.5e-3;
  errors.probe_noise_mm = 0.2e-3;
  const Dataset data = SimulateOrDie(truth, ObservablePlanWithStem(96), errors);
  CalibrationOptions options;
  options.model = core::ModelType::kLinear;
  options.sphere_radius = truth.sphere_radius;
  CalibrationResult result;
  ASSERT_TRUE(Calibrate(data, options, &result).ok());
  EXPECT_TRUE(result.uncertainty.determined);
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      EXPECT_GT(result.uncertainty.frame().matrix_sd(i, j), 0.0);
      EXPECT_NEAR(result.parameters.frame().machine_from_probe(i, j),
                  truth.machine_from_probe(i, j),
                  kSdMultiple * result.uncertainty.frame().matrix_sd(i, j));
    }
    EXPECT_NEAR(result.parameters.sphere_center(i), truth.sphere_center(i),
                kSdMultiple * result.uncertainty.sphere_center_sd(i));
  }
  EXPECT_NEAR(result.parameters.frame().tip_radius, truth.tip_radius,
              kSdMultiple * result.uncertainty.frame().tip_radius_sd);
  // The residual sigma estimates the noise projected on the normal:
  // sqrt(0.5^2 + 0.2^2) um within 10% (N ~ 1000 points: 2.2% rms).
  EXPECT_NEAR(result.residuals.sigma, std::hypot(0.5e-3, 0.2e-3),
              0.1 * std::hypot(0.5e-3, 0.2e-3));
}

TEST(Calibrate, PaperPlanWithNoiseFlagsTheFrame) {
  // docs/physics.md P3, second reading: radial deflection, 2 um random noise.
  const sim::Truth truth = sim::PaperTruth();
  const Dataset data =
      SimulateOrDie(truth, sim::PaperPlan(), sim::PaperErrors(2, true, 3));
  for (core::ModelType model :
       {core::ModelType::kPaper5, core::ModelType::kRigid,
        core::ModelType::kLinear}) {
    CalibrationOptions options;
    options.model = model;
    options.sphere_radius = 25.0;
    options.tip_radius = 5.0;
    options.initial_matrix = Eigen::Matrix3d::Identity();
    CalibrationResult result;
    const Status status = Calibrate(data, options, &result);
    if (!status.ok()) {
      // The linear model's gain and tip radius slide together on one depth
      // (docs/physics.md P1); ending at a non-physical optimum is a failure.
      EXPECT_EQ(status.code(), StatusCode::kNumericalError);
      EXPECT_NE(status.message().find("non-physical"), std::string::npos);
      continue;
    }
    EXPECT_FALSE(result.uncertainty.determined) << core::ModelName(model);
    bool frame_flagged = false;
    for (const Undetermined& u : result.uncertainty.undetermined) {
      frame_flagged |= u.quantity.rfind("axes.", 0) == 0;
    }
    EXPECT_TRUE(frame_flagged) << core::ModelName(model);
  }
}

TEST(Calibrate, RobustLossIgnoresOutliersAndListsThem) {
  sim::Truth truth = sim::PaperTruth();
  sim::ErrorModel errors;
  errors.seed = 9;
  errors.scale_noise_mm = 0.2e-3;
  Dataset data = SimulateOrDie(truth, ObservablePlanWithStem(), errors);
  // Five gross errors of 50 um (dust on the sphere) along the normal.
  const std::size_t bad[] = {3, 50, 101, 222, 300};
  for (std::size_t i : bad) {
    const Eigen::Vector3d n =
        (data.scale_in_machine[i] - truth.sphere_center).normalized();
    data.scale_in_machine[i] += 0.05 * n;
  }
  CalibrationOptions options;
  options.model = core::ModelType::kLinear;
  options.sphere_radius = truth.sphere_radius;
  options.loss = LossType::kHuber;
  options.loss_scale = 1e-3;
  CalibrationResult result;
  ASSERT_TRUE(Calibrate(data, options, &result).ok());
  ASSERT_EQ(result.outliers.size(), 5u);
  for (int j = 0; j < 5; ++j) EXPECT_EQ(result.outliers[j], bad[j]);
  EXPECT_NEAR(result.parameters.frame().tip_radius, truth.tip_radius,
              kSdMultiple * result.uncertainty.frame().tip_radius_sd);
  // Without the robust loss the same outliers are still listed.
  options.loss = LossType::kNone;
  ASSERT_TRUE(Calibrate(data, options, &result).ok());
  EXPECT_EQ(result.outliers.size(), 5u);
}

// The progressive driver weights the residuals in every stage: each stage's
// cost is then 1/2 chi^2 of its points, (points - 13) / 2 in expectation with
// a relative sd of sqrt(2 / (points - 13)); 5 of them bound it for the
// stages of 100 points and more (an unweighted stage's cost, mm^2, would be
// 1e-6 of that).
TEST(Calibrate, ProgressiveStagesAreAllNoiseWeighted) {
  sim::ErrorModel errors;
  errors.seed = 21;
  errors.scale_noise_mm = 0.5e-3;
  errors.probe_noise_mm = 1e-3;
  const Dataset data =
      SimulateOrDie(sim::PaperTruth(), ObservablePlanWithStem(64), errors);
  CalibrationOptions options;
  options.sphere_radius = sim::PaperTruth().sphere_radius;
  options.noise.scale = errors.scale_noise_mm;
  options.noise.probe = errors.probe_noise_mm;
  options.progressive = ProgressiveOrder::kSpread;
  CalibrationResult result;
  const Status status = Calibrate(data, options, &result);
  ASSERT_TRUE(status.ok()) << status.message();
  EXPECT_TRUE(result.summary.noise_weighted);
  EXPECT_EQ(result.probe_noise_bias_sd, 0.0);
  int checked = 0;
  for (const StageSummary& stage : result.summary.stages) {
    if (stage.points < 100) continue;
    const double dof = static_cast<double>(stage.points) - 13.0;
    EXPECT_NEAR(stage.cost / (0.5 * dof), 1.0, 5.0 * std::sqrt(2.0 / dof))
        << stage.points << " points";
    ++checked;
  }
  EXPECT_GE(checked, 2);
}

// --- Bad input, rejected before solving. ----------------------------------

Dataset GoodData() {
  return SimulateOrDie(sim::PaperTruth(), ObservablePlanWithStem(12), {});
}

void ExpectInvalid(const Dataset& data, const CalibrationOptions& options,
                   const std::string& fragment) {
  CalibrationResult result;
  const Status status = Calibrate(data, options, &result);
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument) << status.message();
  EXPECT_NE(status.message().find(fragment), std::string::npos)
      << "message: " << status.message() << "\nexpected: " << fragment;
}

CalibrationOptions Options() {
  CalibrationOptions options;
  options.sphere_radius = 25.0;
  return options;
}

TEST(CalibrateBadInput, SphereRadiusMissingOrNotPositive) {
  CalibrationOptions options;
  ExpectInvalid(GoodData(), options, "sphere radius");
  options.sphere_radius = -1.0;
  ExpectInvalid(GoodData(), options, "sphere radius");
}

TEST(CalibrateBadInput, FewerPointsThanUnknowns) {
  Dataset data = GoodData();
  Dataset few;
  for (int i = 0; i < 13; ++i) {
    few.Add(data.scale_in_machine[i * 7], data.deflection_in_probe[i * 7]);
  }
  ExpectInvalid(few, Options(), "13 points cannot determine the 13 unknowns");
  CalibrationOptions rigid = Options();
  rigid.model = core::ModelType::kRigid;
  few.scale_in_machine.resize(7);
  few.deflection_in_probe.resize(7);
  few.group.resize(7);
  few.orientation.resize(7);
  ExpectInvalid(few, rigid, "7 points cannot determine the 7 unknowns");
}

TEST(CalibrateBadInput, OrientationWithNoPoints) {
  Dataset data = GoodData();
  for (std::size_t i = 0; i < data.size(); i += 2) data.orientation[i] = 2;
  ExpectInvalid(data, Options(), "orientation 1 has 0 points");
}

TEST(CalibrateBadInput, AllDeflectionsNearZero) {
  Dataset data = GoodData();
  for (auto& p : data.deflection_in_probe) p *= 1e-4;
  ExpectInvalid(data, Options(), "all deflections are below 0.1 um");
}

TEST(CalibrateBadInput, CoincidentPoints) {
  Dataset data;
  for (int i = 0; i < 50; ++i) {
    data.Add(Eigen::Vector3d(1, 2, 3), Eigen::Vector3d(0.05, 0, 0));
  }
  ExpectInvalid(data, Options(), "all points coincide");
}

TEST(CalibrateBadInput, CoplanarPoints) {
  // One great circle only.
  sim::ScanPlan plan = ObservablePlanWithStem(64);
  plan.great_circles = false;
  plan.latitude_elevations_deg = {0.0};
  const Dataset data = SimulateOrDie(sim::PaperTruth(), plan, {});
  ExpectInvalid(data, Options(), "coplanar");
}

TEST(CalibrateBadInput, NonFiniteNumbers) {
  Dataset data = GoodData();
  data.deflection_in_probe[5](1) = std::numeric_limits<double>::quiet_NaN();
  ExpectInvalid(data, Options(), "point 5 has a non-finite value");
  CalibrationOptions options = Options();
  options.initial_matrix = Eigen::Matrix3d::Identity();
  (*options.initial_matrix)(1, 1) = std::numeric_limits<double>::infinity();
  ExpectInvalid(GoodData(), options, "initial matrix has a non-finite entry");
}

TEST(CalibrateBadInput, BadOptions) {
  CalibrationOptions options = Options();
  options.tip_radius = -2.0;
  ExpectInvalid(GoodData(), options, "tip radius");
  options = Options();
  options.initial_matrix = Eigen::Matrix3d::Zero();
  ExpectInvalid(GoodData(), options, "initial matrix is singular");
  options = Options();
  options.loss_scale = 0.0;
  ExpectInvalid(GoodData(), options, "loss scale");
  for (double radius : {0.0, -1.0, 1e17, std::nan("")}) {
    options = Options();
    options.stopping.initial_trust_region_radius = radius;
    ExpectInvalid(GoodData(), options, "initial trust region radius");
  }
  // The hybrid's objective and the robust losses are unweighted.
  options = Options();
  options.noise.probe = 1e-3;
  options.solver = SolverType::kSimplexGa;
  ExpectInvalid(GoodData(), options,
                "noise-weighted residuals are available with the ceres solver "
                "only");
  options = Options();
  options.noise.scale = 1e-3;
  options.loss = LossType::kHuber;
  ExpectInvalid(GoodData(), options, "noise-weighted residuals take no robust loss");
}

}  // namespace
}  // namespace probecal
