#include "probecal/calibration/report.h"

#include <cstdarg>
#include <cstdio>

namespace probecal {
namespace {

void Append(std::string* out, const char* fmt, ...) {
  char buffer[512];
  va_list args;
  va_start(args, fmt);
  std::vsnprintf(buffer, sizeof buffer, fmt, args);
  va_end(args);
  *out += buffer;
}

}  // namespace

std::string FormatCalibrationReport(const CalibrationResult& r) {
  std::string out;
  if (!r.determined) {
    Append(&out,
           "!! WARNING: %zu quantit%s NOT DETERMINED by these data "
           "(docs/physics.md P1-P4).\n"
           "!! Do not use them: the scan plan cannot fix them at this noise "
           "level.\n",
           r.undetermined.size(),
           r.undetermined.size() == 1 ? "y is" : "ies are");
    for (const Undetermined& u : r.undetermined) {
      Append(&out, "!!   %-18s %s\n", u.quantity.c_str(), u.reason.c_str());
    }
    out += "\n";
  }
  Append(&out, "model          %s\n", core::ModelName(r.model));
  Append(&out, "sphere radius  %.6f mm (given)\n", r.sphere_radius);
  Append(&out, "tip radius     %.6f mm  sd %.3f um\n", r.tip_radius,
         r.tip_radius_sd * 1e3);
  Append(&out,
         "sphere centre  (%.6f, %.6f, %.6f) mm  sd (%.3f, %.3f, %.3f) um\n",
         r.sphere_center(0), r.sphere_center(1), r.sphere_center(2),
         r.sphere_center_sd(0) * 1e3, r.sphere_center_sd(1) * 1e3,
         r.sphere_center_sd(2) * 1e3);
  out += "matrix A (probe -> machine; columns = probe axes)      sd\n";
  for (int i = 0; i < 3; ++i) {
    Append(&out, "  [%12.8f %12.8f %12.8f]   [%.2e %.2e %.2e]\n",
           r.machine_from_probe(i, 0), r.machine_from_probe(i, 1),
           r.machine_from_probe(i, 2), r.matrix_sd(i, 0), r.matrix_sd(i, 1),
           r.matrix_sd(i, 2));
  }
  const char* names[3] = {"X", "Y", "Z"};
  for (int j = 0; j < 3; ++j) {
    Append(&out, "axis %s         (%.8f, %.8f, %.8f)  sd (%.1e, %.1e, %.1e)\n",
           names[j], r.unit_axes(0, j), r.unit_axes(1, j), r.unit_axes(2, j),
           r.unit_axes_sd(0, j), r.unit_axes_sd(1, j), r.unit_axes_sd(2, j));
  }
  for (std::size_t k = 1; k < r.offsets.size(); ++k) {
    Append(&out,
           "offset %zu       (%.6f, %.6f, %.6f) mm  sd (%.3f, %.3f, %.3f) um\n",
           k, r.offsets[k](0), r.offsets[k](1), r.offsets[k](2),
           r.offsets_sd[k](0) * 1e3, r.offsets_sd[k](1) * 1e3,
           r.offsets_sd[k](2) * 1e3);
  }
  Append(&out,
         "residuals      %zu points  rms %.4f um  max |e| %.4f um  form %.4f "
         "um\n",
         r.residuals.count, r.residuals.rms * 1e3, r.residuals.max_abs * 1e3,
         r.residuals.form * 1e3);
  Append(&out, "outliers       %zu\n", r.outliers.size());
  Append(&out,
         "identifiability  rank %d of %d unknowns, condition %.3g, residual "
         "sigma %.4f um, max |p| %.4f mm\n",
         r.rank, r.num_unknowns, r.condition_number, r.residual_sigma * 1e3,
         r.max_deflection);
  Append(&out, "determined     %s\n", r.determined ? "yes" : "NO");
  Append(&out, "solver         %s\n", r.summary.BriefReport().c_str());
  if (!r.summary.stages.empty()) {
    Append(&out, "progressive    %s, %zu stages\n",
           r.summary.progressive.c_str(), r.summary.stages.size());
    for (const StageSummary& st : r.summary.stages) {
      Append(&out,
             "  %7zu points  %5d iterations  %7d evaluations  %8.3f ms  cost "
             "%.6g\n",
             st.points, st.iterations, st.evaluations, st.seconds * 1e3,
             st.cost);
    }
  }
  return out;
}

}  // namespace probecal
