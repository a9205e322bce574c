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
  ASSERT_TRUE(ToProbeCalibration(r, calibration.get()).ok());
  EXPECT_TRUE(Same(Eigen::Matrix3d(calibration->machine_from_probe),
                   r.machine_from_probe));
  EXPECT_TRUE(Same(calibration->tip_radius, r.tip_radius));
  EXPECT_EQ(calibration->num_orientations, 3);
  for (int k = 0; k < 3; ++k) {
    EXPECT_TRUE(
        Same(Eigen::Vector3d(calibration->offset_in_machine[k]), r.offsets[k]));
  }
  // The tip centre through the core, as probecal apply computes it.
  Eigen::Vector3d tip;
  const Eigen::Vector3d s(1, 2, 3), p(0.1, -0.2, 0.05);
  ASSERT_EQ(calibration->TipCenter(s, p, 2, &tip), core::CoreStatus::kOk);
  const Eigen::Vector3d expected = s + r.machine_from_probe * p + r.offsets[2];
  EXPECT_LT((tip - expected).norm(), 1e-12);
  EXPECT_EQ(calibration->TipCenter(s, p, 3, &tip),
            core::CoreStatus::kBadOrientation);
}

TEST(ToProbeCalibrationTest, RejectsUnusableCalibrations) {
  auto calibration = std::make_unique<FullProbeCalibration>();
  CalibrationResult r = Example(core::ModelType::kLinear, 2);
  r.offsets[0].x() = 1e-3;
  EXPECT_FALSE(ToProbeCalibration(r, calibration.get()).ok());
  r = Example(core::ModelType::kLinear, 2);
  r.tip_radius = 0.0;
  EXPECT_FALSE(ToProbeCalibration(r, calibration.get()).ok());
  r = Example(core::ModelType::kLinear, 2);
  r.offsets.clear();
  EXPECT_FALSE(ToProbeCalibration(r, calibration.get()).ok());
  r = Example(core::ModelType::kLinear, 2);
  r.offsets.resize(kMaxCalibrationOrientations + 1, Eigen::Vector3d::Zero());
  const Status status = ToProbeCalibration(r, calibration.get());
  EXPECT_FALSE(status.ok());
  EXPECT_NE(status.message().find("1025 head orientations"), std::string::npos)
      << status.message();
}

TEST(ToProbeCalibrationTest, RejectsNonFiniteValues) {
  auto calibration = std::make_unique<FullProbeCalibration>();
  CalibrationResult r = Example(core::ModelType::kLinear, 3);
  r.machine_from_probe(1, 2) = NAN;
  EXPECT_EQ(ToProbeCalibration(r, calibration.get()).message(),
            "the calibration matrix is not finite");
  r = Example(core::ModelType::kLinear, 3);
  r.tip_radius = INFINITY;
  EXPECT_EQ(ToProbeCalibration(r, calibration.get()).message(),
            "the calibration's tip radius is not a positive number");
  r = Example(core::ModelType::kLinear, 3);
  r.offsets[2].y() = NAN;
  EXPECT_EQ(ToProbeCalibration(r, calibration.get()).message(),
            "the offset of orientation 2 is not finite");
  EXPECT_EQ(
      ToProbeCalibration(Example(core::ModelType::kLinear, 3), nullptr).code(),
      StatusCode::kInvalidArgument);
}

TEST(CheckApplicableTest, NamesTheCapacity) {
  CalibrationResult r = Example(core::ModelType::kRigid, 4);
  EXPECT_TRUE(internal::CheckApplicable(r, 4, "at most").ok());
  EXPECT_EQ(internal::CheckApplicable(r, 3, "this holds at most").message(),
            "the calibration has 4 head orientations; this holds at most 3");
}

}  // namespace
}  // namespace probecal
