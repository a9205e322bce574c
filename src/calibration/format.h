// One number printf-formatted into a string, for the calibration's messages
// (the solver summary's stop reason, the undetermined reasons, input errors).
#ifndef PROBECAL_SRC_CALIBRATION_FORMAT_H_
#define PROBECAL_SRC_CALIBRATION_FORMAT_H_

#include <cstdio>
#include <limits>
#include <string>

namespace probecal::internal {

// `value` formatted by `fmt` (one double conversion), at most 63 characters.
inline std::string Format(const char* fmt, double value) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, fmt, value);
  return buffer;
}

// "p 0.0012", or "p < 1e-307" for a tail that underflowed (not "p 0").
inline std::string PValueText(double p) {
  if (p < std::numeric_limits<double>::min()) return "p < 1e-307";
  return Format("p %.2g", p);
}

}  // namespace probecal::internal

#endif  // PROBECAL_SRC_CALIBRATION_FORMAT_H_
