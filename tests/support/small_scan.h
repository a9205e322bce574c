// A small simulated scan and its calibration, for the tests of the
// evaluation of a calibration and of the SVG report.
#ifndef PROBECAL_TESTS_SUPPORT_SMALL_SCAN_H_
#define PROBECAL_TESTS_SUPPORT_SMALL_SCAN_H_

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cstdint>

#include "probecal/calibration/calibration.h"
#include "probecal/dataset.h"
#include "probecal/simulation/simulate.h"

namespace probecal::test {

// Five circles at two depths and two head orientations: 20 groups, every
// unknown of the linear model determined.
inline sim::ScanPlan SmallPlan() {
  sim::ScanPlan plan = sim::ObservablePlan();
  plan.points_per_circle = 24;
  return plan;
}

inline sim::Truth SmallTruth() {
  sim::Truth truth;
  truth.sphere_center = Eigen::Vector3d(250.0, -120.0, -380.0);
  truth.machine_from_probe << 1.01, 0.02, -0.01, -0.015, 0.99, 0.03, 0.01,
      -0.02, 1.005;
  truth.offset_in_machine.push_back(Eigen::Vector3d(12.0, -3.0, 40.0));
  return truth;
}

// The plan on the truth, with scale noise `noise_mm` (seed `seed`).
inline Dataset Simulated(std::uint64_t seed, double noise_mm) {
  sim::ErrorModel errors;
  errors.seed = seed;
  errors.scale_noise_mm = noise_mm;
  Dataset data;
  const Status status = sim::Simulate(SmallTruth(), SmallPlan(), errors, &data);
  EXPECT_TRUE(status.ok()) << status.message();
  return data;
}

// The linear model calibrated on `data`, failing the test on an error.
inline CalibrationResult CalibrateOrFail(const Dataset& data) {
  CalibrationOptions options;
  options.sphere_radius = SmallTruth().sphere_radius;
  CalibrationResult result;
  const Status status = Calibrate(data, options, &result);
  EXPECT_TRUE(status.ok()) << status.message();
  return result;
}

}  // namespace probecal::test

#endif  // PROBECAL_TESTS_SUPPORT_SMALL_SCAN_H_
