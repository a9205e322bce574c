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

// sim::ObservablePlan with `points_per_circle` points a circle and a stem
// blocking the points within 30 degrees of -Z.
inline sim::ScanPlan ObservablePlanWithStem(int points_per_circle = 36) {
  sim::ScanPlan plan = sim::ObservablePlan();
  plan.points_per_circle = points_per_circle;
  plan.stem_half_angle_deg = 30.0;
  return plan;
}

// The paper's probe on a sphere away from the machine's origin, with a
// second head orientation.
inline sim::Truth TwoOrientationTruth() {
  sim::Truth truth = sim::PaperTruth();
  truth.sphere_center = Eigen::Vector3d(250, -120, -380);
  truth.offset_in_machine.push_back(Eigen::Vector3d(10, -5, 30));
  return truth;
}

}  // namespace probecal::test

#endif  // PROBECAL_TESTS_SUPPORT_SIM_SUPPORT_H_
