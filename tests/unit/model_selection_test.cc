// --model auto (calibration/model_selection.h): on data of a known probe the
// candidate of least BIC among the adequate ones is the truth's model.
#include "probecal/calibration/model_selection.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "probecal/core/probe_model.h"
#include "probecal/calibration/report.h"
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
  // Frame parameters with 3 orientations: rigid 3, rigid/frame and
  // rigid/tip 9 (after linear's 9: ties keep the order offset, frame, tip),
  // linear/frame 27 ...
  ASSERT_EQ(c.size(), 9u);
  EXPECT_EQ(c[0].model, core::ModelType::kRigid);
  EXPECT_EQ(c[1].model, core::ModelType::kLinear);
  EXPECT_EQ(c[1].orientations, OrientationModel::kOffset);
  EXPECT_EQ(c[2].model, core::ModelType::kRigid);
  EXPECT_EQ(c[2].orientations, OrientationModel::kFrame);
  EXPECT_EQ(c[3].model, core::ModelType::kRigid);
  EXPECT_EQ(c[3].orientations, OrientationModel::kTip);
  EXPECT_EQ(c[7].model, core::ModelType::kQuadratic);
  EXPECT_EQ(c[7].orientations, OrientationModel::kFrame);
  EXPECT_EQ(c[8].orientations, OrientationModel::kTip);
  base.orientations = OrientationModel::kTip;
  c = ModelCandidates(two, base);
  ASSERT_EQ(c.size(), 3u);
  for (const ModelCandidate& x : c) {
    EXPECT_EQ(x.orientations, OrientationModel::kTip);
  }
}

// BIC = N ln(RSS / N) + u ln N, on residuals built by hand.
TEST(ModelSelectionTest, RefusesALossOrExcludedOutliers) {
  // The candidates' criteria must be of the same points.
  Dataset data;
  for (int i = 0; i < 20; ++i) {
    data.Add(Eigen::Vector3d(i, 0, 0), Eigen::Vector3d::Zero(), 0, 0);
  }
  CalibrationOptions base;
  base.sphere_radius = 25.0;
  CalibrationResult result;
  base.loss = LossType::kHuber;
  Status status = SelectModel(data, base, &result);
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(status.message().find("no robust loss"), std::string::npos);
  base.loss = LossType::kNone;
  base.outliers.exclude = true;
  status = SelectModel(data, base, &result);
  EXPECT_NE(status.message().find("--exclude-outliers"), std::string::npos);
}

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

// A probe of known frames per orientation scanned by the model's equations,
// s = c + (R + r) n - A_k p - Q_k m(p) - offset_k: great circles about X, Y
// and Z and latitude circles at +-30 and +-60 degrees (as sim::ObservablePlan)
// at three depths, each deflection tilted off the normal by a 0.2 friction,
// and `noise` (mm, per axis) on s.
struct Probe {
  std::vector<Eigen::Matrix3d> matrices;  // one per orientation
  std::vector<Eigen::Matrix<double, 3, 6>> quadratic;
  std::vector<Eigen::Vector3d> offsets;
};

Dataset Scan(const Probe& probe, double noise, std::uint64_t seed) {
  const double sphere_radius = 25.0, tip_radius = 2.0;
  const Eigen::Vector3d center(250, -120, -380);
  sim::Random random(seed);
  Dataset data;
  // Each circle: the rotation taking Z to its axis, and its elevation.
  const Eigen::Matrix3d about_z = Eigen::Matrix3d::Identity();
  const Eigen::Matrix3d about_x =
      Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY()).toRotationMatrix();
  const Eigen::Matrix3d about_y =
      Eigen::AngleAxisd(-M_PI / 2, Eigen::Vector3d::UnitX()).toRotationMatrix();
  const std::vector<std::pair<Eigen::Matrix3d, double>> circles = {
      {about_x, 0.0},    {about_y, 0.0},   {about_z, 0.0},  {about_z, 30.0},
      {about_z, -30.0}, {about_z, 60.0}, {about_z, -60.0}};
  int group = 0;
  for (std::size_t k = 0; k < probe.matrices.size(); ++k) {
    const Eigen::Matrix3d inverse = probe.matrices[k].inverse();
    for (const auto& [axis, elevation_deg] : circles) {
      for (const double depth : {0.1, 0.3, 0.5}) {
        for (int i = 0; i < 36; ++i) {
          const double azimuth = 2.0 * M_PI * i / 36.0;
          const double elevation = elevation_deg * M_PI / 180.0;
          const Eigen::Vector3d n =
              axis * Eigen::Vector3d(std::cos(elevation) * std::cos(azimuth),
                                     std::cos(elevation) * std::sin(azimuth),
                                     std::sin(elevation));
          const Eigen::Vector3d t =
              axis * Eigen::Vector3d(-std::sin(azimuth), std::cos(azimuth), 0.0);
          const Eigen::Vector3d p = inverse * (depth * (-n + 0.2 * t));
          const Eigen::Vector3d s =
              center + (sphere_radius + tip_radius) * n -
              probe.matrices[k] * p -
              probe.quadratic[k] * core::QuadraticTermsOf<double>(p) -
              probe.offsets[k] + noise * random.Normal3();
          data.Add(s, p, group, static_cast<int>(k));
        }
        ++group;
      }
    }
  }
  return data;
}

CalibrationOptions ScanOptions() {
  CalibrationOptions options;
  options.sphere_radius = 25.0;
  return options;
}

Eigen::Matrix3d Rotation(double z_deg, double x_deg) {
  return (Eigen::AngleAxisd(z_deg * M_PI / 180.0, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(x_deg * M_PI / 180.0, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

// A linear probe with 2.5 um of second-order terms at 0.5 mm (Q's entries
// 0.01 mm^-1): BIC's penalty for Q's 18 unknowns (18 ln N = 119 at 756
// points) is small against what a 2.5 um systematic error costs a linear
// fit at 0.2 um noise (0 of 200 seeds chose another model; without Q, 0 of
// 200 chose other than linear).
TEST(ModelSelectionTest, QuadraticProbeChoosesQuadratic) {
  Probe probe;
  probe.matrices = {Rotation(3.0, 2.0) *
                    Eigen::Vector3d(1.01, 0.99, 1.0).asDiagonal()};
  Eigen::Matrix<double, 3, 6> q;
  q << 0.01, -0.004, 0.002, 0.006, 0.0, -0.003, 0.003, 0.01, -0.002, 0.0,
      0.005, 0.004, -0.002, 0.003, 0.01, 0.004, -0.006, 0.0;
  probe.quadratic = {q};
  probe.offsets = {Eigen::Vector3d::Zero()};
  const Dataset data = Scan(probe, kScaleNoise, 7);
  CalibrationResult result;
  const Status status = SelectModel(data, ScanOptions(), &result);
  ASSERT_TRUE(status.ok()) << status.message();
  EXPECT_EQ(Chosen(result), "quadratic/offset")
      << FormatCalibrationReport(result);
  EXPECT_EQ(result.parameters.model, core::ModelType::kQuadratic);
}

// A head whose angles rotate the probe by 5 degrees each: one frame for all
// three cannot fit, a frame per orientation can (0 of 50 seeds chose another
// model; with the same frame at every angle, 0 of 50 chose other than
// linear/offset).
TEST(ModelSelectionTest, RotatingHeadChoosesFrame) {
  Probe probe;
  const Eigen::Matrix3d a =
      Rotation(3.0, 2.0) * Eigen::Vector3d(1.01, 0.99, 1.0).asDiagonal();
  for (int k = 0; k < 3; ++k) {
    probe.matrices.push_back(Rotation(5.0 * k, 0.0) * a);
    probe.quadratic.push_back(Eigen::Matrix<double, 3, 6>::Zero());
  }
  probe.offsets = {Eigen::Vector3d::Zero(), Eigen::Vector3d(10, 0, 5),
                   Eigen::Vector3d(-20, 3, 1)};
  const Dataset data = Scan(probe, kScaleNoise, 9);
  CalibrationResult result;
  const Status status = SelectModel(data, ScanOptions(), &result);
  ASSERT_TRUE(status.ok()) << status.message();
  EXPECT_EQ(Chosen(result), "linear/frame");
  EXPECT_EQ(result.parameters.orientation_model, OrientationModel::kFrame);
  EXPECT_EQ(result.parameters.frames.size(), 3u);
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
