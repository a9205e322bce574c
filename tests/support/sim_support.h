// Helpers shared by the unit and simulation tests that simulate data sets.
#ifndef PROBECAL_TESTS_SUPPORT_SIM_SUPPORT_H_
#define PROBECAL_TESTS_SUPPORT_SIM_SUPPORT_H_

#include <gtest/gtest.h>

#include "probecal/calibration/calibration.h"
#include "probecal/simulation/simulate.h"

namespace probecal::test {

// sim::Simulate, failing the test (not aborting it) on an error.
inline Dataset SimulateOrDie(const sim::Truth& truth, const sim::ScanPlan& plan,
                             const sim::ErrorModel& errors = {}) {
  Dataset data;
  const Status status = sim::Simulate(truth, plan, errors, &data);
  EXPECT_TRUE(status.ok()) << status.message();
  return data;
}

// The truth as a calibration, for CramerRaoBound's `at`.
inline CalibrationResult AtTruth(const sim::Truth& truth) {
  CalibrationResult at;
  at.machine_from_probe = truth.machine_from_probe;
  at.tip_radius = truth.tip_radius;
  at.sphere_center = truth.sphere_center;
  at.offsets = truth.offset_in_machine;
  return at;
}

}  // namespace probecal::test

#endif  // PROBECAL_TESTS_SUPPORT_SIM_SUPPORT_H_
