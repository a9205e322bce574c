// Reading the calibration JSON (io/calibration_json.h): strict parsing, then
// every key checked against the schema the writer (calibration_json.cc)
// produces, and the calibration proper checked for consistency.
#include "probecal/io/calibration_json.h"

#include <algorithm>
#include <cstddef>
#include <exception>
#include <iterator>
#include <limits>
#include <optional>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "io/calibration_json_orientations.h"
#include "io/json_schema_reader.h"
#include "io/strict_json.h"
#include "probecal/core/probe_model.h"
#include "probecal/io/atomic_file.h"
#include "probecal/io/core_calibration.h"

namespace probecal {
namespace {

using internal::Describe;
using internal::Index;
using internal::Join;
using internal::Nullable;
using internal::Quoted;
using nlohmann::json;

constexpr char kFormat[] = "probecal-calibration";
// Version 1: one frame; version 2 adds the orientation model, the
// per-orientation list, the quadratic terms and the model selection.
constexpr int kVersion = 2;
// Relative tolerance of the consistency checks (matrix against the model's
// parameters, axes against the matrix): core::FormTolerance for double.
constexpr double kConsistencyTolerance = 1e-9;

template <typename Matrix>
bool NearlyEqual(const Matrix& a, const Matrix& b) {
  const double scale =
      std::max(1.0, std::max(a.cwiseAbs().maxCoeff(), b.cwiseAbs().maxCoeff()));
  return (a - b).cwiseAbs().maxCoeff() <= kConsistencyTolerance * scale;
}

std::string MatrixText(const Eigen::Matrix3d& m) {
  std::string text = "[";
  for (int r = 0; r < 3; ++r) {
    text += r ? ", [" : "[";
    for (int c = 0; c < 3; ++c) {
      text += (c ? ", " : "") + json(m(r, c)).dump();
    }
    text += "]";
  }
  return text + "]";
}

template <typename Enum, std::size_t N>
bool ParseName(const std::string& name, const Enum (&values)[N],
               const char* (*name_of)(Enum), Enum* out, std::string* expected) {
  const Enum* found =
      std::find_if(std::begin(values), std::end(values),
                   [&](Enum value) { return name == name_of(value); });
  if (found != std::end(values)) {
    *out = *found;
    return true;
  }
  for (const Enum value : values) {
    *expected += (expected->empty() ? "" : ", ") + std::string(name_of(value));
  }
  return false;
}

// A residual breakdown list (calibration_json.cc's JsonBreakdowns): `key`
// names the id, nullptr for the depth bands (ids their index).
bool ReadBreakdowns(const json& v, const std::string& path, const char* key,
                    internal::JsonSchemaReader& r,
                    std::vector<ResidualBreakdown>* out) {
  if (!r.Array(v, path)) return false;
  std::vector<ResidualBreakdown> parts(v.size());
  for (std::size_t i = 0; i < v.size(); ++i) {
    const std::string at = Index(path, i);
    const json& item = v[i];
    ResidualBreakdown& b = parts[i];
    const bool ok =
        key != nullptr
            ? r.Object(item, at, {key, "count", "mean", "rms", "se"}) &&
                  r.Integer<int>(item[key], Join(at, key), 0, &b.id)
            : r.Object(item, at,
                       {"depth_min", "depth_max", "count", "mean", "rms",
                        "se"}) &&
                  r.Number(item["depth_min"], Join(at, "depth_min"),
                           Nullable::kYes, &b.depth_min) &&
                  r.Number(item["depth_max"], Join(at, "depth_max"),
                           Nullable::kYes, &b.depth_max);
    if (!ok ||
        !r.Integer<std::size_t>(item["count"], Join(at, "count"), 0,
                                &b.count) ||
        !r.Number(item["mean"], Join(at, "mean"), Nullable::kYes, &b.mean) ||
        !r.Number(item["rms"], Join(at, "rms"), Nullable::kYes, &b.rms) ||
        !r.Number(item["se"], Join(at, "se"), Nullable::kYes, &b.se)) {
      return false;
    }
    if (key == nullptr) b.id = static_cast<int>(i);
  }
  *out = std::move(parts);
  return true;
}

// A list of adequacy checks; `with_failed`: each has its "failed" flag (the
// "inadequacies" are the failed ones and have none).
bool ReadChecks(const json& v, const std::string& path, bool with_failed,
                internal::JsonSchemaReader& r,
                std::vector<AdequacyCheck>* out) {
  if (!r.Array(v, path)) return false;
  std::vector<AdequacyCheck> checks(v.size());
  for (std::size_t i = 0; i < v.size(); ++i) {
    const std::string at = Index(path, i);
    const json& item = v[i];
    AdequacyCheck& c = checks[i];
    c.failed = true;
    const bool shape =
        with_failed
            ? r.Object(item, at,
                       {"check", "detail", "statistic", "p_value", "failed"}) &&
                  r.Bool(item["failed"], Join(at, "failed"), &c.failed)
            : r.Object(item, at, {"check", "detail", "statistic", "p_value"});
    if (!shape || !r.String(item["check"], Join(at, "check"), &c.check) ||
        !r.String(item["detail"], Join(at, "detail"), &c.detail) ||
        !r.Number(item["statistic"], Join(at, "statistic"), Nullable::kYes,
                  &c.statistic) ||
        !r.Number(item["p_value"], Join(at, "p_value"), Nullable::kYes,
                  &c.p_value)) {
      return false;
    }
  }
  *out = std::move(checks);
  return true;
}

// A noise as given: null when it was not.
bool ReadOptionalNoise(const json& v, const std::string& path,
                       internal::JsonSchemaReader& r,
                       std::optional<double>* out) {
  if (v.is_null()) {
    out->reset();
    return true;
  }
  double value = 0.0;
  if (!r.Number(v, path, Nullable::kNo, &value)) return false;
  if (!(value >= 0.0)) {
    return r.Fail(path, "must be non-negative (mm) or null, got " + v.dump());
  }
  *out = value;
  return true;
}

// `text` is "YYYY-MM-DDTHH:MM:SSZ", a date of the Gregorian calendar from
// year 1970 on and a time of day (no leap second).
bool IsUtcDate(const std::string& text) {
  static constexpr char kPattern[] = "dddd-dd-ddTdd:dd:ddZ";
  if (text.size() != sizeof(kPattern) - 1) return false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const bool digit = text[i] >= '0' && text[i] <= '9';
    if (kPattern[i] == 'd' ? !digit : text[i] != kPattern[i]) return false;
  }
  const auto field = [&](std::size_t at, std::size_t width) {
    return std::stoi(text.substr(at, width));
  };
  const int year = field(0, 4), month = field(5, 2), day = field(8, 2);
  static constexpr int kMonthDays[] = {31, 28, 31, 30, 31, 30,
                                       31, 31, 30, 31, 30, 31};
  const bool leap = (year % 4 == 0 && year % 100 != 0) || year % 400 == 0;
  if (year < 1970 || month < 1 || month > 12 || day < 1) return false;
  const int month_days = kMonthDays[month - 1] + (month == 2 && leap ? 1 : 0);
  return day <= month_days && field(11, 2) < 24 && field(14, 2) < 60 &&
         field(17, 2) < 60;
}

// The model-adequacy keys at the top level, each optional.
bool ReadAdequacy(const json& doc, internal::JsonSchemaReader& r,
                  CalibrationResult* result,
                  std::vector<std::size_t>* outlier_lines) {
  ModelAdequacy& a = result->adequacy;
  if (doc.contains("adequate") &&
      !r.Bool(doc["adequate"], "adequate", &a.adequate)) {
    return false;
  }
  if (doc.contains("inadequacies") &&
      !ReadChecks(doc["inadequacies"], "inadequacies", false, r,
                  &a.inadequacies)) {
    return false;
  }
  if (a.adequate != a.inadequacies.empty()) {
    return r.Fail("inadequacies",
                  std::string("\"adequate\" is ") +
                      (a.adequate ? "true" : "false") + " but " +
                      std::to_string(a.inadequacies.size()) +
                      " inadequacies are listed");
  }
  if (doc.contains("adequacy")) {
    const json& ad = doc["adequacy"];
    if (!r.Object(ad, "adequacy", {"p_threshold", "checks"}) ||
        !r.Number(ad["p_threshold"], "adequacy.p_threshold", Nullable::kYes,
                  &a.p_threshold) ||
        !ReadChecks(ad["checks"], "adequacy.checks", true, r, &a.checks)) {
      return false;
    }
  }
  if (doc.contains("probe_noise_bias_sd") &&
      !r.Number(doc["probe_noise_bias_sd"], "probe_noise_bias_sd",
                Nullable::kYes, &result->probe_noise_bias_sd)) {
    return false;
  }
  std::vector<std::size_t> lines;
  if (doc.contains("outlier_lines")) {
    const json& v = doc["outlier_lines"];
    if (!r.Array(v, "outlier_lines")) return false;
    if (v.size() != result->outliers.size()) {
      return r.Fail("outlier_lines",
                    "expected one per outlier (" +
                        std::to_string(result->outliers.size()) + "), got " +
                        Describe(v));
    }
    lines.resize(v.size());
    for (std::size_t i = 0; i < v.size(); ++i) {
      if (!r.Integer<std::size_t>(v[i], Index("outlier_lines", i), 1,
                                  &lines[i])) {
        return false;
      }
    }
  }
  if (outlier_lines != nullptr) *outlier_lines = std::move(lines);
  return true;
}

// One frame at `path` ("" for the top level, "orientations[k]"): its
// matrix, axes, tip radius, model parameters and, for the quadratic model,
// "quadratic", each consistent with the model's parameters.
bool ReadFrame(const json& v, const std::string& path, core::ModelType model,
               internal::JsonSchemaReader& r, ProbeFrame* out) {
  ProbeFrame frame;
  const std::string name = core::ModelName(model);
  if (!r.Positive(v["tip_radius"], Join(path, "tip_radius"),
                  &frame.tip_radius) ||
      !r.Matrix(v["matrix"], Join(path, "matrix"), Nullable::kNo,
                &frame.machine_from_probe) ||
      !r.Axes(v["axes"], Join(path, "axes"), Nullable::kNo, &frame.unit_axes)) {
    return false;
  }
  const bool quadratic = core::HasQuadratic(model);
  if (v.contains("quadratic") != quadratic) {
    return quadratic ? r.Fail(Join(path, "quadratic"),
                              "missing: the quadratic model has a 3x6 "
                              "matrix of second-order terms")
                     : r.Fail(Join(path, "quadratic"),
                              "only the quadratic model has second-order "
                              "terms; the model is " + name);
  }
  if (quadratic && !r.Quadratic(v["quadratic"], Join(path, "quadratic"),
                                Nullable::kNo, &frame.quadratic)) {
    return false;
  }
  const std::string params_path = Join(path, "model_parameters");
  const json& params = v["model_parameters"];
  if (!r.Array(params, params_path)) return false;
  const int num_params = core::NumParameters(model);
  if (params.size() != static_cast<std::size_t>(num_params)) {
    return r.Fail(params_path, "the " + name + " model has " +
                                   std::to_string(num_params) +
                                   " parameters, got " + Describe(params));
  }
  frame.model_parameters.resize(num_params);
  for (int i = 0; i < num_params; ++i) {
    if (!r.Number(params[i], Index(params_path, i), Nullable::kNo,
                  &frame.model_parameters[i])) {
      return false;
    }
  }
  Eigen::Matrix3d from_params;
  if (core::MatrixFromParameters(model, frame.model_parameters.data(),
                                 &from_params) != core::CoreStatus::kOk) {
    return r.Fail(params_path,
                  "not a valid " + name + " frame (singular parameters)");
  }
  if (!NearlyEqual(from_params, frame.machine_from_probe)) {
    return r.Fail(Join(path, "matrix"), "does not match the " + name +
                                            " model's parameters, which give " +
                                            MatrixText(from_params));
  }
  core::QuadraticMatrix<double> q_from_params;
  if (core::QuadraticFromParameters(model, frame.model_parameters.data(),
                                    &q_from_params) != core::CoreStatus::kOk ||
      !NearlyEqual(q_from_params, frame.quadratic)) {
    return r.Fail(Join(path, "quadratic"),
                  "does not match the quadratic model's parameters 9 to 26");
  }
  Eigen::Matrix3d axes;
  if (core::UnitAxes<double>(frame.machine_from_probe, &axes) !=
          core::CoreStatus::kOk ||
      !NearlyEqual(axes, frame.unit_axes)) {
    return r.Fail(Join(path, "axes"), "are not the unit columns of the matrix");
  }
  *out = std::move(frame);
  return true;
}

// The standard deviations of one frame in `sd` (an object at `path`).
bool ReadFrameSd(const json& sd, const std::string& path,
                 core::ModelType model, internal::JsonSchemaReader& r,
                 FrameUncertainty* out) {
  FrameUncertainty frame_sd;
  if (!r.Number(sd["tip_radius"], Join(path, "tip_radius"), Nullable::kYes,
                &frame_sd.tip_radius_sd) ||
      !r.Matrix(sd["matrix"], Join(path, "matrix"), Nullable::kYes,
                &frame_sd.matrix_sd) ||
      !r.Axes(sd["axes"], Join(path, "axes"), Nullable::kYes,
              &frame_sd.unit_axes_sd)) {
    return false;
  }
  if (core::HasQuadratic(model)) {
    if (!sd.contains("quadratic")) {
      return r.Fail(Join(path, "quadratic"),
                    "missing: the quadratic model's terms have sds");
    }
    if (!r.Quadratic(sd["quadratic"], Join(path, "quadratic"), Nullable::kYes,
                     &frame_sd.quadratic_sd)) {
      return false;
    }
  } else if (sd.contains("quadratic")) {
    return r.Fail(Join(path, "quadratic"),
                  "only the quadratic model has second-order terms");
  }
  *out = frame_sd;
  return true;
}

bool ReadCalibrationBody(const json& doc, internal::JsonSchemaReader& r,
                         CalibrationResult* result,
                         std::vector<std::size_t>* outlier_lines) {
  // The calibration proper; the top level holds the reference orientation's
  // frame (the one frame shared by every orientation in version 1 files).
  CalibrationParameters* out = &result->parameters;
  std::string model;
  if (!r.String(doc["model"], "model", &model)) return false;
  if (!ParseModelType(model, &out->model)) {
    return r.Fail("model", "unknown model " + Quoted(model) +
                               "; expected paper5, rigid, linear or "
                               "quadratic");
  }
  if (!r.Positive(doc["sphere_radius"], "sphere_radius", &out->sphere_radius) ||
      !ReadFrame(doc, "", out->model, r, &out->frame()) ||
      !r.Vector(doc["sphere_center"], "sphere_center", Nullable::kNo,
                &out->sphere_center) ||
      !r.Vectors(doc["offsets"], "offsets", Nullable::kNo, &out->offsets)) {
    return false;
  }
  if (out->offsets.empty()) {
    return r.Fail("offsets",
                  "expected at least the reference orientation's "
                  "offset [0, 0, 0], got an empty array");
  }
  if (out->offsets.size() >
      static_cast<std::size_t>(kMaxCalibrationOrientations)) {
    return r.Fail("offsets", "holds " + std::to_string(out->offsets.size()) +
                                 " orientations; at most " +
                                 std::to_string(kMaxCalibrationOrientations) +
                                 " (ids 0 to " +
                                 std::to_string(kMaxOrientationId) + ")");
  }
  if (out->offsets[0] != Eigen::Vector3d::Zero()) {
    return r.Fail("offsets[0]",
                  "the reference orientation's offset must be [0, 0, 0] "
                  "(docs/method.md M4), got " +
                      doc["offsets"][0].dump());
  }

  // Residuals.
  CalibrationUncertainty* unc = &result->uncertainty;
  FrameUncertainty& frame_sd = unc->frame();
  const json& res = doc["residuals"];
  if (!r.Object(res, "residuals", {"count", "rms", "max_abs", "form"},
                {"rms_inliers", "by_orientation", "by_depth", "by_group"}) ||
      !r.Integer<std::size_t>(res["count"], "residuals.count", 0,
                              &result->residuals.count) ||
      !r.Number(res["rms"], "residuals.rms", Nullable::kYes,
                &result->residuals.rms) ||
      !r.Number(res["max_abs"], "residuals.max_abs", Nullable::kYes,
                &result->residuals.max_abs) ||
      !r.Number(res["form"], "residuals.form", Nullable::kYes,
                &result->residuals.form)) {
    return false;
  }
  ModelAdequacy& adequacy = result->adequacy;
  if ((res.contains("rms_inliers") &&
       !r.Number(res["rms_inliers"], "residuals.rms_inliers", Nullable::kYes,
                 &result->residuals.rms_inliers)) ||
      (res.contains("by_orientation") &&
       !ReadBreakdowns(res["by_orientation"], "residuals.by_orientation",
                       "orientation", r, &adequacy.by_orientation)) ||
      (res.contains("by_depth") &&
       !ReadBreakdowns(res["by_depth"], "residuals.by_depth", nullptr, r,
                       &adequacy.by_depth)) ||
      (res.contains("by_group") &&
       !ReadBreakdowns(res["by_group"], "residuals.by_group", "group", r,
                       &adequacy.by_group))) {
    return false;
  }

  // Standard deviations.
  const json& sd = doc["std_dev"];
  if (!r.Object(sd, "std_dev",
                {"tip_radius", "sphere_center", "matrix", "axes", "offsets"},
                {"quadratic"}) ||
      !ReadFrameSd(sd, "std_dev", out->model, r, &frame_sd) ||
      !r.Vector(sd["sphere_center"], "std_dev.sphere_center", Nullable::kYes,
                &unc->sphere_center_sd) ||
      !r.Vectors(sd["offsets"], "std_dev.offsets", Nullable::kYes,
                 &unc->offsets_sd)) {
    return false;
  }
  if (unc->offsets_sd.size() != out->offsets.size()) {
    return r.Fail("std_dev.offsets",
                  "expected one per orientation (" +
                      std::to_string(out->offsets.size()) + "), got " +
                      std::to_string(unc->offsets_sd.size()));
  }

  // Identifiability.
  const json& id = doc["identifiability"];
  if (!r.Object(id, "identifiability",
                {"unknowns", "rank", "condition_number", "residual_sigma",
                 "max_deflection"}) ||
      !r.Integer<int>(id["unknowns"], "identifiability.unknowns", 0,
                      &unc->num_unknowns) ||
      !r.Integer<int>(id["rank"], "identifiability.rank", 0, &unc->rank) ||
      !r.Number(id["condition_number"], "identifiability.condition_number",
                Nullable::kYes, &unc->condition_number) ||
      !r.Number(id["residual_sigma"], "identifiability.residual_sigma",
                Nullable::kYes, &result->residuals.sigma) ||
      !r.Number(id["max_deflection"], "identifiability.max_deflection",
                Nullable::kYes, &result->max_deflection)) {
    return false;
  }
  if (unc->rank > unc->num_unknowns) {
    return r.Fail("identifiability.rank",
                  "rank " + std::to_string(unc->rank) + " exceeds the " +
                      std::to_string(unc->num_unknowns) + " unknowns");
  }

  // What the data determine.
  if (!r.Bool(doc["determined"], "determined", &unc->determined)) return false;
  const json& und = doc["undetermined"];
  const json& reasons = doc["undetermined_reasons"];
  if (!r.Array(und, "undetermined") ||
      !r.Array(reasons, "undetermined_reasons")) {
    return false;
  }
  if (reasons.size() != und.size()) {
    return r.Fail("undetermined_reasons",
                  "expected one per undetermined quantity (" +
                      std::to_string(und.size()) + "), got " +
                      Describe(reasons));
  }
  unc->undetermined.resize(und.size());
  for (std::size_t i = 0; i < und.size(); ++i) {
    Undetermined& u = unc->undetermined[i];
    const std::string path = Index("undetermined_reasons", i);
    std::string quantity;
    if (!r.String(und[i], Index("undetermined", i), &u.quantity) ||
        !r.Object(reasons[i], path, {"quantity", "reason"},
                  {"orientation"}) ||
        !r.String(reasons[i]["quantity"], Join(path, "quantity"), &quantity) ||
        !r.String(reasons[i]["reason"], Join(path, "reason"), &u.reason)) {
      return false;
    }
    if (reasons[i].contains("orientation") &&
        !r.Integer<int>(reasons[i]["orientation"], Join(path, "orientation"),
                        -1, &u.orientation)) {
      return false;
    }
    if (u.orientation >= static_cast<int>(out->offsets.size())) {
      return r.Fail(Join(path, "orientation"),
                    "orientation " + std::to_string(u.orientation) +
                        " is not below the " +
                        std::to_string(out->offsets.size()) +
                        " orientations (-1: shared)");
    }
    if (quantity != u.quantity) {
      return r.Fail(Join(path, "quantity"),
                    Quoted(quantity) + " differs from undetermined[" +
                        std::to_string(i) + "] " + Quoted(u.quantity));
    }
  }
  const json& outliers = doc["outliers"];
  if (!r.Array(outliers, "outliers")) return false;
  result->outliers.resize(outliers.size());
  for (std::size_t i = 0; i < outliers.size(); ++i) {
    if (!r.Integer<std::size_t>(outliers[i], Index("outliers", i), 0,
                                &result->outliers[i])) {
      return false;
    }
    if (result->outliers[i] >= result->residuals.count) {
      return r.Fail(Index("outliers", i),
                    "point index " + std::to_string(result->outliers[i]) +
                        " is not below residuals.count " +
                        std::to_string(result->residuals.count));
    }
  }

  // The solver.
  const json& sv = doc["solver"];
  SolverSummary& s = result->summary;
  std::string solver, progressive, start, termination;
  if (!r.Object(sv, "solver",
                {"name", "progressive", "stages", "start", "iterations",
                 "evaluations", "seconds", "termination", "message",
                 "initial_cost", "final_cost"},
                {"loss", "loss_scale", "loss_scale_from_data",
                 "excluded_points", "noise_weighted", "scale_noise",
                 "probe_noise"}) ||
      !r.String(sv["name"], "solver.name", &solver) ||
      !r.String(sv["progressive"], "solver.progressive", &progressive) ||
      !r.String(sv["start"], "solver.start", &start) ||
      !r.Integer<int>(sv["iterations"], "solver.iterations",
                      std::numeric_limits<int>::min(), &s.iterations) ||
      !r.Integer<int>(sv["evaluations"], "solver.evaluations",
                      std::numeric_limits<int>::min(), &s.evaluations) ||
      !r.Number(sv["seconds"], "solver.seconds", Nullable::kYes, &s.seconds) ||
      !r.String(sv["termination"], "solver.termination", &termination) ||
      !r.String(sv["message"], "solver.message", &s.message) ||
      !r.Number(sv["initial_cost"], "solver.initial_cost", Nullable::kYes,
                &s.initial_cost) ||
      !r.Number(sv["final_cost"], "solver.final_cost", Nullable::kYes,
                &s.final_cost)) {
    return false;
  }
  std::string expected;
  static constexpr SolverType kSolvers[] = {SolverType::kCeres,
                                            SolverType::kSimplexGa};
  if (!ParseName(solver, kSolvers, &SolverTypeName, &s.solver, &expected)) {
    return r.Fail("solver.name", "unknown solver " + Quoted(solver) +
                                     "; expected " + expected);
  }
  expected.clear();
  static constexpr ProgressiveOrder kOrders[] = {ProgressiveOrder::kNone,
                                                 ProgressiveOrder::kPaper,
                                                 ProgressiveOrder::kSpread};
  if (!ParseName(progressive, kOrders, &ProgressiveOrderName, &s.progressive,
                 &expected)) {
    return r.Fail("solver.progressive", "unknown progressive order " +
                                            Quoted(progressive) +
                                            "; expected " + expected);
  }
  expected.clear();
  static constexpr StartKind kStarts[] = {
      StartKind::kIdentity, StartKind::kUser, StartKind::kClosedForm};
  if (!ParseName(start, kStarts, &StartKindName, &s.start, &expected)) {
    return r.Fail("solver.start",
                  "unknown start " + Quoted(start) + "; expected " + expected);
  }
  expected.clear();
  static constexpr TerminationType kTerminations[] = {
      TerminationType::kConvergence, TerminationType::kNoConvergence,
      TerminationType::kFailure};
  if (!ParseName(termination, kTerminations, &TerminationTypeName,
                 &s.termination, &expected)) {
    return r.Fail("solver.termination", "unknown termination " +
                                            Quoted(termination) +
                                            "; expected " + expected);
  }
  if (sv.contains("loss")) {
    std::string loss;
    if (!r.String(sv["loss"], "solver.loss", &loss)) return false;
    if (!ParseLossType(loss, &s.loss)) {
      return r.Fail("solver.loss", "unknown loss " + Quoted(loss) +
                                       "; expected none, huber or cauchy");
    }
  }
  if ((sv.contains("loss_scale") &&
       !r.Number(sv["loss_scale"], "solver.loss_scale", Nullable::kYes,
                 &s.loss_scale)) ||
      (sv.contains("loss_scale_from_data") &&
       !r.Bool(sv["loss_scale_from_data"], "solver.loss_scale_from_data",
               &s.loss_scale_from_data)) ||
      (sv.contains("excluded_points") &&
       !r.Integer<std::size_t>(sv["excluded_points"], "solver.excluded_points",
                               0, &s.excluded_points)) ||
      (sv.contains("noise_weighted") &&
       !r.Bool(sv["noise_weighted"], "solver.noise_weighted",
               &s.noise_weighted)) ||
      (sv.contains("scale_noise") &&
       !ReadOptionalNoise(sv["scale_noise"], "solver.scale_noise", r,
                          &s.noise.scale)) ||
      (sv.contains("probe_noise") &&
       !ReadOptionalNoise(sv["probe_noise"], "solver.probe_noise", r,
                          &s.noise.probe))) {
    return false;
  }
  const json& stages = sv["stages"];
  if (!r.Array(stages, "solver.stages")) return false;
  s.stages.resize(stages.size());
  for (std::size_t i = 0; i < stages.size(); ++i) {
    const std::string path = Index("solver.stages", i);
    const json& st = stages[i];
    StageSummary& stage = s.stages[i];
    if (!r.Object(st, path,
                  {"points", "iterations", "evaluations", "seconds", "cost"}) ||
        !r.Integer<std::size_t>(st["points"], Join(path, "points"), 0,
                                &stage.points) ||
        !r.Integer<int>(st["iterations"], Join(path, "iterations"),
                        std::numeric_limits<int>::min(), &stage.iterations) ||
        !r.Integer<int>(st["evaluations"], Join(path, "evaluations"),
                        std::numeric_limits<int>::min(), &stage.evaluations) ||
        !r.Number(st["seconds"], Join(path, "seconds"), Nullable::kYes,
                  &stage.seconds) ||
        !r.Number(st["cost"], Join(path, "cost"), Nullable::kYes,
                  &stage.cost)) {
      return false;
    }
  }
  return ReadAdequacy(doc, r, result, outlier_lines);
}

// The first place where `actual` differs from `expected` (at `path`), as a
// failure of `r`; true when they are equal.
bool SameJson(const json& actual, const json& expected,
              const std::string& path, internal::JsonSchemaReader& r) {
  if (actual.is_object() && expected.is_object()) {
    for (const auto& [key, value] : expected.items()) {
      if (!actual.contains(key)) {
        return r.Fail(Join(path, key), "missing (expected " + value.dump() +
                                           ")");
      }
      if (!SameJson(actual[key], value, Join(path, key), r)) return false;
    }
    for (const auto& item : actual.items()) {
      if (!expected.contains(item.key())) {
        return r.Fail(Join(path, item.key()), "unknown key");
      }
    }
    return true;
  }
  if (actual.is_array() && expected.is_array() &&
      actual.size() == expected.size()) {
    for (std::size_t i = 0; i < actual.size(); ++i) {
      if (!SameJson(actual[i], expected[i], Index(path, i), r)) return false;
    }
    return true;
  }
  if (actual == expected) return true;
  return r.Fail(path, "is " + actual.dump() + " but the file's other keys " +
                          "give " + expected.dump());
}

// Version 2's "orientation_model" and "orientations": the frames of the
// orientations after the reference (in the per-orientation models), then
// the whole list checked against what the rest of the file gives (each
// entry repeats the top-level offsets, residuals and undetermined
// quantities, and in the offset model the shared frame).
bool ReadOrientations(const json& doc, internal::JsonSchemaReader& r,
                      CalibrationResult* result) {
  CalibrationParameters& p = result->parameters;
  CalibrationUncertainty& unc = result->uncertainty;
  std::string name;
  if (!r.String(doc["orientation_model"], "orientation_model", &name)) {
    return false;
  }
  if (!ParseOrientationModel(name, &p.orientation_model)) {
    return r.Fail("orientation_model", "unknown orientation model " +
                                           Quoted(name) +
                                           "; expected offset, frame or tip");
  }
  const json& list = doc["orientations"];
  if (!r.Array(list, "orientations")) return false;
  const std::size_t n = p.offsets.size();
  if (list.size() != n) {
    return r.Fail("orientations",
                  "expected one per orientation (" + std::to_string(n) +
                      ", as offsets), got " + Describe(list));
  }
  if (HasFramePerOrientation(p.orientation_model)) {
    p.frames.resize(n, p.frames[0]);
    unc.frames.resize(n, unc.frames[0]);
    for (std::size_t k = 1; k < n; ++k) {
      const std::string path = Index("orientations", k);
      const json& entry = list[k];
      if (!r.Object(entry, path,
                    {"index", "matrix", "axes", "tip_radius",
                     "model_parameters", "offset", "std_dev", "residuals",
                     "determined", "undetermined"},
                    {"quadratic"}) ||
          !ReadFrame(entry, path, p.model, r, &p.frames[k])) {
        return false;
      }
      const std::string sd_path = Join(path, "std_dev");
      if (!r.Object(entry["std_dev"], sd_path,
                    {"matrix", "axes", "tip_radius", "offset"},
                    {"quadratic"}) ||
          !ReadFrameSd(entry["std_dev"], sd_path, p.model, r,
                       &unc.frames[k])) {
        return false;
      }
      if (!HasTipPerOrientation(p.orientation_model) &&
          p.frames[k].tip_radius != p.frames[0].tip_radius) {
        return r.Fail(Join(path, "tip_radius"),
                      json(p.frames[k].tip_radius).dump() +
                          " differs from orientation 0's " +
                          json(p.frames[0].tip_radius).dump() +
                          ": the frame orientation model has one tip radius "
                          "(each its own: tip)");
      }
    }
  }
  return SameJson(list, internal::JsonOrientations(*result), "orientations",
                  r);
}

// Version 2's optional "model_selection" (`--model auto`).
bool ReadModelSelection(const json& doc, internal::JsonSchemaReader& r,
                        ModelSelection* out) {
  if (!doc.contains("model_selection")) return true;
  const json& v = doc["model_selection"];
  ModelSelection selection;
  selection.used = true;
  if (!r.Object(v, "model_selection", {"criterion", "chosen", "candidates"}) ||
      !r.String(v["criterion"], "model_selection.criterion",
                &selection.criterion) ||
      !r.Integer<int>(v["chosen"], "model_selection.chosen", -1,
                      &selection.chosen) ||
      !r.Array(v["candidates"], "model_selection.candidates")) {
    return false;
  }
  const json& list = v["candidates"];
  for (std::size_t i = 0; i < list.size(); ++i) {
    const std::string path = Index("model_selection.candidates", i);
    const json& item = list[i];
    ModelCandidate c;
    std::string model, orientations;
    if (!r.Object(item, path,
                  {"model", "orientation_model", "unknowns", "sigma",
                   "criterion", "adequate", "determined", "solved",
                   "message"}) ||
        !r.String(item["model"], Join(path, "model"), &model) ||
        !r.String(item["orientation_model"], Join(path, "orientation_model"),
                  &orientations) ||
        !r.Integer<int>(item["unknowns"], Join(path, "unknowns"), 0,
                        &c.unknowns) ||
        !r.Number(item["sigma"], Join(path, "sigma"), Nullable::kYes,
                  &c.sigma) ||
        !r.Number(item["criterion"], Join(path, "criterion"), Nullable::kYes,
                  &c.criterion) ||
        !r.Bool(item["adequate"], Join(path, "adequate"), &c.adequate) ||
        !r.Bool(item["determined"], Join(path, "determined"),
                &c.determined) ||
        !r.Bool(item["solved"], Join(path, "solved"), &c.solved) ||
        !r.String(item["message"], Join(path, "message"), &c.message)) {
      return false;
    }
    if (!ParseModelType(model, &c.model)) {
      return r.Fail(Join(path, "model"), "unknown model " + Quoted(model));
    }
    if (!ParseOrientationModel(orientations, &c.orientations)) {
      return r.Fail(Join(path, "orientation_model"),
                    "unknown orientation model " + Quoted(orientations));
    }
    selection.candidates.push_back(std::move(c));
  }
  if (selection.chosen >= static_cast<int>(selection.candidates.size())) {
    return r.Fail("model_selection.chosen",
                  "candidate " + std::to_string(selection.chosen) +
                      " is not below the " +
                      std::to_string(selection.candidates.size()) +
                      " candidates (-1: none)");
  }
  *out = std::move(selection);
  return true;
}

// The optional "calibrated_at" date; empty when the file has none.
bool ReadDate(const json& doc, internal::JsonSchemaReader& r,
              std::string* date) {
  date->clear();
  if (!doc.contains("calibrated_at")) return true;
  std::string text;
  if (!r.String(doc["calibrated_at"], "calibrated_at", &text)) return false;
  if (!IsUtcDate(text)) {
    return r.Fail("calibrated_at",
                  "expected a UTC date \"YYYY-MM-DDTHH:MM:SSZ\" from 1970 "
                  "on, got " +
                      Quoted(text));
  }
  *date = std::move(text);
  return true;
}

Status ParseDocument(std::string_view text, std::string_view source,
                     CalibrationResult* result,
                     std::vector<std::size_t>* outlier_lines,
                     std::string* calibrated_at) {
  json doc;
  internal::StrictJsonError error;
  if (!internal::ParseStrictJson(text, &doc, &error)) {
    if (!error.duplicate_key.empty()) {
      return Status::ParseError(std::string(source) + ": key '" +
                                error.duplicate_key +
                                "' appears twice; a calibration file holds "
                                "each key once");
    }
    return Status::ParseError(std::string(source) + ":" + error.line_column +
                              ": not valid JSON: " + error.message);
  }
  internal::JsonSchemaReader r(source);
  if (!doc.is_object()) {
    r.FailDocument("expected a JSON object (a probecal calibration), got " +
                   Describe(doc));
    return r.status();
  }
  // The format marker first: a file of another kind is named as such rather
  // than reported for its first missing key.
  if (!doc.contains("format")) {
    r.FailDocument(
        "missing key 'format': not a probecal calibration file (expected "
        "\"format\": \"" +
        std::string(kFormat) + "\", as `probecal calibrate --json` writes)");
    return r.status();
  }
  std::string format;
  if (!r.String(doc["format"], "format", &format)) return r.status();
  if (format != kFormat) {
    r.Fail("format", "expected '" + std::string(kFormat) + "', got " +
                         Quoted(format) +
                         (format == "probecal-truth"
                              ? " (a simulation truth file, not a calibration)"
                              : ""));
    return r.status();
  }
  int version = 0;
  if (!doc.contains("version")) {
    r.FailDocument("missing key 'version'");
    return r.status();
  }
  if (!r.Integer<int>(doc["version"], "version", 0, &version)) {
    return r.status();
  }
  if (version != 1 && version != kVersion) {
    r.Fail("version", "version " + std::to_string(version) +
                          " is not supported; this probecal reads versions "
                          "1 to " +
                          std::to_string(kVersion));
    return r.status();
  }
  const bool keys_ok =
      version == 1
          ? r.Object(doc, "",
                     {"format", "version", "model", "sphere_radius",
                      "tip_radius", "sphere_center", "matrix", "axes",
                      "offsets", "model_parameters", "residuals", "std_dev",
                      "identifiability", "determined", "undetermined",
                      "undetermined_reasons", "outliers", "solver"},
                     {"outlier_lines", "adequate", "inadequacies", "adequacy",
                      "probe_noise_bias_sd", "calibrated_at"})
          : r.Object(doc, "",
                     {"format", "version", "format_version", "model",
                      "orientation_model",
                      "sphere_radius", "tip_radius", "sphere_center", "matrix",
                      "axes", "offsets", "model_parameters", "orientations",
                      "residuals", "std_dev", "identifiability", "determined",
                      "undetermined", "undetermined_reasons", "outliers",
                      "solver"},
                     {"quadratic", "model_selection", "outlier_lines",
                      "adequate", "inadequacies", "adequacy",
                      "probe_noise_bias_sd", "calibrated_at"});
  if (!keys_ok) return r.status();
  // From version 2 the layout is also named by `format_version`, which must
  // agree with `version`.
  int format_version = 1;
  if (version >= 2 && (!r.Integer<int>(doc["format_version"], "format_version",
                                       0, &format_version) ||
                       format_version != version)) {
    if (r.status().ok()) {
      r.Fail("format_version", "format_version " +
                                   std::to_string(format_version) +
                                   " does not match version " +
                                   std::to_string(version));
    }
    return r.status();
  }
  CalibrationResult out;
  std::vector<std::size_t> lines;
  std::string date;
  if (!ReadCalibrationBody(doc, r, &out, &lines) ||
      (version >= 2 && (!ReadOrientations(doc, r, &out) ||
                        !ReadModelSelection(doc, r, &out.model_selection))) ||
      !ReadDate(doc, r, &date)) {
    return r.status();
  }
  *result = std::move(out);
  if (outlier_lines != nullptr) *outlier_lines = std::move(lines);
  if (calibrated_at != nullptr) *calibrated_at = std::move(date);
  return Status::Ok();
}

}  // namespace

Status ParseCalibrationJson(std::string_view text, std::string_view source_name,
                            CalibrationResult* result,
                            std::vector<std::size_t>* outlier_lines,
                            std::string* calibrated_at) {
  if (result == nullptr) {
    return Status::InvalidArgument("ParseCalibrationJson: result is null");
  }
  // nlohmann reports through the SAX builder and the reader checks types
  // before every access; this is the boundary's guard all the same.
  try {
    return ParseDocument(text, source_name, result, outlier_lines,
                         calibrated_at);
  } catch (const std::exception& e) {
    return Status::ParseError(std::string(source_name) + ": " + e.what());
  }
}

Status ReadCalibrationJson(const std::string& path, CalibrationResult* result,
                           std::vector<std::size_t>* outlier_lines,
                           std::string* calibrated_at) {
  if (result == nullptr) {
    return Status::InvalidArgument("ReadCalibrationJson: result is null");
  }
  std::string text;
  const Status status = ReadFile(path, &text);
  if (!status.ok()) return status;
  return ParseCalibrationJson(text, path, result, outlier_lines,
                              calibrated_at);
}

}  // namespace probecal
