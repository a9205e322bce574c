// Calibrations for the tests of the calibration's file forms (JSON, the
// core's struct, the C header), and bit-for-bit comparison of doubles.
#ifndef PROBECAL_TESTS_SUPPORT_CALIBRATION_EXAMPLE_H_
#define PROBECAL_TESTS_SUPPORT_CALIBRATION_EXAMPLE_H_

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cstddef>
#include <cstring>
#include <limits>

#include "probecal/calibration/calibration.h"
#include "probecal/core/probe_model.h"

namespace probecal::test {

// A calibration with every field set to a value that is awkward to print:
// thirds, tiny and huge magnitudes, a subnormal, a negative zero.
inline CalibrationResult Example(core::ModelType model, int num_orientations) {
  CalibrationResult r;
  CalibrationParameters& p = r.parameters;
  CalibrationUncertainty& u = r.uncertainty;
  ProbeFrame& frame = p.frame();
  FrameUncertainty& frame_sd = u.frame();
  p.model = model;
  switch (model) {
    case core::ModelType::kPaper5:
      frame.model_parameters = {0.99, 0.02, 0.05, 1.0 / 3.0, 0.03};
      break;
    case core::ModelType::kRigid:
      frame.model_parameters = {0.99, 0.01, -0.02, 0.03};
      break;
    case core::ModelType::kLinear:
      frame.model_parameters = {1.01,      -0.02, 0.05,   0.021, 0.99,
                                1.0 / 3.0, 0.06,  -0.034, 1.002};
      break;
  }
  EXPECT_EQ(core::MatrixFromParameters(model, frame.model_parameters.data(),
                                       &frame.machine_from_probe),
            core::CoreStatus::kOk);
  EXPECT_EQ(core::UnitAxes<double>(frame.machine_from_probe, &frame.unit_axes),
            core::CoreStatus::kOk);
  p.sphere_radius = 12.700000000000001;
  frame.tip_radius = 1.0 / 3.0;
  p.sphere_center = Eigen::Vector3d(312.5 + 1e-7, -148.25, -402.75);
  p.offsets.assign(1, Eigen::Vector3d::Zero());
  u.offsets_sd.assign(1, Eigen::Vector3d::Zero());
  for (int k = 1; k < num_orientations; ++k) {
    p.offsets.emplace_back(0.1 * k, -0.0, 1.0 / (k + 2));
    u.offsets_sd.emplace_back(1e-300 * k, 5e-324, 2e-6);
  }
  r.residuals.count = 1234;
  r.residuals.rms = 1.4726175493753638e-4;
  r.residuals.max_abs = std::numeric_limits<double>::max();
  r.residuals.form = 1e-17;
  frame_sd.tip_radius_sd = 1.4299421303062207e-05;
  u.sphere_center_sd = Eigen::Vector3d(1e-5, 2e-5, 3e-5);
  frame_sd.matrix_sd = Eigen::Matrix3d::Constant(1.0 / 7.0);
  frame_sd.matrix_sd(2, 1) = 6e-4;
  frame_sd.unit_axes_sd = Eigen::Matrix3d::Constant(2.0 / 7.0);
  r.residuals.sigma = 0.1;
  r.max_deflection = 0.3089037879787977;
  u.num_unknowns = 13;
  u.rank = 12;
  u.condition_number = 7.477879641129431e5;
  u.determined = false;
  u.undetermined = {{"matrix[0][1]", "sd 2 um > 1 um"},
                    {"tip_radius", "\"quoted\", \xC2\xB5m, tab\there"}};
  r.outliers = {3, 1233};
  r.summary.solver = SolverType::kSimplexGa;
  r.summary.progressive = ProgressiveOrder::kSpread;
  StageSummary stage;
  stage.points = 64;
  stage.iterations = 7;
  stage.evaluations = 1000;
  stage.seconds = 0.125;
  stage.cost = 1e-12;
  r.summary.stages = {stage, stage};
  r.summary.stages[1].points = 1234;
  r.summary.stages[1].iterations = -1;
  r.summary.start = StartKind::kClosedForm;
  r.summary.termination = TerminationType::kNoConvergence;
  r.summary.message = "line one\nline two";
  r.summary.iterations = 42;
  r.summary.evaluations = -1;
  r.summary.seconds = 0.011412988;
  r.summary.initial_cost = 6.766602425274239e-06;
  r.summary.final_cost = 6.766039633791631e-06;
  return r;
}

// Fills the model-adequacy fields of `r` (an Example with at least two
// orientations): breakdowns, a failed and a passed check, the loss and the
// noise as used, rms without outliers and the probe-noise bias.
inline void AddAdequacyExample(CalibrationResult* r) {
  r->residuals.rms_inliers = 1.25e-4;
  ModelAdequacy& a = r->adequacy;
  auto part = [](int id, std::size_t count, double mean, double rms,
                 double se, double depth_min, double depth_max) {
    ResidualBreakdown b;
    b.id = id;
    b.count = count;
    b.mean = mean;
    b.rms = rms;
    b.se = se;
    b.depth_min = depth_min;
    b.depth_max = depth_max;
    return b;
  };
  a.by_orientation = {part(0, 600, 1.0 / 3.0 * 1e-5, 1.4e-4, 6e-6, 0.05, 0.5),
                      part(1, 634, -2e-5, 1.5e-4, 5.9e-6, 0.1, 0.3)};
  a.by_depth = {part(0, 400, -1.4e-4, 2.8e-4, 8.2e-6, 0.095, 0.105),
                part(1, 434, 2.7e-4, 3.1e-4, 8.0e-6, 0.295, 0.305),
                part(2, 400, -1.4e-4, 2.9e-4, 8.1e-6, 0.495, 0.5)};
  a.by_group = {part(0, 617, 1e-6, 1.4e-4, 5.6e-6, 0.05, 0.3),
                part(7, 617, -1e-6, 1.5e-4, 6e-6, 0.1, 0.5)};
  AdequacyCheck failed;
  failed.check = "depth_means";
  failed.detail =
      "mean residual per depth band differs from 0 by 33 se: the probe is "
      "non-linear; use a non-linear model or one depth";
  failed.statistic = 1089.5;
  failed.p_value = 1e-200;
  failed.failed = true;
  AdequacyCheck passed;
  passed.check = "orientation_means";
  passed.detail = "mean residual per orientation";
  passed.statistic = 0.5;
  passed.p_value = 0.48;
  a.checks = {failed, passed};
  a.inadequacies = {failed};
  a.adequate = false;
  a.p_threshold = 5e-4;
  r->probe_noise_bias_sd = 2.25;
  r->summary.loss = LossType::kHuber;
  r->summary.loss_scale = 3.7e-4;
  r->summary.loss_scale_from_data = true;
  r->summary.excluded_points = 2;
  r->summary.noise_weighted = true;
  r->summary.noise.scale = 2e-4;
  r->summary.noise.probe = 0.0;
}

// Bit-for-bit equality of doubles (distinguishes -0 from 0).
inline bool Same(double a, double b) {
  return std::memcmp(&a, &b, sizeof(double)) == 0;
}

template <typename Derived>
inline bool Same(const Eigen::MatrixBase<Derived>& a,
                 const Eigen::MatrixBase<Derived>& b) {
  for (Eigen::Index i = 0; i < a.size(); ++i) {
    if (!Same(a.derived().data()[i], b.derived().data()[i])) return false;
  }
  return true;
}

}  // namespace probecal::test

#endif  // PROBECAL_TESTS_SUPPORT_CALIBRATION_EXAMPLE_H_
