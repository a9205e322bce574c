// One number printf-formatted into a string, for the calibration's messages
// (the solver summary's stop reason, the undetermined reasons, input errors).
#ifndef PROBECAL_SRC_CALIBRATION_FORMAT_H_
#define PROBECAL_SRC_CALIBRATION_FORMAT_H_

#include <cstdio>
#include <string>

namespace probecal::internal {

// `value` formatted by `fmt` (one double conversion), at most 63 characters.
inline std::string Format(const char* fmt, double value) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, fmt, value);
  return buffer;
}

}  // namespace probecal::internal

#endif  // PROBECAL_SRC_CALIBRATION_FORMAT_H_
