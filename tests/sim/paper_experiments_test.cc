// The paper's experiments 1-4 (docs/method.md M8) under both readings of its
// errors (docs/physics.md P3), with the Ceres solver from the paper's start value
// (r = 5.000, X = (1,0,0), Y = (0,1,0)). Prints the paper's value, ours and
// the truth side by side (Tables 2, 4, 6, 8).
//
// Tolerances:
//  - positioning reading: the data are exactly consistent, so the truth must
//    come back to solver precision. The frame enters at second order
//    (docs/physics.md P1), so residual rounding (~3e-15 mm) limits the axes to
//    ~sqrt(3e-15 / (d^2 / 2(R+r))) / sqrt(N) ~ 1e-7; 1e-6 is the paper's
//    figure and holds with a factor 5 to spare. The tip radius enters at first
//    order: 0.1 um (1e-4 mm) is far above its ~1e-12 mm precision.
//  - measurement-noise reading: nothing to compare with a bound here (that is
//    the simulation suite's job); the frame must be reported undetermined.
#include <gtest/gtest.h>

#include <cstdio>

#include "probecal/calibration/calibration.h"
#include "probecal/simulation/simulate.h"

namespace probecal {
namespace {

constexpr double kAxisTol = 1e-6;
constexpr double kTipRadiusTol = 1e-4;  // mm (0.1 um)
constexpr std::uint64_t kSeed = 2013;

// The paper's published results (docs/method.md M8 table).
struct PaperRow {
  double r;
  double x[3];
  double y[3];
};
const PaperRow kPaper[5] = {
    {},
    {5.000, {0.998062, 0.019898, 0.058963}, {-0.017928, 0.999269, -0.033760}},
    {5.000, {0.998062, 0.019898, 0.058961}, {-0.017928, 0.999269, -0.033759}},
    {5.000, {0.998062, 0.019898, 0.058961}, {-0.017928, 0.999269, -0.033759}},
    {5.000, {0.998062, 0.019898, 0.058961}, {-0.017928, 0.999269, -0.033759}},
};

CalibrationResult RunExperiment(int experiment, bool noise_reading,
                                core::ModelType model,
                                Status* status_out = nullptr,
                                SolverType solver = SolverType::kCeres) {
  const sim::Truth truth = sim::PaperTruth();
  Dataset data;
  const Status sim_status =
      sim::Simulate(truth, sim::PaperPlan(),
                    sim::PaperErrors(experiment, noise_reading, kSeed), &data);
  EXPECT_TRUE(sim_status.ok()) << sim_status.message();
  CalibrationOptions options;
  options.model = model;
  options.sphere_radius = truth.sphere_radius;
  options.tip_radius = 5.0;
  options.initial_matrix = Eigen::Matrix3d::Identity();
  options.solver = solver;
  CalibrationResult result;
  const Status status = Calibrate(data, options, &result);
  if (status_out != nullptr) {
    *status_out = status;
    if (!status.ok()) {
      std::printf("exp %d %-11s %-6s | %s\n", experiment,
                  noise_reading ? "noise" : "positioning",
                  core::ModelName(model), status.message().c_str());
      return result;
    }
  }
  EXPECT_TRUE(status.ok()) << status.message();

  const PaperRow& paper = kPaper[experiment];
  Eigen::Matrix3d truth_axes;
  core::UnitAxes<double>(truth.machine_from_probe, &truth_axes);
  std::printf(
      "exp %d %-11s %-6s %-10s | r: paper %.3f ours %.6f truth %.3f | X: paper "
      "(%.6f %.6f %.6f) ours (%.6f %.6f %.6f) | Y: paper (%.6f %.6f %.6f) "
      "ours (%.6f %.6f %.6f) | truth X (%.6f %.6f %.6f) Y (%.6f %.6f %.6f) | "
      "rms %.2e mm | %s\n",
      experiment, noise_reading ? "noise" : "positioning",
      core::ModelName(model), SolverTypeName(solver), paper.r,
      result.parameters.frame().tip_radius, truth.tip_radius, paper.x[0],
      paper.x[1], paper.x[2], result.parameters.frame().unit_axes(0, 0),
      result.parameters.frame().unit_axes(1, 0),
      result.parameters.frame().unit_axes(2, 0), paper.y[0], paper.y[1],
      paper.y[2], result.parameters.frame().unit_axes(0, 1),
      result.parameters.frame().unit_axes(1, 1),
      result.parameters.frame().unit_axes(2, 1), truth_axes(0, 0),
      truth_axes(1, 0), truth_axes(2, 0), truth_axes(0, 1), truth_axes(1, 1),
      truth_axes(2, 1), result.residuals.rms,
      result.uncertainty.determined ? "determined"
                                    : "FRAME/QUANTITIES UNDETERMINED");
  return result;
}

double AxisError(const CalibrationResult& result) {
  Eigen::Matrix3d truth_axes;
  core::UnitAxes<double>(sim::PaperTruth().machine_from_probe, &truth_axes);
  return (result.parameters.frame().unit_axes - truth_axes)
      .cwiseAbs()
      .maxCoeff();
}

bool FrameFlagged(const CalibrationResult& result) {
  for (const Undetermined& u : result.uncertainty.undetermined) {
    if (u.quantity.rfind("axes.", 0) == 0) return true;
  }
  return false;
}

class PaperPositioning : public ::testing::TestWithParam<int> {};

TEST_P(PaperPositioning, RigidFrameRecoveredToOneMicroradian) {
  const CalibrationResult result =
      RunExperiment(GetParam(), false, core::ModelType::kRigid);
  EXPECT_LE(AxisError(result), kAxisTol);
  EXPECT_NEAR(result.parameters.frame().tip_radius, 5.0, kTipRadiusTol);
  // Exact data, but the frame is a second-order direction at the solution:
  // the covariance cannot vouch for it (docs/physics.md P1, P4).
  EXPECT_FALSE(result.uncertainty.determined);
}

TEST_P(PaperPositioning, Paper5IsHonestAboutItsValley) {
  // paper5's two gains and the tip radius cancel every rotation of radial
  // single-depth data to second order (docs/results.md): the cost is flat to
  // rounding along that valley, where the solver's path (its damping, its
  // valley jump), not the data, decides how far it goes, so the frame must be
  // reported undetermined however small the residual and the axis error.
  const CalibrationResult result =
      RunExperiment(GetParam(), false, core::ModelType::kPaper5);
  EXPECT_NEAR(result.parameters.frame().tip_radius, 5.0, kTipRadiusTol);
  EXPECT_LT(result.residuals.rms, 1e-12);
  EXPECT_FALSE(result.uncertainty.determined);
  std::printf("  paper5 axis error %.2e (rigid reaches < %.0e)\n",
              AxisError(result), kAxisTol);
}

TEST_P(PaperPositioning, HybridReachesTheCeresOptimum) {
  // docs/method.md M7 as a calibration solver: the same optimum as Ceres, unit
  // vectors within 1e-6 of the truth and of Ceres' answer; the covariance
  // machinery is the same, so the same quantities are flagged.
  const CalibrationResult ceres =
      RunExperiment(GetParam(), false, core::ModelType::kRigid);
  const CalibrationResult hybrid =
      RunExperiment(GetParam(), false, core::ModelType::kRigid, nullptr,
                    SolverType::kSimplexGa);
  EXPECT_EQ(hybrid.summary.solver, SolverType::kSimplexGa);
  EXPECT_LE(AxisError(hybrid), kAxisTol);
  EXPECT_LE(
      (hybrid.parameters.frame().unit_axes - ceres.parameters.frame().unit_axes)
          .cwiseAbs()
          .maxCoeff(),
      kAxisTol);
  EXPECT_NEAR(hybrid.parameters.frame().tip_radius, 5.0, kTipRadiusTol);
  EXPECT_EQ(hybrid.uncertainty.determined, ceres.uncertainty.determined);
  EXPECT_EQ(hybrid.uncertainty.rank, ceres.uncertainty.rank);
}

INSTANTIATE_TEST_SUITE_P(Experiments1to3, PaperPositioning,
                         ::testing::Values(1, 2, 3));

class PaperNoise : public ::testing::TestWithParam<int> {};

TEST_P(PaperNoise, FrameReportedUndetermined) {
  for (core::ModelType model :
       {core::ModelType::kPaper5, core::ModelType::kRigid,
        core::ModelType::kLinear}) {
    Status status;
    const CalibrationResult result =
        RunExperiment(GetParam(), true, model, &status);
    if (!status.ok()) {
      // Failing loudly is honest too: the linear model's gain and tip radius
      // can slide to a non-physical optimum on one depth (docs/physics.md P1).
      EXPECT_EQ(status.code(), StatusCode::kNumericalError);
      continue;
    }
    EXPECT_FALSE(result.uncertainty.determined) << core::ModelName(model);
    EXPECT_TRUE(FrameFlagged(result)) << core::ModelName(model);
  }
}

TEST_P(PaperNoise, HybridAlsoReportsTheFrameUndetermined) {
  Status status;
  const CalibrationResult result =
      RunExperiment(GetParam(), true, core::ModelType::kRigid, &status,
                    SolverType::kSimplexGa);
  ASSERT_TRUE(status.ok()) << status.message();
  EXPECT_FALSE(result.uncertainty.determined);
  EXPECT_TRUE(FrameFlagged(result));
}

INSTANTIATE_TEST_SUITE_P(Experiments2to4, PaperNoise,
                         ::testing::Values(2, 3, 4));

TEST(PaperExperiment4, HybridOnFormError) {
  const CalibrationResult result = RunExperiment(
      4, false, core::ModelType::kRigid, nullptr, SolverType::kSimplexGa);
  EXPECT_GT(result.residuals.rms, 1e-3);
  EXPECT_FALSE(result.uncertainty.determined);
}

TEST(PaperExperiment4, FormErrorIsReported) {
  // Experiment 4's 2 um sphere error is form error: measurement noise in
  // either reading (docs/physics.md P3). Report what it gives, whatever it is.
  const CalibrationResult result =
      RunExperiment(4, false, core::ModelType::kRigid);
  EXPECT_GT(result.residuals.rms, 1e-3);  // ~2 um of form error remains
  EXPECT_FALSE(result.uncertainty.determined);
}

}  // namespace
}  // namespace probecal
