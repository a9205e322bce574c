// A calibration as the core's apply struct (io/core_calibration.h).
#include "probecal/io/core_calibration.h"

#include <gtest/gtest.h>

#include <cmath>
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
  EXPECT_TRUE(Same(Eigen::Matrix3d(calibration->machine_from_probe),
                   r.parameters.frame().machine_from_probe));
  EXPECT_TRUE(Same(calibration->tip_radius, r.parameters.frame().tip_radius));
  EXPECT_EQ(calibration->num_orientations, 3);
  for (int k = 0; k < 3; ++k) {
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

TEST(ToProbeCalibrationTest, RejectsAFramePerOrientation) {
  auto calibration = std::make_unique<FullProbeCalibration>();
  CalibrationResult r = Example(core::ModelType::kLinear, 2);
  r.parameters.frames.push_back(r.parameters.frame());
  EXPECT_EQ(ToProbeCalibration(r.parameters, calibration.get()).message(),
            "the calibration has 2 probe frames; the core holds one, shared "
            "by every orientation");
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
