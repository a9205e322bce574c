// The 13 quantities the simulation tests compare over trials: the matrix
// entries (row-major), the tip radius and the sphere center, as estimates
// and as reported standard deviations.
#ifndef PROBECAL_TESTS_SUPPORT_FRAME_QUANTITIES_H_
#define PROBECAL_TESTS_SUPPORT_FRAME_QUANTITIES_H_

#include <Eigen/Core>

#include "probecal/calibration/calibration.h"

namespace probecal::test {

inline constexpr int kNumFrameQuantities = 13;
using FrameValues = Eigen::Matrix<double, kNumFrameQuantities, 1>;

inline FrameValues Estimates(const CalibrationParameters& p) {
  FrameValues out;
  for (int e = 0; e < 9; ++e) {
    out(e) = p.frame().machine_from_probe(e / 3, e % 3);
  }
  out(9) = p.frame().tip_radius;
  out.tail<3>() = p.sphere_center;
  return out;
}

inline FrameValues StandardDeviations(const CalibrationUncertainty& u) {
  FrameValues out;
  for (int e = 0; e < 9; ++e) out(e) = u.frame().matrix_sd(e / 3, e % 3);
  out(9) = u.frame().tip_radius_sd;
  out.tail<3>() = u.sphere_center_sd;
  return out;
}

}  // namespace probecal::test

#endif  // PROBECAL_TESTS_SUPPORT_FRAME_QUANTITIES_H_
