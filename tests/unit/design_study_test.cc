// The design study with a frame per orientation and the quadratic model
// (simulation/design_study.h): the truth as parameters of each mode, and the
// bound of per-orientation and quadratic plans. The bound's figures for the
// offset mode are checked against closed forms in tests/sim/cramer_rao_test.cc.
#include "probecal/simulation/design_study.h"

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cstddef>
#include <string>

#include "probecal/calibration/calibration.h"
#include "probecal/core/probe_model.h"
#include "probecal/simulation/simulate.h"

namespace probecal::sim {
namespace {

// A head at three angles (b = 0, 30, 90 deg) with Q, zero offsets.
Truth HeadTruth() {
  Truth truth = PaperTruth();
  truth.quadratic(0, 0) = 0.01;
  truth.quadratic(1, 4) = -0.004;
  truth.offset_in_machine = {Eigen::Vector3d::Zero(),
                             Eigen::Vector3d(-4.7, 17.5, 0.0),
                             Eigen::Vector3d(-35.0, 35.0, 0.0)};
  const TruthFrame home = truth.FrameOf(0);
  truth.frames = {home, HeadFrame(home, 0.0, 30.0), HeadFrame(home, 0.0, 90.0)};
  return truth;
}

TEST(DesignStudyTest, ParametersAtTruthPerOrientation) {
  const Truth truth = HeadTruth();
  const CalibrationParameters shared =
      ParametersAtTruth(truth, core::ModelType::kLinear);
  ASSERT_EQ(shared.frames.size(), 1u);
  EXPECT_EQ(shared.orientation_model, OrientationModel::kOffset);
  EXPECT_EQ(shared.offsets, truth.offset_in_machine);
  const CalibrationParameters per = ParametersAtTruth(
      truth, core::ModelType::kQuadratic, OrientationModel::kFrame);
  ASSERT_EQ(per.frames.size(), 3u);
  EXPECT_EQ(per.orientation_model, OrientationModel::kFrame);
  for (int k = 0; k < 3; ++k) {
    const ProbeFrame& frame = per.frames[static_cast<std::size_t>(k)];
    const TruthFrame t = truth.FrameOf(k);
    EXPECT_EQ(frame.machine_from_probe, t.machine_from_probe);
    EXPECT_EQ(frame.quadratic, t.quadratic);
    EXPECT_EQ(frame.tip_radius, t.tip_radius);
    ASSERT_EQ(frame.model_parameters.size(),
              static_cast<std::size_t>(core::QuadraticModel::kNumParameters));
    // A row-major, then Q row-major (core/probe_model.h).
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 6; ++j) {
        EXPECT_EQ(frame.model_parameters[static_cast<std::size_t>(
                      core::QuadraticModel::kQuadraticOffset + 6 * i + j)],
                  t.quadratic(i, j));
      }
    }
  }
  // A turned frame is no rigid frame of the paper's: still a rotation, so
  // the rigid model's parameters exist for each.
  const CalibrationParameters rigid = ParametersAtTruth(
      truth, core::ModelType::kRigid, OrientationModel::kFrame);
  for (const ProbeFrame& frame : rigid.frames) {
    EXPECT_EQ(frame.model_parameters.size(),
              static_cast<std::size_t>(core::NumParameters(
                  core::ModelType::kRigid)));
  }
}

TEST(DesignStudyTest, FrameQuantitiesWithOrientationPrefix) {
  EXPECT_TRUE(IsFrameQuantity("matrix[0][1]"));
  EXPECT_TRUE(IsFrameQuantity("axes.x[2]"));
  EXPECT_TRUE(IsFrameQuantity("quadratic[2][5]"));
  EXPECT_TRUE(IsFrameQuantity("orientations[2].matrix[0][1]"));
  EXPECT_TRUE(IsFrameQuantity("orientations[11].quadratic[0][0]"));
  EXPECT_FALSE(IsFrameQuantity("orientations[1].tip_radius"));
  EXPECT_FALSE(IsFrameQuantity("tip_radius"));
  EXPECT_FALSE(IsFrameQuantity("offsets[1]"));
}

// Each orientation its own frame: 9 entries each, one tip radius (frame) or
// one each (tip), the center and two offsets.
TEST(DesignStudyTest, PerOrientationPlanHasEachFramesUnknowns) {
  Truth truth = HeadTruth();
  truth.quadratic.setZero();
  for (TruthFrame& frame : truth.frames) frame.quadratic.setZero();
  const ScanPlan plan = ObservablePlan();
  DesignBound frame_bound;
  ASSERT_TRUE(EvaluateDesign(truth, plan, core::ModelType::kLinear,
                             OrientationModel::kFrame, 0.0005, 1e-3,
                             &frame_bound)
                  .ok());
  EXPECT_EQ(frame_bound.num_unknowns, 3 * 9 + 1 + 3 + 2 * 3);
  EXPECT_EQ(frame_bound.rank, frame_bound.num_unknowns);
  EXPECT_EQ(frame_bound.bound.frames.size(), 3u);
  EXPECT_EQ(frame_bound.frame, Determination::kDetermined);
  EXPECT_EQ(frame_bound.orientations, OrientationModel::kFrame);

  truth.frames[1].tip_radius = 2.0;
  truth.frames[2].tip_radius = 3.0;
  DesignBound tip_bound;
  ASSERT_TRUE(EvaluateDesign(truth, plan, core::ModelType::kLinear,
                             OrientationModel::kTip, 0.0005, 1e-3, &tip_bound)
                  .ok());
  EXPECT_EQ(tip_bound.num_unknowns, 3 * 10 + 3 + 2 * 3);
  EXPECT_EQ(tip_bound.rank, tip_bound.num_unknowns);
  // Each tip radius is seen by its own orientation's points only: its bound
  // is that of a third of the data, above the shared radius'.
  EXPECT_GT(tip_bound.tip_radius_sd, frame_bound.tip_radius_sd);
}

// Q needs three depths (or more): with two, Q's effect along the normal is
// not told apart from the gains' and the tip radius'.
TEST(DesignStudyTest, QuadraticModelNeedsThreeDepths) {
  Truth truth = PaperTruth();
  ScanPlan plan = ObservablePlan();
  plan.points_per_circle = 64;
  plan.depths_mm = {0.1, 0.5};
  DesignBound two;
  ASSERT_TRUE(EvaluateDesign(truth, plan, core::ModelType::kQuadratic, 0.0005,
                             1e-3, &two)
                  .ok());
  EXPECT_NE(two.frame, Determination::kDetermined);
  plan.depths_mm = {0.1, 0.3, 0.5};
  DesignBound three;
  ASSERT_TRUE(EvaluateDesign(truth, plan, core::ModelType::kQuadratic, 0.0005,
                             1e-3, &three)
                  .ok());
  EXPECT_EQ(three.num_unknowns, 27 + 4);
  EXPECT_EQ(three.rank, three.num_unknowns);
  EXPECT_GT(three.quadratic_sd, 0.0);
}

}  // namespace
}  // namespace probecal::sim
