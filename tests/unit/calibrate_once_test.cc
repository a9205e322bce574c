// One calibration solve (calibration/calibrate_once.h): the result is the
// solution evaluated on the data, a start the model cannot represent and a
// non-physical optimum are refused with their reasons, the hybrid
// solver's cost is the problem's at its solution, a noise-weighted solve
// reports its residuals in mm, and the probe-noise bias predicted without the
// noise grows as the probe noise and sqrt(N).
#include "calibration/calibrate_once.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "probecal/calibration/evaluate.h"
#include "probecal/simulation/simulate.h"
#include "support/sim_support.h"

namespace probecal::internal {
namespace {

using test::ObservablePlanWithStem;
using test::SimulateOrDie;

constexpr double kU = 0.5 * std::numeric_limits<double>::epsilon();

// Two head orientations, 0.5 um noise on the scales.
Dataset Noisy(std::uint64_t seed, int points_per_circle) {
  sim::ErrorModel errors;
  errors.seed = seed;
  errors.scale_noise_mm = 0.5e-3;
  return SimulateOrDie(test::TwoOrientationTruth(),
                       ObservablePlanWithStem(points_per_circle), errors);
}

TEST(CalibrateOnce, TheResultIsTheSolutionEvaluatedOnTheData) {
  const Dataset data = Noisy(3, 24);
  CalibrationOptions options;
  options.sphere_radius = test::TwoOrientationTruth().sphere_radius;
  CalibrationResult result;
  const Status status = CalibrateOnce(data, options, &result);
  ASSERT_TRUE(status.ok()) << status.message();
  EXPECT_EQ(result.parameters.model, core::ModelType::kLinear);
  EXPECT_EQ(result.parameters.frame().model_parameters.size(), 9u);
  ASSERT_EQ(result.parameters.offsets.size(), 2u);
  EXPECT_EQ(result.parameters.offsets[0], Eigen::Vector3d::Zero());
  // Residuals as evaluate.h computes them for a saved calibration.
  std::vector<double> e;
  ASSERT_TRUE(ComputePointResiduals(data, result.parameters, &e).ok());
  EXPECT_EQ(e, result.point_residuals);
  double max_deflection = 0.0;
  for (const Eigen::Vector3d& p : data.deflection_in_probe) {
    max_deflection = std::max(max_deflection, p.norm());
  }
  EXPECT_EQ(result.max_deflection, max_deflection);
  EXPECT_EQ(result.uncertainty.num_unknowns, 16);
  EXPECT_EQ(result.uncertainty.rank, 16);
  EXPECT_GE(result.summary.seconds, 0.0);
}

TEST(CalibrateOnce, Paper5RefusesAStartItCannotRepresent) {
  // A probe turned 90 degrees about z (X -> machine Y): Xi = 0.
  sim::Truth truth;
  truth.machine_from_probe << 0, -1, 0, 1, 0, 0, 0, 0, 1;
  const Dataset data = SimulateOrDie(truth, ObservablePlanWithStem(12));
  CalibrationOptions options;
  options.model = core::ModelType::kPaper5;
  options.sphere_radius = truth.sphere_radius;
  options.initial_matrix = truth.machine_from_probe;
  CalibrationResult result;
  const Status status = CalibrateOnce(data, options, &result);
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(status.message().find("cannot represent the start matrix"),
            std::string::npos)
      << status.message();
  EXPECT_NE(status.message().find("docs/method.md M2"), std::string::npos);
}

TEST(CalibrateOnce, ANonPhysicalOptimumIsAFailureWithItsSummary) {
  // The paper's experiment 2 with measurement noise, one depth, radial
  // deflection: the linear model's gains and tip radius slide together
  // (docs/physics.md P1) to a collapse of the tip centers.
  const sim::Truth truth = sim::PaperTruth();
  const Dataset data =
      SimulateOrDie(truth, sim::PaperPlan(), sim::PaperErrors(2, true, 2013));
  CalibrationOptions options;
  options.sphere_radius = truth.sphere_radius;
  CalibrationResult result;
  const Status status = CalibrateOnce(data, options, &result);
  EXPECT_EQ(status.code(), StatusCode::kNumericalError);
  EXPECT_NE(status.message().find("non-physical optimum"), std::string::npos)
      << status.message();
  EXPECT_EQ(result.summary.termination, TerminationType::kFailure);
  EXPECT_NE(result.summary.message.find("--tip-radius"), std::string::npos);
  EXPECT_GT(result.summary.iterations, 0);
  EXPECT_GE(result.summary.seconds, 0.0);
}

TEST(CalibrateOnce, TheHybridsCostIsTheProblemsAtItsSolution) {
  // The hybrid fits only the frame; its reported cost is the problem's
  // 1/2 sum e_i^2 at its solution. The residuals are the same bits
  // (evaluate.h); the two sums of N terms differ by at most N u of it.
  const Dataset data = Noisy(5, 12);
  CalibrationOptions options;
  options.model = core::ModelType::kRigid;
  options.sphere_radius = test::TwoOrientationTruth().sphere_radius;
  options.solver = SolverType::kSimplexGa;
  CalibrationResult result;
  const Status status = CalibrateOnce(data, options, &result);
  ASSERT_TRUE(status.ok()) << status.message();
  EXPECT_EQ(result.summary.solver, SolverType::kSimplexGa);
  double cost = 0.0;
  for (const double e : result.point_residuals) cost += 0.5 * e * e;
  const double n = static_cast<double>(data.size());
  EXPECT_NEAR(result.summary.final_cost, cost, n * kU * cost);
}

// Two orientations with 2 um probe noise (and 0.5 um on the scales).
Dataset ProbeNoisy(std::uint64_t seed, int points_per_circle) {
  sim::ErrorModel errors;
  errors.seed = seed;
  errors.scale_noise_mm = 0.5e-3;
  errors.probe_noise_mm = 2e-3;
  return SimulateOrDie(test::TwoOrientationTruth(),
                       ObservablePlanWithStem(points_per_circle), errors);
}

TEST(CalibrateOnce, NoiseWeightedSolveReportsPlainResidualsInMm) {
  const Dataset data = ProbeNoisy(7, 24);
  CalibrationOptions options;
  options.sphere_radius = test::TwoOrientationTruth().sphere_radius;
  options.noise.scale = 0.5e-3;
  options.noise.probe = 2e-3;
  CalibrationResult result;
  const Status status = CalibrateOnce(data, options, &result);
  ASSERT_TRUE(status.ok()) << status.message();
  EXPECT_TRUE(result.summary.noise_weighted);
  EXPECT_EQ(result.probe_noise_bias_sd, 0.0);
  // The point residuals are the plain e_i (evaluate.h), and sigma is theirs,
  // in mm, over the same degrees of freedom as the unweighted fit's.
  std::vector<double> e;
  ASSERT_TRUE(ComputePointResiduals(data, result.parameters, &e).ok());
  EXPECT_EQ(e, result.point_residuals);
  double sum_squares = 0.0;
  for (const double r : e) sum_squares += r * r;
  const double n = static_cast<double>(data.size());
  EXPECT_EQ(result.residuals.sigma, std::sqrt(sum_squares / (n - 16)));
  // The cost is 1/2 chi^2 for the noise as simulated: n/2 to within its
  // relative sd sqrt(2 / n) (9% at 240 points); 4 of them bound it.
  EXPECT_NEAR(result.summary.final_cost / (0.5 * n), 1.0, 4 * std::sqrt(2 / n));
}

// Without the noise the bias is predicted as if all the residual noise were
// the probe's: it grows as that noise (q) and as sqrt(N) (the sds fall as
// q / sqrt(N), the bias stays as q^2). The residual sigma of two seeds
// differs by its relative sd sqrt(1 / (2 N)) (2-5% here) and the plans'
// geometry by their discretisation, so the ratios hold to 10%.
TEST(CalibrateOnce, ProbeNoiseBiasGrowsAsTheNoiseAndSqrtN) {
  auto bias_of = [](double probe_noise, int points_per_circle) {
    sim::ErrorModel errors;
    errors.seed = 11;
    errors.probe_noise_mm = probe_noise;
    const Dataset data =
        SimulateOrDie(test::TwoOrientationTruth(),
                      ObservablePlanWithStem(points_per_circle), errors);
    CalibrationOptions options;
    options.sphere_radius = test::TwoOrientationTruth().sphere_radius;
    CalibrationResult result;
    const Status status = CalibrateOnce(data, options, &result);
    EXPECT_TRUE(status.ok()) << status.message();
    EXPECT_FALSE(result.summary.noise_weighted);
    return result.probe_noise_bias_sd;
  };
  const double base = bias_of(1e-3, 64);
  EXPECT_GT(base, 0.0);
  EXPECT_NEAR(bias_of(2e-3, 64) / base, 2.0, 0.2);
  EXPECT_NEAR(bias_of(1e-3, 256) / base, 2.0, 0.2);
}

}  // namespace
}  // namespace probecal::internal
