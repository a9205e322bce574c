#include "probecal/simulation/design_study.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

namespace probecal {
namespace sim {
namespace {

bool Fail(std::string* error, const std::string& message) {
  if (error != nullptr) *error = message;
  return false;
}

// CramerRaoBound's reason for a quantity in a rank-deficient direction.
bool IsRankDeficientReason(const std::string& reason) {
  return reason.find("rank-deficient") != std::string::npos;
}

std::string ListText(const std::vector<double>& values, const char* empty) {
  if (values.empty()) return empty;
  std::string text;
  char buffer[32];
  for (std::size_t i = 0; i < values.size(); ++i) {
    std::snprintf(buffer, sizeof buffer, "%g", values[i]);
    if (i > 0) text += ", ";
    text += buffer;
  }
  return text;
}

std::string SdText(double value, double unit, Determination determination,
                   const char* format) {
  if (determination == Determination::kRankDeficient) return "undetermined";
  char buffer[48];
  std::snprintf(buffer, sizeof buffer, format, value * unit);
  return buffer;
}

// A per-orientation quantity's name without its "orientations[k]." prefix.
std::string WithoutOrientation(const std::string& quantity) {
  const std::string prefix = "orientations[";
  if (quantity.rfind(prefix, 0) != 0) return quantity;
  const std::size_t dot = quantity.find("].");
  return dot == std::string::npos ? quantity : quantity.substr(dot + 2);
}

bool IsTipRadiusQuantity(const std::string& quantity) {
  return WithoutOrientation(quantity) == "tip_radius";
}

}  // namespace

double NoiseAlongNormal(double scale_noise_mm, double probe_noise_mm) {
  return std::hypot(scale_noise_mm, probe_noise_mm);
}

bool IsFrameQuantity(const std::string& quantity) {
  const std::string name = WithoutOrientation(quantity);
  return name.rfind("matrix[", 0) == 0 || name.rfind("axes.", 0) == 0 ||
         name.rfind("quadratic[", 0) == 0;
}

const char* DeterminationName(Determination determination) {
  switch (determination) {
    case Determination::kDetermined:
      return "determined";
    case Determination::kAboveThreshold:
      return "sd above threshold";
    case Determination::kRankDeficient:
      return "rank-deficient";
  }
  return "?";
}

CalibrationParameters ParametersAtTruth(const Truth& truth,
                                        core::ModelType model,
                                        OrientationModel orientations) {
  CalibrationParameters at;
  at.model = model;
  at.orientation_model = orientations;
  at.sphere_radius = truth.sphere_radius;
  at.sphere_center = truth.sphere_center;
  at.offsets = truth.offset_in_machine;
  const int num_frames =
      HasFramePerOrientation(orientations) ? truth.NumOrientations() : 1;
  at.frames.assign(static_cast<std::size_t>(num_frames), ProbeFrame());
  for (int k = 0; k < num_frames; ++k) {
    at.frames[static_cast<std::size_t>(k)] =
        ProbeFrameAtTruth(truth.FrameOf(k), model);
  }
  return at;
}

ProbeFrame ProbeFrameAtTruth(const TruthFrame& truth, core::ModelType model) {
  ProbeFrame frame;
  frame.machine_from_probe = truth.machine_from_probe;
  frame.quadratic = truth.quadratic;
  frame.tip_radius = truth.tip_radius;
  core::UnitAxes<double>(frame.machine_from_probe, &frame.unit_axes);
  double params[core::kMaxModelParameters] = {};
  const core::CoreStatus status =
      core::HasQuadratic(model)
          ? core::ParametersFromFrame<double>(model, frame.machine_from_probe,
                                              frame.quadratic, params)
          : core::ParametersFromMatrix<double>(model, frame.machine_from_probe,
                                               params);
  if (status == core::CoreStatus::kOk) {
    frame.model_parameters.assign(params, params + core::NumParameters(model));
  }
  return frame;
}

Status EvaluateDesign(const Truth& truth, const ScanPlan& plan,
                      core::ModelType model, double sigma_mm,
                      double undetermined_threshold, DesignBound* out) {
  return EvaluateDesign(truth, plan, model, OrientationModel::kOffset,
                        sigma_mm, undetermined_threshold, out);
}

Status EvaluateDesign(const Truth& truth, const ScanPlan& plan,
                      core::ModelType model, OrientationModel orientations,
                      double sigma_mm, double undetermined_threshold,
                      DesignBound* out) {
  Dataset data;
  Status status = Simulate(truth, plan, ErrorModel(), &data);
  if (!status.ok()) return status;
  CalibrationOptions options;
  options.model = model;
  options.orientations = orientations;
  options.sphere_radius = truth.sphere_radius;
  options.identifiability.undetermined_threshold = undetermined_threshold;
  std::string error;
  if (!options.IsValid(&error)) return Status::InvalidArgument(error);
  DesignBound result;
  status = CramerRaoBound(data, options,
                          ParametersAtTruth(truth, model, orientations),
                          sigma_mm, &result.bound);
  if (!status.ok()) return status;

  const CalibrationUncertainty& b = result.bound;
  result.plan = plan;
  result.model = model;
  result.orientations = orientations;
  result.sigma_mm = sigma_mm;
  result.num_points = data.size();
  result.num_unknowns = b.num_unknowns;
  result.rank = b.rank;
  result.condition_number = b.condition_number;
  for (const FrameUncertainty& f : b.frames) {
    result.unit_axes_sd = std::max(result.unit_axes_sd, f.unit_axes_sd.maxCoeff());
    result.matrix_sd = std::max(result.matrix_sd, f.matrix_sd.maxCoeff());
    result.quadratic_sd =
        std::max(result.quadratic_sd, f.quadratic_sd.maxCoeff());
    result.axis_angle_sd = std::max(
        result.axis_angle_sd, f.unit_axes_sd.colwise().norm().maxCoeff());
    result.tip_radius_sd = std::max(result.tip_radius_sd, f.tip_radius_sd);
  }
  result.undetermined = b.undetermined;
  for (const Undetermined& u : b.undetermined) {
    Determination* group = nullptr;
    if (IsFrameQuantity(u.quantity)) {
      group = &result.frame;
    } else if (IsTipRadiusQuantity(u.quantity)) {
      group = &result.tip_radius;
    } else {
      continue;
    }
    const Determination d = IsRankDeficientReason(u.reason)
                                ? Determination::kRankDeficient
                                : Determination::kAboveThreshold;
    *group = std::max(*group, d);  // the enum is ordered worst last
  }
  *out = std::move(result);
  return Status::Ok();
}

bool DesignSweep::IsValid(std::string* error) const {
  if (!(sigma_mm > 0.0) || !std::isfinite(sigma_mm)) {
    return Fail(error, "the noise sigma must be positive (mm)");
  }
  if (depth_sets.empty() || latitude_sets.empty() || friction_ratios.empty() ||
      points_per_circle.empty()) {
    return Fail(error,
                "every list of the sweep (depths, latitudes, friction, "
                "points) needs at least one entry");
  }
  for (const std::vector<double>& depths : depth_sets) {
    if (depths.empty()) return Fail(error, "a depth set is empty");
  }
  for (const std::vector<double>& latitudes : latitude_sets) {
    if (latitudes.empty() && !base.great_circles) {
      return Fail(error, "a plan without great circles needs latitude circles");
    }
  }
  if (!(undetermined_threshold > 0.0)) {
    return Fail(error, "the undetermined threshold must be positive (mm)");
  }
  // The plans themselves are checked by Simulate (ScanPlan::IsValid).
  return true;
}

Status RunDesignSweep(const Truth& truth, const DesignSweep& sweep,
                      std::vector<DesignBound>* out) {
  std::string error;
  if (!sweep.IsValid(&error)) return Status::InvalidArgument(error);
  std::vector<DesignBound> bounds;
  for (const std::vector<double>& depths : sweep.depth_sets) {
    for (const std::vector<double>& latitudes : sweep.latitude_sets) {
      for (double friction : sweep.friction_ratios) {
        for (int points : sweep.points_per_circle) {
          ScanPlan plan = sweep.base;
          plan.depths_mm = depths;
          plan.latitude_elevations_deg = latitudes;
          plan.friction_ratio = friction;
          plan.points_per_circle = points;
          DesignBound bound;
          const Status status = EvaluateDesign(
              truth, plan, sweep.model, sweep.orientations, sweep.sigma_mm,
              sweep.undetermined_threshold, &bound);
          if (!status.ok()) return status;
          bounds.push_back(std::move(bound));
        }
      }
    }
  }
  *out = std::move(bounds);
  return Status::Ok();
}

std::string FormatDesignTable(const std::vector<DesignBound>& bounds) {
  const bool quadratic =
      std::any_of(bounds.begin(), bounds.end(), [](const DesignBound& b) {
        return core::HasQuadratic(b.model);
      });
  std::ostringstream text;
  text << "| depths (mm) | latitudes (deg) | friction | points | rank | "
          "condition | unit-axis sd (rad) | axis angle sd (rad) | "
       << (quadratic ? "Q sd (1/mm) | " : "")
       << "tip radius sd (um) | frame | tip radius |\n"
          "|---|---|---|---|---|---|---|---|---|---|---|"
       << (quadratic ? "---|" : "") << "\n";
  char buffer[64];
  for (const DesignBound& b : bounds) {
    text << "| " << ListText(b.plan.depths_mm, "-") << " | "
         << ListText(b.plan.latitude_elevations_deg, "none") << " | ";
    std::snprintf(buffer, sizeof buffer, "%g", b.plan.friction_ratio);
    text << buffer << " | " << b.num_points << " | " << b.rank << "/"
         << b.num_unknowns << " | ";
    std::snprintf(buffer, sizeof buffer, "%.3g", b.condition_number);
    text << (std::isfinite(b.condition_number) ? buffer : "inf") << " | "
         << SdText(b.unit_axes_sd, 1.0, b.frame, "%.2e") << " | "
         << SdText(b.axis_angle_sd, 1.0, b.frame, "%.2e") << " | "
         << (quadratic ? SdText(b.quadratic_sd, 1.0, b.frame, "%.2e") + " | "
                       : std::string())
         << SdText(b.tip_radius_sd, 1e3, b.tip_radius, "%.3f") << " | "
         << DeterminationName(b.frame) << " | "
         << DeterminationName(b.tip_radius) << " |\n";
  }
  return text.str();
}

bool ParseNumberList(const std::string& text, std::vector<double>* values) {
  std::vector<double> parsed;
  std::string trimmed = text;
  trimmed.erase(0, trimmed.find_first_not_of(" \t"));
  trimmed.erase(trimmed.find_last_not_of(" \t") + 1);
  if (trimmed.empty() || trimmed == "none") {
    values->clear();
    return true;
  }
  std::size_t begin = 0;
  while (begin <= trimmed.size()) {
    std::size_t end = trimmed.find(',', begin);
    if (end == std::string::npos) end = trimmed.size();
    const std::string item = trimmed.substr(begin, end - begin);
    const char* start = item.c_str();
    char* stop = nullptr;
    errno = 0;
    const double value = std::strtod(start, &stop);
    // strtod always sets `stop` (to `start` when it converts nothing).
    while (*stop == ' ' || *stop == '\t') ++stop;
    if (stop == start || *stop != '\0' || errno != 0 || !std::isfinite(value)) {
      return false;
    }
    parsed.push_back(value);
    begin = end + 1;
  }
  *values = std::move(parsed);
  return true;
}

}  // namespace sim
}  // namespace probecal
