#include "sphere_fit/common.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

namespace probecal {
namespace internal {

std::string FormatDouble(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%.6g", value);
  return buffer;
}

std::string FormatPoint(const Eigen::Vector3d& p) {
  return "(" + FormatDouble(p.x()) + ", " + FormatDouble(p.y()) + ", " +
         FormatDouble(p.z()) + ")";
}

std::string operator+(const Prefix& prefix, const std::string& message) {
  return std::string(prefix.caller) + ": " + message;
}

Status CheckCommon(const char* caller, const SphereFitOptions* options,
                   SphereFit* fit) {
  if (fit == nullptr) {
    return Status::InvalidArgument(std::string(caller) + ": fit is null");
  }
  std::string error;
  if (options != nullptr && !options->IsValid(&error)) {
    return Status::InvalidArgument(std::string(caller) +
                                   ": invalid options: " + error);
  }
  return Status::Ok();
}

void ResidualStats(const Eigen::Vector3d* points, std::size_t count,
                   const Eigen::Vector3d& shift, const Eigen::Vector3d& offset,
                   double radius, double* rms, double* max_abs) {
  double sum_r2 = 0.0;
  double max_r = 0.0;
  for (std::size_t i = 0; i < count; ++i) {
    const double r = ((points[i] - shift) - offset).norm() - radius;
    sum_r2 += r * r;
    max_r = std::max(max_r, std::abs(r));
  }
  *rms = std::sqrt(sum_r2 / static_cast<double>(count));
  *max_abs = max_r;
}

}  // namespace internal
}  // namespace probecal
