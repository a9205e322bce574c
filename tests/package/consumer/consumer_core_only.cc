// Uses only the installed header-only core, built as firmware is: a float
// calibration, checked once, applied to a double scale reading (the
// mixed-precision path).
#include <cstdio>

#include "probecal/core/core.h"

int main() {
  probecal::core::ProbeCalibration<float> cal;
  cal.SetIdentity();
  cal.tip_radius[0] = 1.0f;
  if (cal.Check() != probecal::core::CoreStatus::kOk) return 1;
  probecal::core::Vector3<double> surface;
  const auto status = cal.SurfacePointMixed(
      probecal::core::Vector3<double>(0, 0, 1500.0001),
      probecal::core::Vector3<float>(0, 0, 0.05f), 0, 1e-3f, &surface);
  std::printf("consumer_core_only: z = %.7f\n", surface(2));
  // 1500.0001 + 0.05 - 1 = 1499.0501, within float rounding of the
  // correction 0.05 - 1 (6e-8 mm); float alone would round 1500 by 6e-5 mm.
  return status == probecal::core::CoreStatus::kOk &&
                 surface(2) > 1499.0501 - 1e-6 && surface(2) < 1499.0501 + 1e-6
             ? 0
             : 1;
}
