// The sphere fits' options and result (sphere_fit.h); the fits themselves
// are in src/sphere_fit/.
#include "probecal/sphere_fit.h"

#include <cmath>
#include <string>

#include "sphere_fit/common.h"

namespace probecal {

bool SphereFitOptions::IsValid(std::string* error) const {
  auto fail = [error](const std::string& message) {
    if (error != nullptr) *error = message;
    return false;
  };
  if (max_iterations < 1) {
    return fail("max_iterations must be >= 1, got " +
                std::to_string(max_iterations));
  }
  if (!std::isfinite(parameter_tolerance) || !(parameter_tolerance > 0.0) ||
      !(parameter_tolerance < 1.0)) {
    return fail("parameter_tolerance must be in (0, 1), got " +
                internal::FormatDouble(parameter_tolerance));
  }
  return true;
}

std::string SphereFit::BriefReport() const {
  using internal::FormatDouble;
  return "center " + internal::FormatPoint(center) + " mm, radius " +
         FormatDouble(radius) + " mm, rms " + FormatDouble(rms) +
         " mm, max |residual| " + FormatDouble(max_abs_residual) + " mm, " +
         std::to_string(iterations) + " iterations, " +
         (converged ? "converged" : "NOT converged");
}

}  // namespace probecal
