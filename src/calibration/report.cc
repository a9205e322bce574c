#include "probecal/calibration/report.h"

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstddef>
#include <cstdio>
#include <optional>
#include <string>
#include <vector>

#include "calibration/format.h"
#include "probecal/core/probe_model.h"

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

// A given noise in um, or "not given".
std::string NoiseText(const std::optional<double>& mm) {
  if (!mm.has_value()) return "not given";
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.4f um", *mm * 1e3);
  return buffer;
}

// The loud block when the model does not fit (docs/adequacy.md): each failed
// check with its detail (what was tested, the likely cause and the remedy).
void AppendInadequacies(const ModelAdequacy& a, std::string* out) {
  Append(out,
         "!! WARNING: the model does not fit these data: %zu of %zu checks "
         "failed (p below %.2g, docs/adequacy.md).\n"
         "!! The estimates and their sds describe a probe these data do not "
         "show.\n",
         a.inadequacies.size(), a.checks.size(), a.p_threshold);
  for (const AdequacyCheck& c : a.inadequacies) {
    Append(out, "!!   %-18s %s  ", c.check.c_str(),
           internal::PValueText(c.p_value).c_str());
    *out += c.detail + "\n";
  }
  *out += "\n";
}

// Mean residuals of one breakdown, with their standard errors.
void AppendBreakdowns(const char* title,
                      const std::vector<ResidualBreakdown>& parts,
                      bool depth, std::string* out) {
  for (const ResidualBreakdown& b : parts) {
    std::string label;
    if (depth) {
      char buffer[64];
      std::snprintf(buffer, sizeof buffer, "|p| %.3f-%.3f mm", b.depth_min,
                    b.depth_max);
      label = buffer;
    } else {
      label = std::string(title) + " " + std::to_string(b.id);
    }
    Append(out,
           "  %-22s mean %+8.4f um  se %.4f um  rms %.4f um  %zu points\n",
           label.c_str(), b.mean * 1e3, b.se * 1e3, b.rms * 1e3, b.count);
  }
}

// A 3x3 matrix and its sds, one row a line.
void AppendMatrix(const char* title, const Eigen::Matrix3d& m,
                  const Eigen::Matrix3d& sd, std::string* out) {
  Append(out, "%s      sd\n", title);
  for (int i = 0; i < 3; ++i) {
    Append(out, "  [%12.8f %12.8f %12.8f]   [%.2e %.2e %.2e]\n", m(i, 0),
           m(i, 1), m(i, 2), sd(i, 0), sd(i, 1), sd(i, 2));
  }
}

// The quadratic terms as entries (mm^-1, rows machine x, y, z; columns in
// m(p)'s order) with their sds, and their largest effect at the data's
// largest deflection; each line after `indent`.
void AppendQuadratic(const ProbeFrame& frame, const FrameUncertainty& sd,
                     double max_deflection, const char* indent,
                     std::string* out) {
  Append(out,
         "%squadratic Q (mm^-1; columns px^2 py^2 pz^2 px.py px.pz py.pz), "
         "largest effect %.4f um at |p| %.4f mm\n",
         indent, LargestQuadraticEffect(frame, max_deflection) * 1e3,
         max_deflection);
  for (int i = 0; i < 3; ++i) {
    *out += indent;
    *out += " ";
    for (int j = 0; j < 6; ++j) Append(out, " %+.3e", frame.quadratic(i, j));
    *out += "   sd";
    for (int j = 0; j < 6; ++j) Append(out, " %.1e", sd.quadratic_sd(i, j));
    *out += "\n";
  }
}

// Orientations 1.. with their own frames (the top lines are orientation 0's).
void AppendOrientationFrames(const CalibrationResult& r, std::string* out) {
  const CalibrationParameters& p = r.parameters;
  const CalibrationUncertainty& u = r.uncertainty;
  for (std::size_t k = 1; k < p.frames.size(); ++k) {
    const ProbeFrame& frame = p.frames[k];
    const FrameUncertainty& sd =
        k < u.frames.size() ? u.frames[k] : u.frames[0];
    Append(out, "orientation %zu\n", k);
    if (HasTipPerOrientation(p.orientation_model)) {
      Append(out, "  tip radius   %.6f mm  sd %.3f um\n", frame.tip_radius,
             sd.tip_radius_sd * 1e3);
    }
    AppendMatrix("  matrix A", frame.machine_from_probe, sd.matrix_sd, out);
    if (core::HasQuadratic(p.model)) {
      AppendQuadratic(frame, sd, r.max_deflection, "  ", out);
    }
  }
}

// `--model auto`'s comparison, the chosen candidate starred.
void AppendModelSelection(const ModelSelection& s, std::string* out) {
  Append(out, "model selection  %s\n", s.criterion.c_str());
  *out += "    candidate          unknowns  sigma um         BIC  adequate  "
          "determined\n";
  for (std::size_t i = 0; i < s.candidates.size(); ++i) {
    const ModelCandidate& c = s.candidates[i];
    const std::string name = std::string(core::ModelName(c.model)) + "/" +
                             OrientationModelName(c.orientations);
    const char* mark = static_cast<int>(i) == s.chosen ? "*" : " ";
    if (!c.solved) {
      Append(out, "  %s %-18s not solved: ", mark, name.c_str());
      *out += c.message + "\n";
      continue;
    }
    Append(out, "  %s %-18s %8d  %8.4f  %10.1f  %-8s  %s\n", mark,
           name.c_str(), c.unknowns, c.sigma * 1e3, c.criterion,
           c.adequate ? "yes" : "NO", c.determined ? "yes" : "NO");
  }
}

}  // namespace

double LargestQuadraticEffect(const ProbeFrame& frame, double deflection) {
  // A Fibonacci lattice: kDirections points evenly spread on the sphere.
  constexpr int kDirections = 4096;
  constexpr double kPi = 3.14159265358979323846;
  const double golden_angle = kPi * (3.0 - std::sqrt(5.0));
  double largest = 0.0;
  for (int i = 0; i < kDirections; ++i) {
    const double z = 1.0 - (2.0 * i + 1.0) / kDirections;
    const double radius = std::sqrt(1.0 - z * z);
    const double phi = golden_angle * i;
    const Eigen::Vector3d u(radius * std::cos(phi), radius * std::sin(phi), z);
    const Eigen::Vector3d effect =
        frame.quadratic * core::QuadraticTermsOf<double>(u);
    largest = std::max(largest, effect.norm());
  }
  return largest * deflection * deflection;
}

std::string FormatCalibrationReport(const CalibrationResult& r) {
  const CalibrationParameters& p = r.parameters;
  const CalibrationUncertainty& u = r.uncertainty;
  std::string out;
  if (!r.adequacy.adequate) AppendInadequacies(r.adequacy, &out);
  if (!u.determined) {
    Append(&out,
           "!! WARNING: %zu quantit%s NOT DETERMINED by these data "
           "(docs/physics.md P1-P4).\n",
           u.undetermined.size(),
           u.undetermined.size() == 1 ? "y is" : "ies are");
    // Outliers left in a plain least-squares fit inflate the residual sigma
    // the sds are scaled by: then the plan is not to blame.
    if (r.summary.loss == LossType::kNone && !r.outliers.empty() &&
        r.summary.excluded_points == 0) {
      Append(&out,
             "!! %zu outlier%s (%.2g%%) inflate%s the residual sigma: use "
             "--loss huber or --exclude-outliers.\n",
             r.outliers.size(), r.outliers.size() == 1 ? "" : "s",
             100.0 * static_cast<double>(r.outliers.size()) /
                 static_cast<double>(std::max<std::size_t>(
                     r.residuals.count, 1)),
             r.outliers.size() == 1 ? "s" : "");
    } else {
      out +=
          "!! Do not use them: the scan plan cannot fix them at this noise "
          "level.\n";
    }
    for (const Undetermined& q : u.undetermined) {
      Append(&out, "!!   %-18s %s\n", q.quantity.c_str(), q.reason.c_str());
    }
    out += "\n";
  }
  const ProbeFrame& frame = p.frame();
  const FrameUncertainty& frame_sd = u.frame();
  Append(&out, "model          %s\n", core::ModelName(p.model));
  const bool per_orientation = p.frames.size() > 1;
  if (p.orientation_model != OrientationModel::kOffset) {
    Append(&out, "orientations   %s: %s; the lines below up to the offsets are "
                 "orientation 0's\n",
           OrientationModelName(p.orientation_model),
           HasTipPerOrientation(p.orientation_model)
               ? "each its own frame, tip radius and offset"
               : "each its own frame and offset, one tip radius");
  }
  Append(&out, "sphere radius  %.6f mm (given)\n", p.sphere_radius);
  Append(&out, "tip radius     %.6f mm  sd %.3f um\n", frame.tip_radius,
         frame_sd.tip_radius_sd * 1e3);
  Append(&out,
         "sphere centre  (%.6f, %.6f, %.6f) mm  sd (%.3f, %.3f, %.3f) um\n",
         p.sphere_center(0), p.sphere_center(1), p.sphere_center(2),
         u.sphere_center_sd(0) * 1e3, u.sphere_center_sd(1) * 1e3,
         u.sphere_center_sd(2) * 1e3);
  AppendMatrix("matrix A (probe -> machine; columns = probe axes)",
               frame.machine_from_probe, frame_sd.matrix_sd, &out);
  const char* names[3] = {"X", "Y", "Z"};
  for (int j = 0; j < 3; ++j) {
    Append(&out, "axis %s         (%.8f, %.8f, %.8f)  sd (%.1e, %.1e, %.1e)\n",
           names[j], frame.unit_axes(0, j), frame.unit_axes(1, j),
           frame.unit_axes(2, j), frame_sd.unit_axes_sd(0, j),
           frame_sd.unit_axes_sd(1, j), frame_sd.unit_axes_sd(2, j));
  }
  if (core::HasQuadratic(p.model)) {
    AppendQuadratic(frame, frame_sd, r.max_deflection, "", &out);
  }
  for (std::size_t k = 1; k < p.offsets.size(); ++k) {
    Append(&out,
           "offset %zu       (%.6f, %.6f, %.6f) mm  sd (%.3f, %.3f, %.3f) um\n",
           k, p.offsets[k](0), p.offsets[k](1), p.offsets[k](2),
           u.offsets_sd[k](0) * 1e3, u.offsets_sd[k](1) * 1e3,
           u.offsets_sd[k](2) * 1e3);
  }
  if (per_orientation) AppendOrientationFrames(r, &out);
  Append(&out,
         "residuals      %zu points  rms %.4f um  max |e| %.4f um  form %.4f "
         "um\n",
         r.residuals.count, r.residuals.rms * 1e3, r.residuals.max_abs * 1e3,
         r.residuals.form * 1e3);
  if (!r.outliers.empty()) {
    Append(&out, "               rms without outliers %.4f um\n",
           r.residuals.rms_inliers * 1e3);
  }
  Append(&out, "outliers       %zu\n", r.outliers.size());
  if (r.summary.excluded_points > 0) {
    Append(&out, "excluded       %zu points left out of the fit\n",
           r.summary.excluded_points);
  }
  const ModelAdequacy& a = r.adequacy;
  if (a.by_orientation.size() > 1 || !a.by_depth.empty()) {
    out += "mean residual by part of the data (se: its standard error)\n";
    if (a.by_orientation.size() > 1) {
      AppendBreakdowns("orientation", a.by_orientation, false, &out);
    }
    AppendBreakdowns("depth", a.by_depth, true, &out);
  }
  if (!a.checks.empty()) {
    Append(&out, "model fit      %s: %zu of %zu checks failed (p below %.2g)\n",
           a.adequate ? "yes" : "NO", a.inadequacies.size(), a.checks.size(),
           a.p_threshold);
  }
  if (r.summary.loss != LossType::kNone) {
    Append(&out, "loss           %s, scale %.4f um (%s)\n",
           LossTypeName(r.summary.loss), r.summary.loss_scale * 1e3,
           r.summary.loss_scale_from_data
               ? r.summary.loss == LossType::kHuber
                     ? "from the data: 1.345 robust sigmas"
                     : "from the data: 2.385 robust sigmas"
               : "given");
  }
  if (r.summary.noise_weighted) {
    const NoiseOptions& n = r.summary.noise;
    Append(&out,
           "noise          scale %s, probe %s (1 sigma per axis): "
           "residuals weighted by their predicted sd\n",
           NoiseText(n.scale).c_str(), NoiseText(n.probe).c_str());
  }
  if (r.probe_noise_bias_sd > 1.0) {
    Append(&out,
           "!! probe-reading noise may bias the matrix by up to %.2g sd at "
           "this many points: give --probe-noise and --scale-noise\n",
           r.probe_noise_bias_sd);
  }
  Append(&out,
         "identifiability  rank %d of %d unknowns, condition %.3g, residual "
         "sigma %.4f um, max |p| %.4f mm\n",
         u.rank, u.num_unknowns, u.condition_number, r.residuals.sigma * 1e3,
         r.max_deflection);
  Append(&out, "determined     %s\n", u.determined ? "yes" : "NO");
  if (r.model_selection.used) AppendModelSelection(r.model_selection, &out);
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
