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
  const CalibrationParameters& p = r.parameters;
  const CalibrationUncertainty& u = r.uncertainty;
  std::string out;
  if (!u.determined) {
    Append(&out,
           "!! WARNING: %zu quantit%s NOT DETERMINED by these data "
           "(docs/physics.md P1-P4).\n"
           "!! Do not use them: the scan plan cannot fix them at this noise "
           "level.\n",
           u.undetermined.size(),
           u.undetermined.size() == 1 ? "y is" : "ies are");
    for (const Undetermined& q : u.undetermined) {
      Append(&out, "!!   %-18s %s\n", q.quantity.c_str(), q.reason.c_str());
    }
    out += "\n";
  }
  const ProbeFrame& frame = p.frame();
  const FrameUncertainty& frame_sd = u.frame();
  Append(&out, "model          %s\n", core::ModelName(p.model));
  Append(&out, "sphere radius  %.6f mm (given)\n", p.sphere_radius);
  Append(&out, "tip radius     %.6f mm  sd %.3f um\n", frame.tip_radius,
         frame_sd.tip_radius_sd * 1e3);
  Append(&out,
         "sphere centre  (%.6f, %.6f, %.6f) mm  sd (%.3f, %.3f, %.3f) um\n",
         p.sphere_center(0), p.sphere_center(1), p.sphere_center(2),
         u.sphere_center_sd(0) * 1e3, u.sphere_center_sd(1) * 1e3,
         u.sphere_center_sd(2) * 1e3);
  out += "matrix A (probe -> machine; columns = probe axes)      sd\n";
  for (int i = 0; i < 3; ++i) {
    Append(&out, "  [%12.8f %12.8f %12.8f]   [%.2e %.2e %.2e]\n",
           frame.machine_from_probe(i, 0), frame.machine_from_probe(i, 1),
           frame.machine_from_probe(i, 2), frame_sd.matrix_sd(i, 0),
           frame_sd.matrix_sd(i, 1), frame_sd.matrix_sd(i, 2));
  }
  const char* names[3] = {"X", "Y", "Z"};
  for (int j = 0; j < 3; ++j) {
    Append(&out, "axis %s         (%.8f, %.8f, %.8f)  sd (%.1e, %.1e, %.1e)\n",
           names[j], frame.unit_axes(0, j), frame.unit_axes(1, j),
           frame.unit_axes(2, j), frame_sd.unit_axes_sd(0, j),
           frame_sd.unit_axes_sd(1, j), frame_sd.unit_axes_sd(2, j));
  }
  for (std::size_t k = 1; k < p.offsets.size(); ++k) {
    Append(&out,
           "offset %zu       (%.6f, %.6f, %.6f) mm  sd (%.3f, %.3f, %.3f) um\n",
           k, p.offsets[k](0), p.offsets[k](1), p.offsets[k](2),
           u.offsets_sd[k](0) * 1e3, u.offsets_sd[k](1) * 1e3,
           u.offsets_sd[k](2) * 1e3);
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
         u.rank, u.num_unknowns, u.condition_number, r.residuals.sigma * 1e3,
         r.max_deflection);
  Append(&out, "determined     %s\n", u.determined ? "yes" : "NO");
  Append(&out, "solver         %s\n", r.summary.BriefReport().c_str());
  if (!r.summary.stages.empty()) {
    Append(&out, "progressive    %s, %zu stages\n",
           ProgressiveOrderName(r.summary.progressive),
           r.summary.stages.size());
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
