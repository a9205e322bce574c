// A calibration as the core's apply struct (io/core_calibration.h).
#include "probecal/io/core_calibration.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstddef>
#include <memory>
#include <string>

#include "probecal/core/probe_model.h"
#include "support/calibration_example.h"

namespace probecal {
namespace {

using test::Example;
using test::Same;

TEST(ToProbeCalibrationTest, CopiesMatrixRadiusAndOffsets) {
  const CalibrationResult r = Example(core::ModelType::kRigid, 3);
  auto calibration = std::make_unique<FullProbeCalibration>();
  ASSERT_TRUE(ToProbeCalibration(r.parameters, calibration.get()).ok());
  EXPECT_EQ(calibration->num_orientations, 3);
  EXPECT_FALSE(calibration->has_quadratic);
  for (int k = 0; k < 3; ++k) {  // the shared frame in every orientation
    EXPECT_TRUE(Same(Eigen::Matrix3d(calibration->machine_from_probe[k]),
                     r.parameters.frame().machine_from_probe));
    EXPECT_TRUE(
        Same(calibration->tip_radius[k], r.parameters.frame().tip_radius));
    EXPECT_TRUE(Same(Eigen::Vector3d(calibration->offset_in_machine[k]),
                     r.parameters.offsets[k]));
  }
  // The tip centre through the core, as probecal apply computes it.
  Eigen::Vector3d tip;
  const Eigen::Vector3d s(1, 2, 3), p(0.1, -0.2, 0.05);
  ASSERT_EQ(calibration->TipCenter(s, p, 2, &tip), core::CoreStatus::kOk);
  const Eigen::Vector3d expected =
      s + r.parameters.frame().machine_from_probe * p + r.parameters.offsets[2];
  EXPECT_LT((tip - expected).norm(), 1e-12);
  EXPECT_EQ(calibration->TipCenter(s, p, 3, &tip),
            core::CoreStatus::kBadOrientation);
}

TEST(ToProbeCalibrationTest, RejectsUnusableCalibrations) {
  auto calibration = std::make_unique<FullProbeCalibration>();
  CalibrationResult r = Example(core::ModelType::kLinear, 2);
  r.parameters.offsets[0].x() = 1e-3;
  EXPECT_FALSE(ToProbeCalibration(r.parameters, calibration.get()).ok());
  r = Example(core::ModelType::kLinear, 2);
  r.parameters.frame().tip_radius = 0.0;
  EXPECT_FALSE(ToProbeCalibration(r.parameters, calibration.get()).ok());
  r = Example(core::ModelType::kLinear, 2);
  r.parameters.offsets.clear();
  EXPECT_FALSE(ToProbeCalibration(r.parameters, calibration.get()).ok());
  r = Example(core::ModelType::kLinear, 2);
  r.parameters.offsets.resize(kMaxCalibrationOrientations + 1,
                              Eigen::Vector3d::Zero());
  const Status status = ToProbeCalibration(r.parameters, calibration.get());
  EXPECT_FALSE(status.ok());
  EXPECT_NE(status.message().find("1025 head orientations"), std::string::npos)
      << status.message();
}

// Three orientations, each with its own matrix, tip radius and Q (a star
// stylus with a non-linear probe: the `tip` orientation model).
CalibrationParameters OwnFramesWithQuadraticTerms() {
  CalibrationParameters p = Example(core::ModelType::kLinear, 3).parameters;
  p.model = core::ModelType::kQuadratic;
  p.orientation_model = OrientationModel::kTip;
  p.frames.resize(3, p.frame());
  for (int k = 0; k < 3; ++k) {
    ProbeFrame& f = p.frames[static_cast<std::size_t>(k)];
    f.machine_from_probe =
        Eigen::AngleAxisd(0.5 * k, Eigen::Vector3d(0.2, 0.3, 1).normalized())
            .toRotationMatrix() *
        (1.0 + 0.01 * k);
    f.tip_radius = 0.5 + k;
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 6; ++j) f.quadratic(i, j) = 1e-2 * (k + 1) * (i - j);
    }
  }
  return p;
}

TEST(ToProbeCalibrationTest, CopiesAFrameAndQuadraticTermsPerOrientation) {
  const CalibrationParameters params = OwnFramesWithQuadraticTerms();
  auto calibration = std::make_unique<FullProbeCalibration>();
  ASSERT_TRUE(ToProbeCalibration(params, calibration.get()).ok());
  EXPECT_TRUE(calibration->has_quadratic);
  const Eigen::Vector3d s(100, -200, 300), p(0.3, -0.2, 0.4);
  for (int k = 0; k < 3; ++k) {
    const ProbeFrame& f = params.FrameOf(k);
    // tip = s + A_k p + Q_k m(p) + offset_k; surface one r_k back along d.
    const Eigen::Vector3d d = f.machine_from_probe * p +
                              f.quadratic * core::QuadraticTermsOf<double>(p);
    const Eigen::Vector3d tip_expected = s + d + params.offsets[k];
    const Eigen::Vector3d surface_expected =
        tip_expected - f.tip_radius * d.normalized();
    Eigen::Vector3d tip, surface;
    ASSERT_EQ(calibration->SurfacePoint(s, p, k, 1e-3, &surface, &tip),
              core::CoreStatus::kOk);
    // Rounding at 300 mm: a few 1e-14 mm.
    EXPECT_LT((tip - tip_expected).norm(), 1e-12) << k;
    EXPECT_LT((surface - surface_expected).norm(), 1e-12) << k;
  }
}

TEST(ToProbeCalibrationTest, RejectsAFrameCountNeitherOneNorPerOrientation) {
  auto calibration = std::make_unique<FullProbeCalibration>();
  CalibrationResult r = Example(core::ModelType::kLinear, 3);
  r.parameters.frames.push_back(r.parameters.frame());
  EXPECT_EQ(ToProbeCalibration(r.parameters, calibration.get()).message(),
            "the calibration has 2 probe frames for 3 orientations; it needs "
            "one shared frame or one per orientation");
}

TEST(ToProbeCalibrationTest, NamesTheOrientationWhoseFrameIsUnusable) {
  auto calibration = std::make_unique<FullProbeCalibration>();
  CalibrationParameters p = OwnFramesWithQuadraticTerms();
  p.frames[1].machine_from_probe(0, 0) = NAN;
  EXPECT_EQ(ToProbeCalibration(p, calibration.get()).message(),
            "orientation 1's matrix is not finite");
  p = OwnFramesWithQuadraticTerms();
  p.frames[2].tip_radius = -1;
  EXPECT_EQ(ToProbeCalibration(p, calibration.get()).message(),
            "orientation 2's tip radius is not a positive number");
  p = OwnFramesWithQuadraticTerms();
  p.frames[2].quadratic(1, 4) = INFINITY;
  EXPECT_EQ(ToProbeCalibration(p, calibration.get()).message(),
            "orientation 2's quadratic terms are not finite");
  // Second-order terms the model does not have would be silently dropped.
  p = OwnFramesWithQuadraticTerms();
  p.model = core::ModelType::kLinear;
  EXPECT_EQ(ToProbeCalibration(p, calibration.get()).message(),
            "orientation 0's quadratic terms are not zero, but the model "
            "(linear) has none");
}

TEST(ToProbeCalibrationTest, RejectsNonFiniteAndSingularValues) {
  auto calibration = std::make_unique<FullProbeCalibration>();
  CalibrationResult r = Example(core::ModelType::kLinear, 3);
  r.parameters.frame().machine_from_probe(1, 2) = NAN;
  EXPECT_EQ(ToProbeCalibration(r.parameters, calibration.get()).message(),
            "the calibration matrix is not finite");
  r = Example(core::ModelType::kLinear, 3);
  r.parameters.frame().tip_radius = INFINITY;
  EXPECT_EQ(ToProbeCalibration(r.parameters, calibration.get()).message(),
            "the calibration's tip radius is not a positive number");
  r = Example(core::ModelType::kLinear, 3);
  r.parameters.frame().machine_from_probe.col(2).setZero();
  EXPECT_EQ(ToProbeCalibration(r.parameters, calibration.get()).message(),
            "the calibration matrix is singular (determinant 0)");
  r = Example(core::ModelType::kLinear, 3);
  r.parameters.offsets[2].y() = NAN;
  EXPECT_EQ(ToProbeCalibration(r.parameters, calibration.get()).message(),
            "the offset of orientation 2 is not finite");
  EXPECT_EQ(ToProbeCalibration(Example(core::ModelType::kLinear, 3).parameters,
                               nullptr)
                .code(),
            StatusCode::kInvalidArgument);
}

TEST(CheckApplicableTest, NamesTheCapacity) {
  CalibrationResult r = Example(core::ModelType::kRigid, 4);
  EXPECT_TRUE(internal::CheckApplicable(r.parameters, 4, "at most").ok());
  EXPECT_EQ(internal::CheckApplicable(r.parameters, 3, "this holds at most")
                .message(),
            "the calibration has 4 head orientations; this holds at most 3");
}

}  // namespace
}  // namespace probecal
