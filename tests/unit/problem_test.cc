// The calibration's Ceres problem (calibration/problem.h): the counts of
// orientations and unknowns, parameters from a matrix and back as one vector,
// points sorted by orientation (in place when already sorted, stable when
// not), the residual blocks, loss and manifold of the built problem, its
// residuals weighted by the noise, and the normal-gain problem's cost.
#include "calibration/problem.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstddef>
#include <vector>

#include "probecal/simulation/simulate.h"
#include "support/sim_support.h"

namespace probecal::internal {
namespace {

// Points of three orientations, `orientation_of(i)` for point i; the values
// tell the points apart (point i has scale (i, 2i, 3i), deflection (i, 0, 0)).
template <typename OrientationOf>
Dataset Numbered(std::size_t n, OrientationOf orientation_of) {
  Dataset data;
  for (std::size_t i = 0; i < n; ++i) {
    const double v = static_cast<double>(i);
    data.Add(Eigen::Vector3d(v, 2 * v, 3 * v), Eigen::Vector3d(v, 0, 0), 0,
             orientation_of(i));
  }
  return data;
}

TEST(NumOrientations, LargestIndexPlusOne) {
  EXPECT_EQ(NumOrientations(Dataset()), 0);
  EXPECT_EQ(NumOrientations(Numbered(10, [](std::size_t) { return 0; })), 1);
  EXPECT_EQ(NumOrientations(Numbered(10, [](std::size_t i) {
              return i == 4 ? 3 : 0;
            })),
            4);
}

TEST(NumUnknowns, FramePlusCenterRadiusAndOffsets) {
  // Frame parameters: paper5 5, rigid 3 (the quaternion's tangent space),
  // linear 9; then center 3, tip radius 1, 3 per orientation after the first.
  constexpr OrientationModel kOffset = OrientationModel::kOffset;
  EXPECT_EQ(NumUnknowns(core::ModelType::kPaper5, kOffset, 1), 9);
  EXPECT_EQ(NumUnknowns(core::ModelType::kRigid, kOffset, 1), 7);
  EXPECT_EQ(NumUnknowns(core::ModelType::kLinear, kOffset, 1), 13);
  EXPECT_EQ(NumUnknowns(core::ModelType::kLinear, kOffset, 3), 19);
  // Quadratic: 9 + 18 frame parameters.
  EXPECT_EQ(NumUnknowns(core::ModelType::kQuadratic, kOffset, 1), 31);
}

TEST(NumUnknowns, AFramePerOrientationAndATipPerOrientation) {
  // frame: 3 frames of 9, center 3, one radius, 2 offsets.
  EXPECT_EQ(NumUnknowns(core::ModelType::kLinear, OrientationModel::kFrame, 3),
            27 + 3 + 1 + 6);
  // tip: 3 radii.
  EXPECT_EQ(NumUnknowns(core::ModelType::kRigid, OrientationModel::kTip, 3),
            9 + 3 + 3 + 6);
  // One orientation: every mode is the same problem.
  EXPECT_EQ(NumUnknowns(core::ModelType::kLinear, OrientationModel::kTip, 1),
            13);
}

// Distinct values in every block, orientations 0..2.
Parameters DistinctParameters() {
  Parameters params;
  for (int i = 0; i < core::kMaxModelParameters; ++i) {
    params.frames[0][i] = 1.0 + i;
  }
  params.center[0] = 101.0;
  params.center[1] = 102.0;
  params.center[2] = 103.0;
  params.tip_radii[0] = 4.5;
  params.offsets = {{-1.0, -2.0, -3.0}, {11.0, 12.0, 13.0}, {21.0, 22.0, 23.0}};
  return params;
}

TEST(PackParameters, BlocksInTheCovariancesOrder) {
  const Parameters params = DistinctParameters();
  const Eigen::VectorXd x = PackParameters(params, 9);
  ASSERT_EQ(x.size(), 9 + 4 + 6);  // offset [0] is not a parameter
  for (int i = 0; i < 9; ++i) EXPECT_EQ(x(i), 1.0 + i);
  EXPECT_EQ(x(9), 101.0);
  EXPECT_EQ(x(11), 103.0);
  EXPECT_EQ(x(12), 4.5);
  EXPECT_EQ(x(13), 11.0);
  EXPECT_EQ(x(18), 23.0);
}

TEST(PackParameters, FramesThenCenterThenRadiiThenOffsets) {
  Parameters params = DistinctParameters();
  params.frames.resize(3);
  for (int i = 0; i < 4; ++i) {
    params.frames[1][i] = 201.0 + i;
    params.frames[2][i] = 301.0 + i;
  }
  params.tip_radii = {4.5, 5.5, 6.5};
  const Eigen::VectorXd x = PackParameters(params, 4);
  const UnknownLayout layout = LayoutOf(params, 4);
  ASSERT_EQ(x.size(), 3 * 4 + 3 + 3 + 6);
  ASSERT_EQ(layout.size(), x.size());
  EXPECT_EQ(x(layout.Frame(1)), 201.0);
  EXPECT_EQ(x(layout.Frame(2) + 3), 304.0);
  EXPECT_EQ(x(layout.Center()), 101.0);
  EXPECT_EQ(x(layout.TipRadius(2)), 6.5);
  EXPECT_EQ(x(layout.Offset(1)), 11.0);
  EXPECT_EQ(x(layout.Offset(2) + 2), 23.0);
  // Each orientation's blocks.
  EXPECT_EQ(params.FrameOf(2)[0], 301.0);
  EXPECT_EQ(*params.TipRadiusOf(1), 5.5);
}

TEST(PackParameters, UnpackIsItsInverseToTheBit) {
  for (const int num_model : {3, 4, 5, 9}) {
    for (const std::size_t orientations : {1u, 3u}) {
      Parameters params = DistinctParameters();
      params.offsets.resize(orientations);
      // Values with all 53 bits of the mantissa in use.
      for (int i = 0; i < num_model; ++i) {
        params.frames[0][i] = std::sqrt(2.0 + i);
      }
      params.tip_radii[0] = std::sqrt(7.0);
      const Eigen::VectorXd x = PackParameters(params, num_model);
      Parameters back;
      back.offsets.resize(orientations);
      UnpackParameters(x, num_model, &back);
      for (int i = 0; i < num_model; ++i) {
        EXPECT_EQ(back.frames[0][i], params.frames[0][i]);
      }
      for (int j = 0; j < 3; ++j) EXPECT_EQ(back.center[j], params.center[j]);
      EXPECT_EQ(back.tip_radii[0], params.tip_radii[0]);
      for (std::size_t k = 1; k < orientations; ++k) {
        EXPECT_EQ(back.offsets[k], params.offsets[k]);
      }
      EXPECT_EQ(PackParameters(back, num_model), x);
    }
  }
}

CalibrationParameters TwoOrientations(const Eigen::Matrix3d& a) {
  CalibrationParameters at;
  at.frame().machine_from_probe = a;
  at.frame().tip_radius = 2.5;
  at.sphere_center = Eigen::Vector3d(4, 5, 6);
  at.offsets = {Eigen::Vector3d::Zero(), Eigen::Vector3d(1, 2, 3)};
  return at;
}

TEST(SetParameters, FromAMatrixOfTheModelsForm) {
  const sim::Truth truth = sim::PaperTruth();
  CalibrationParameters at = TwoOrientations(truth.machine_from_probe);
  Parameters params;
  ASSERT_TRUE(SetParameters(core::ModelType::kLinear, OrientationModel::kOffset,
                            at, 2, &params));
  // The linear model's parameters are A row-major.
  EXPECT_EQ(params.frames[0][1], truth.machine_from_probe(0, 1));
  EXPECT_EQ(params.frames[0][3], truth.machine_from_probe(1, 0));
  EXPECT_EQ(params.center[2], 6.0);
  EXPECT_EQ(params.tip_radii[0], 2.5);
  ASSERT_EQ(params.offsets.size(), 2u);
  EXPECT_EQ(params.offsets[1][2], 3.0);
  // A matrix with gains is no rotation.
  std::string error;
  at.frame().machine_from_probe = 2.0 * Eigen::Matrix3d::Identity();
  EXPECT_FALSE(SetParameters(core::ModelType::kRigid, OrientationModel::kOffset,
                             at, 2, &params, &error));
  EXPECT_EQ(error, "the matrix is not of the rigid model's form");
}

TEST(SetParameters, AFrameAndARadiusPerOrientationAndQ) {
  CalibrationParameters at = TwoOrientations(Eigen::Matrix3d::Identity());
  at.model = core::ModelType::kQuadratic;
  at.frames.resize(2);
  at.frames[1].machine_from_probe = 1.5 * Eigen::Matrix3d::Identity();
  at.frames[1].tip_radius = 3.5;
  at.frames[1].quadratic(2, 5) = 0.25;
  Parameters params;
  ASSERT_TRUE(SetParameters(core::ModelType::kQuadratic, OrientationModel::kTip,
                            at, 2, &params));
  ASSERT_EQ(params.frames.size(), 2u);
  ASSERT_EQ(params.tip_radii.size(), 2u);
  EXPECT_EQ(params.frames[1][0], 1.5);
  EXPECT_EQ(params.frames[1][core::QuadraticModel::kQuadraticOffset + 17],
            0.25);
  EXPECT_EQ(params.tip_radii[1], 3.5);
  // Back to calibration parameters: the same frames.
  CalibrationParameters back;
  ASSERT_TRUE(ToCalibrationParameters(core::ModelType::kQuadratic,
                                      OrientationModel::kTip, 25.0, params,
                                      &back));
  ASSERT_EQ(back.frames.size(), 2u);
  EXPECT_EQ(back.frames[1].machine_from_probe, at.frames[1].machine_from_probe);
  EXPECT_EQ(back.frames[1].quadratic, at.frames[1].quadratic);
  EXPECT_EQ(back.frames[1].tip_radius, 3.5);
  EXPECT_EQ(back.offsets[1], at.offsets[1]);
  // A non-zero Q is no linear probe; one frame stands for every
  // orientation's in frame mode.
  EXPECT_FALSE(SetParameters(core::ModelType::kLinear, OrientationModel::kTip,
                             at, 2, &params));
  at.frames.resize(1);
  ASSERT_TRUE(SetParameters(core::ModelType::kLinear, OrientationModel::kFrame,
                            at, 2, &params));
  EXPECT_EQ(params.frames.size(), 2u);
  EXPECT_EQ(params.tip_radii.size(), 1u);
}

TEST(SortByOrientation, SortedDataAreUsedInPlace) {
  const Dataset data = Numbered(10, [](std::size_t i) {
    return i < 3 ? 0 : (i < 7 ? 1 : 2);
  });
  const SortedPoints sorted = SortByOrientation(data, 3);
  EXPECT_EQ(sorted.scale, data.scale_in_machine.data());
  EXPECT_EQ(sorted.deflection, data.deflection_in_probe.data());
  EXPECT_TRUE(sorted.scale_copy.empty());
  EXPECT_EQ(sorted.begin_of_orientation,
            (std::vector<std::size_t>{0, 3, 7, 10}));
}

TEST(SortByOrientation, UnsortedDataAreCopiedInStableOrder) {
  // Orientations 2, 0, 1, 2, 0, 1, ...: point i lands after every earlier
  // point of its orientation.
  const Dataset data =
      Numbered(10, [](std::size_t i) { return static_cast<int>((i + 2) % 3); });
  const SortedPoints sorted = SortByOrientation(data, 3);
  ASSERT_EQ(sorted.begin_of_orientation,
            (std::vector<std::size_t>{0, 3, 6, 10}));
  const std::vector<std::size_t> expected = {1, 4, 7, 2, 5, 8, 0, 3, 6, 9};
  for (std::size_t j = 0; j < expected.size(); ++j) {
    EXPECT_EQ(sorted.scale[j], data.scale_in_machine[expected[j]]);
    EXPECT_EQ(sorted.deflection[j], data.deflection_in_probe[expected[j]]);
  }
}

TEST(BuildProblem, BatchesLossAndManifold) {
  // 600 points of orientation 0 and 300 of orientation 1: batches of up to
  // 256 points without a loss (3 + 2 blocks), one point a block with one.
  const Dataset data = Numbered(900, [](std::size_t i) {
    return i < 600 ? 0 : 1;
  });
  const SortedPoints sorted = SortByOrientation(data, 2);
  for (const LossType loss : {LossType::kNone, LossType::kHuber}) {
    for (const core::ModelType model :
         {core::ModelType::kRigid, core::ModelType::kLinear}) {
      CalibrationOptions options;
      options.model = model;
      options.sphere_radius = 25.0;
      options.loss = loss;
      options.loss_scale = 1e-3;  // read with a loss only
      Parameters params;
      params.frames[0][0] = 1.0;  // the identity for either model
      params.frames[0][4] = 1.0;
      params.frames[0][8] = 1.0;
      params.offsets.resize(2);
      ceres::Problem problem;
      BuildProblem(options, sorted, &params, &problem);
      EXPECT_EQ(problem.NumResidualBlocks(), loss == LossType::kNone ? 5 : 900);
      EXPECT_EQ(problem.NumResiduals(), 900);
      EXPECT_EQ(problem.NumParameterBlocks(), 4);
      EXPECT_EQ(problem.HasManifold(params.frames[0].data()),
                model == core::ModelType::kRigid);
      std::vector<ceres::ResidualBlockId> blocks;
      problem.GetResidualBlocks(&blocks);
      EXPECT_EQ(problem.GetLossFunctionForResidualBlock(blocks.front()) !=
                    nullptr,
                loss != LossType::kNone);
    }
  }
}

TEST(BuildProblem, ZeroCostAtTheTruthOfExactData) {
  // Exact data: each residual is rounding alone, about 2 u |x| with |x| up to
  // 500 mm (u = 2^-53), i.e. below 1e-13 mm; 1/2 sum e^2 over the points is
  // then below N * 1e-26 mm^2.
  const sim::Truth truth = test::TwoOrientationTruth();
  const Dataset data =
      test::SimulateOrDie(truth, test::ObservablePlanWithStem(12));
  CalibrationOptions options;
  options.sphere_radius = truth.sphere_radius;
  Parameters params;
  ASSERT_TRUE(SetParameters(options.model, truth.machine_from_probe,
                            truth.sphere_center, truth.tip_radius,
                            truth.offset_in_machine, 2, &params));
  const SortedPoints sorted = SortByOrientation(data, 2);
  ceres::Problem problem;
  BuildProblem(options, sorted, &params, &problem);
  double cost = -1.0;
  ASSERT_TRUE(problem.Evaluate(ceres::Problem::EvaluateOptions(), &cost,
                               nullptr, nullptr, nullptr));
  EXPECT_LE(cost, static_cast<double>(data.size()) * 1e-26);
  // Away from the truth by 1 um in the tip radius every residual is -1 um
  // plus its rounding (below 1e-13 mm): the cost is 1/2 N 1e-6 mm^2 to a
  // relative 2e-13 / 1e-3 = 2e-10; 1e-9 holds that.
  params.tip_radii[0] += 1e-3;
  ASSERT_TRUE(problem.Evaluate(ceres::Problem::EvaluateOptions(), &cost,
                               nullptr, nullptr, nullptr));
  EXPECT_NEAR(cost, 0.5 * static_cast<double>(data.size()) * 1e-6,
              1e-9 * static_cast<double>(data.size()) * 1e-6);
}

// With the noise given each residual is the plain one over
// sigma_i = sqrt(scale^2 + probe^2 |A^T u_i|^2), u_i the unit vector from the
// center to the tip center, computed here by hand at a matrix with gains
// (|A^T u| from 0.9 to 1.1); the division rounds to 1e-15 relative. The
// normal-gain problem's cost is 1/2 sum |A^T u_i|^2 to the same rounding.
TEST(BuildProblem, NoiseWeightsAndNormalGain) {
  const sim::Truth truth = test::TwoOrientationTruth();
  const Dataset data =
      test::SimulateOrDie(truth, test::ObservablePlanWithStem(12));
  const SortedPoints sorted = SortByOrientation(data, 2);
  Eigen::Matrix3d a = truth.machine_from_probe;
  a.col(0) *= 1.1;
  a.col(1) *= 0.9;
  CalibrationOptions options;
  options.sphere_radius = truth.sphere_radius;
  auto residuals_of = [&](const CalibrationOptions& o, bool gain,
                          double* cost) {
    Parameters params;
    EXPECT_TRUE(SetParameters(o.model, a, truth.sphere_center,
                              truth.tip_radius, truth.offset_in_machine, 2,
                              &params));
    ceres::Problem problem;
    if (gain) {
      BuildNormalGainProblem(o, sorted, &params, &problem);
    } else {
      BuildProblem(o, sorted, &params, &problem);
    }
    std::vector<double> r;
    EXPECT_TRUE(problem.Evaluate(ceres::Problem::EvaluateOptions(), cost, &r,
                                 nullptr, nullptr));
    return r;
  };
  double cost = 0.0;
  const std::vector<double> plain = residuals_of(options, false, &cost);
  CalibrationOptions weighted_options = options;
  weighted_options.noise.scale = 0.5e-3;
  weighted_options.noise.probe = 2e-3;
  const std::vector<double> weighted =
      residuals_of(weighted_options, false, &cost);
  const std::vector<double> gain = residuals_of(options, true, &cost);
  ASSERT_EQ(plain.size(), data.size());
  ASSERT_EQ(weighted.size(), data.size());
  ASSERT_EQ(gain.size(), data.size());
  double gain_cost = 0.0;
  for (std::size_t i = 0; i < data.size(); ++i) {
    const Eigen::Vector3d v =
        sorted.scale[i] + a * sorted.deflection[i] +
        truth.offset_in_machine[i < sorted.begin_of_orientation[1] ? 0 : 1] -
        truth.sphere_center;
    const double g = (a.transpose() * v.normalized()).norm();
    const double sigma = std::sqrt(0.25e-6 + 4e-6 * g * g);
    EXPECT_NEAR(weighted[i], plain[i] / sigma, 1e-12 * std::abs(plain[i]) / sigma + 1e-12)
        << i;
    EXPECT_NEAR(gain[i], g, 1e-14) << i;
    gain_cost += 0.5 * g * g;
  }
  EXPECT_NEAR(cost, gain_cost, 1e-13 * gain_cost);
}

}  // namespace
}  // namespace probecal::internal
