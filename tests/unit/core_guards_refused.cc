// Compiled (never linked) by the core_refuses_* tests of
// tests/unit/CMakeLists.txt, each of which passes only if the compiler stops
// at the core's #error for its configuration:
//   -ffast-math                        probecal/core/types.h
//   PROBECAL_FIRMWARE, Eigen included  probecal/core/ensure.h
//   first, no NDEBUG
#ifdef PROBECAL_TEST_EIGEN_FIRST
#include <Eigen/Core>
#endif

#include "probecal/core/core.h"

int main() {
  probecal::core::ProbeCalibration<float> calibration;
  calibration.SetIdentity();
  return calibration.Check() == probecal::core::CoreStatus::kOk ? 0 : 1;
}
