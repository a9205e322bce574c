// --model auto (calibration/model_selection.h): on data of a known probe the
// candidate of least BIC among the adequate ones is the truth's model.
#include "probecal/calibration/model_selection.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <string>
#include <vector>

#include "probecal/core/probe_model.h"
#include "probecal/simulation/simulate.h"
#include "support/sim_support.h"

namespace probecal {
namespace {

using test::SimulateOrDie;

// 0.2 um of scale noise: a CMM's, and the level of the repository's studies.
constexpr double kScaleNoise = 2e-4;

CalibrationOptions Options(const sim::Truth& truth) {
  CalibrationOptions options;
  options.sphere_radius = truth.sphere_radius;
  return options;
}

sim::ErrorModel Noise(std::uint64_t seed) {
  sim::ErrorModel errors;
  errors.seed = seed;
  errors.scale_noise_mm = kScaleNoise;
  return errors;
}

// The chosen candidate's model and orientation model.
std::string Chosen(const CalibrationResult& r) {
  const ModelSelection& s = r.model_selection;
  if (s.chosen < 0) return "none";
  const ModelCandidate& c = s.candidates[static_cast<std::size_t>(s.chosen)];
  return std::string(core::ModelName(c.model)) + "/" +
         OrientationModelName(c.orientations);
}

TEST(ModelSelectionTest, CandidatesSimplestFirst) {
  Dataset one;
  one.Add(Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), 0, 0);
  CalibrationOptions base;
  std::vector<ModelCandidate> c = ModelCandidates(one, base);
  ASSERT_EQ(c.size(), 3u);
  EXPECT_EQ(c[0].model, core::ModelType::kRigid);
  EXPECT_EQ(c[1].model, core::ModelType::kLinear);
  EXPECT_EQ(c[2].model, core::ModelType::kQuadratic);
  Dataset two = one;
  two.Add(Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), 0, 2);
  c = ModelCandidates(two, base);
  // Frame parameters with 3 orientations: rigid 3, rigid/frame 9 (after
  // linear's 9: ties keep the offset model first), linear/frame 27 ...
  ASSERT_EQ(c.size(), 6u);
  EXPECT_EQ(c[0].model, core::ModelType::kRigid);
  EXPECT_EQ(c[1].model, core::ModelType::kLinear);
  EXPECT_EQ(c[1].orientations, OrientationModel::kOffset);
  EXPECT_EQ(c[2].model, core::ModelType::kRigid);
  EXPECT_EQ(c[2].orientations, OrientationModel::kFrame);
  EXPECT_EQ(c[5].model, core::ModelType::kQuadratic);
  EXPECT_EQ(c[5].orientations, OrientationModel::kFrame);
  base.orientations = OrientationModel::kTip;
  c = ModelCandidates(two, base);
  ASSERT_EQ(c.size(), 3u);
  for (const ModelCandidate& x : c) {
    EXPECT_EQ(x.orientations, OrientationModel::kTip);
  }
}

// BIC = N ln(RSS / N) + u ln N, on residuals built by hand.
TEST(ModelSelectionTest, BicOfTheResiduals) {
  CalibrationResult fit;
  fit.point_residuals = {1e-3, -1e-3, 2e-3, -2e-3, 0.0, 1e-3};
  fit.residuals.count = 6;
  fit.uncertainty.num_unknowns = 2;
  const double rss = 1e-6 * (1 + 1 + 4 + 4 + 0 + 1);
  EXPECT_NEAR(BayesianInformationCriterion(fit),
              6 * std::log(rss / 6) + 2 * std::log(6.0), 1e-12);
  // A robust fit's outliers are left out of the Gaussian likelihood.
  fit.summary.loss = LossType::kHuber;
  fit.outliers = {3};
  EXPECT_NEAR(BayesianInformationCriterion(fit),
              5 * std::log((rss - 4e-6) / 5) + 2 * std::log(5.0), 1e-12);
  // Noise-weighted: chi^2 = 2 final_cost.
  fit.summary.noise_weighted = true;
  fit.summary.final_cost = 3.5;
  EXPECT_NEAR(BayesianInformationCriterion(fit), 7.0 + 2 * std::log(6.0),
              1e-12);
  // No points beyond the unknowns: no criterion.
  fit.uncertainty.num_unknowns = 6;
  EXPECT_TRUE(std::isinf(BayesianInformationCriterion(fit)));
}

// The existing simulator's probe: gains and a shear, i.e. linear.
TEST(ModelSelectionTest, LinearProbeChoosesLinear) {
  sim::Truth truth = sim::PaperTruth();
  truth.machine_from_probe =
      truth.machine_from_probe *
      (Eigen::Matrix3d() << 1.004, 0.002, 0.0, 0.0, 0.997, 0.0, 0.0, 0.0,
       1.002)
          .finished();
  const Dataset data = SimulateOrDie(truth, sim::ObservablePlan(), Noise(3));
  CalibrationResult result;
  const Status status = SelectModel(data, Options(truth), &result);
  ASSERT_TRUE(status.ok()) << status.message();
  EXPECT_EQ(Chosen(result), "linear/offset");
  EXPECT_EQ(result.parameters.model, core::ModelType::kLinear);
  EXPECT_TRUE(result.model_selection.used);
  // The rigid candidate cannot follow the gains: its residuals are larger.
  const ModelCandidate& rigid = result.model_selection.candidates[0];
  ASSERT_EQ(rigid.model, core::ModelType::kRigid);
  ASSERT_TRUE(rigid.solved) << rigid.message;
  EXPECT_GT(rigid.criterion, result.model_selection.candidates[1].criterion);
}

// A pure rotation: the linear model's 6 extra unknowns fit noise only, and
// BIC's penalty for them (6 ln N = 35.3 at these 360 points) exceeds the
// chi^2_6 they gain but with probability 4e-6 (0 of 300 seeds chose another
// model).
TEST(ModelSelectionTest, RigidProbeChoosesRigid) {
  const sim::Truth truth = sim::PaperTruth();
  const Dataset data = SimulateOrDie(truth, sim::ObservablePlan(), Noise(5));
  CalibrationResult result;
  const Status status = SelectModel(data, Options(truth), &result);
  ASSERT_TRUE(status.ok()) << status.message();
  EXPECT_EQ(Chosen(result), "rigid/offset");
  EXPECT_EQ(result.parameters.model, core::ModelType::kRigid);
}

TEST(ModelSelectionTest, BadInputIsRefusedOnce) {
  const sim::Truth truth = sim::PaperTruth();
  const Dataset data = SimulateOrDie(truth, sim::ObservablePlan(), Noise(5));
  CalibrationOptions options = Options(truth);
  options.sphere_radius = 0.0;
  CalibrationResult result;
  const Status status = SelectModel(data, options, &result);
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_FALSE(result.model_selection.used);
}

}  // namespace
}  // namespace probecal
