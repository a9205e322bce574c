// Uses only the installed header-only core, built as firmware is.
#include <cstdio>

#include "probecal/core/core.h"

int main() {
  probecal::core::ProbeCalibration<float> cal;
  cal.SetIdentity();
  cal.tip_radius = 1.0f;
  probecal::core::Vector3<float> surface;
  const auto status = cal.SurfacePoint(
      probecal::core::Vector3<float>(0, 0, 10),
      probecal::core::Vector3<float>(0, 0, 0.05f), 0, 1e-3f, &surface);
  std::printf("consumer_core_only: z = %g\n", static_cast<double>(surface(2)));
  // Exact in float: 10 + 0.05 - 1 = 9.05 within rounding of 10.
  return status == probecal::core::CoreStatus::kOk && surface(2) > 9.0499f &&
                 surface(2) < 9.0501f
             ? 0
             : 1;
}
