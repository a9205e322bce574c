#include "probecal/io/calibration_json.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <iterator>
#include <limits>
#include <nlohmann/json.hpp>
#include <string_view>
#include <utility>
#include <vector>

#include "io/json_values.h"
#include "probecal/core/c_api.h"
#include "probecal/core/probe_model.h"
#include "probecal/io/atomic_file.h"

namespace probecal {
namespace {

using nlohmann::json;

}  // namespace

std::string CalibrationToJson(const CalibrationResult& r) {
  json offsets = json::array();
  for (const Eigen::Vector3d& o : r.offsets)
    offsets.push_back(internal::JsonVector(o));
  json offsets_sd = json::array();
  for (const Eigen::Vector3d& o : r.offsets_sd)
    offsets_sd.push_back(internal::JsonVector(o));
  json undetermined = json::array();
  json undetermined_detail = json::array();
  for (const Undetermined& u : r.undetermined) {
    undetermined.push_back(u.quantity);
    undetermined_detail.push_back(
        json{{"quantity", u.quantity}, {"reason", u.reason}});
  }
  json stages = json::array();
  for (const StageSummary& st : r.summary.stages) {
    stages.push_back(json{{"points", st.points},
                          {"iterations", st.iterations},
                          {"evaluations", st.evaluations},
                          {"seconds", internal::JsonNumber(st.seconds)},
                          {"cost", internal::JsonNumber(st.cost)}});
  }
  json doc = {
      {"format", "probecal-calibration"},
      {"version", 1},
      {"model", core::ModelName(r.model)},
      {"sphere_radius", internal::JsonNumber(r.sphere_radius)},
      {"tip_radius", internal::JsonNumber(r.tip_radius)},
      {"sphere_center", internal::JsonVector(r.sphere_center)},
      {"matrix", internal::JsonMatrix(r.machine_from_probe)},
      {"axes", internal::JsonAxes(r.unit_axes)},
      {"offsets", offsets},
      {"model_parameters", r.model_parameters},
      {"residuals",
       {{"count", r.residuals.count},
        {"rms", internal::JsonNumber(r.residuals.rms)},
        {"max_abs", internal::JsonNumber(r.residuals.max_abs)},
        {"form", internal::JsonNumber(r.residuals.form)}}},
      {"std_dev",
       {{"tip_radius", internal::JsonNumber(r.tip_radius_sd)},
        {"sphere_center", internal::JsonVector(r.sphere_center_sd)},
        {"matrix", internal::JsonMatrix(r.matrix_sd)},
        {"axes", internal::JsonAxes(r.unit_axes_sd)},
        {"offsets", offsets_sd}}},
      {"identifiability",
       {{"unknowns", r.num_unknowns},
        {"rank", r.rank},
        {"condition_number", internal::JsonNumber(r.condition_number)},
        {"residual_sigma", internal::JsonNumber(r.residual_sigma)},
        {"max_deflection", internal::JsonNumber(r.max_deflection)}}},
      {"determined", r.determined},
      {"undetermined", undetermined},
      {"undetermined_reasons", undetermined_detail},
      {"outliers", r.outliers},
      {"solver",
       {{"name", r.summary.solver},
        {"progressive", r.summary.progressive},
        {"stages", stages},
        {"start", StartKindName(r.summary.start)},
        {"iterations", r.summary.iterations},
        {"evaluations", r.summary.evaluations},
        {"seconds", internal::JsonNumber(r.summary.seconds)},
        {"termination", TerminationTypeName(r.summary.termination)},
        {"message", r.summary.message},
        {"initial_cost", internal::JsonNumber(r.summary.initial_cost)},
        {"final_cost", internal::JsonNumber(r.summary.final_cost)}}},
  };
  // 17 significant digits: doubles read back bit for bit.
  return doc.dump(2) + "\n";
}

Status WriteCalibrationJson(const std::string& path,
                            const CalibrationResult& result) {
  return WriteFileAtomically(path, CalibrationToJson(result));
}

}  // namespace probecal

// --- Reading ---------------------------------------------------------------

namespace probecal {
namespace {

constexpr char kFormat[] = "probecal-calibration";
constexpr int kVersion = 1;
// Relative tolerance of the consistency checks (matrix against the model's
// parameters, axes against the matrix): core::FormTolerance for double.
constexpr double kConsistencyTolerance = 1e-9;

// Builds the document through nlohmann's SAX interface: no exceptions, the
// byte position of a syntax error, and a key given twice caught (nlohmann's
// own DOM parser silently keeps the last one).
// json's allocations may throw std::bad_alloc; ParseCalibrationJson's try
// block turns it into a Status.
// NOLINTNEXTLINE(bugprone-exception-escape)
class StrictDomBuilder {
 public:
  using number_integer_t = json::number_integer_t;
  using number_unsigned_t = json::number_unsigned_t;
  using number_float_t = json::number_float_t;
  using string_t = json::string_t;
  using binary_t = json::binary_t;

  bool null() { return Value(json(nullptr)); }
  bool boolean(bool v) { return Value(json(v)); }
  bool number_integer(number_integer_t v) { return Value(json(v)); }
  bool number_unsigned(number_unsigned_t v) { return Value(json(v)); }
  bool number_float(number_float_t v, const string_t& /*text*/) {
    return Value(json(v));
  }
  bool string(string_t& v) { return Value(json(std::move(v))); }
  // Not in JSON text. A member: nlohmann's SAX interface calls it so.
  // NOLINTNEXTLINE(readability-convert-member-functions-to-static)
  bool binary(binary_t& /*v*/) { return false; }
  bool start_object(std::size_t /*size*/) { return Open(json::object()); }
  bool start_array(std::size_t /*size*/) { return Open(json::array()); }
  bool end_object() { return Close(); }
  bool end_array() { return Close(); }
  bool key(string_t& name) {
    json& object = *stack_.back();
    if (object.contains(name)) {
      duplicate_key_ = Path() + (Path().empty() ? "" : ".") + name;
      return false;
    }
    key_ = std::move(name);
    return true;
  }
  bool parse_error(std::size_t position, const std::string& /*last_token*/,
                   const json::exception& error) {
    error_position_ = position;
    error_message_ = error.what();
    return false;
  }

  json& root() { return root_; }
  const std::string& duplicate_key() const { return duplicate_key_; }
  std::size_t error_position() const { return error_position_; }
  const std::string& error_message() const { return error_message_; }

 private:
  bool Value(json&& value) {
    Add(std::move(value));
    return true;
  }
  // Places `value` in the open container (or as the root); returns it.
  json* Add(json&& value) {
    if (stack_.empty()) {
      root_ = std::move(value);
      return &root_;
    }
    json& parent = *stack_.back();
    if (parent.is_array()) {
      parent.push_back(std::move(value));
      return &parent.back();
    }
    json& slot = parent[key_];
    slot = std::move(value);
    return &slot;
  }
  bool Open(json&& container) {
    std::string segment;
    if (!stack_.empty()) {
      segment = stack_.back()->is_array()
                    ? "[" + std::to_string(stack_.back()->size()) + "]"
                    : (path_.size() > 1 ? "." : "") + key_;
    }
    stack_.push_back(Add(std::move(container)));
    path_.push_back(std::move(segment));
    return true;
  }
  bool Close() {
    stack_.pop_back();
    path_.pop_back();
    return true;
  }
  std::string Path() const {
    std::string path;
    for (const std::string& segment : path_) path += segment;
    return path;
  }

  json root_;
  std::vector<json*> stack_;       // Open containers, innermost last.
  std::vector<std::string> path_;  // Their segments of the key path.
  std::string key_;
  std::string duplicate_key_;
  std::size_t error_position_ = 0;
  std::string error_message_;
};

// nlohmann's messages start "[json.exception.parse_error.101] parse error at
// line 1, column 2: "; the position is given our way instead.
std::string StripNlohmannPrefix(std::string message) {
  if (!message.empty() && message.front() == '[') {
    const std::size_t close = message.find("] ");
    if (close != std::string::npos) message.erase(0, close + 2);
  }
  if (message.rfind("parse error", 0) == 0) {
    const std::size_t colon = message.find(": ");
    if (colon != std::string::npos) message.erase(0, colon + 2);
  }
  return message;
}

// "line:column" of the byte nlohmann stopped at (`position` bytes read; the
// column counts characters, not UTF-8 continuation bytes).
std::string LineColumn(std::string_view text, std::size_t position) {
  const std::size_t at = std::min(position > 0 ? position - 1 : 0, text.size());
  std::size_t line = 1, column = 1;
  for (std::size_t i = 0; i < at; ++i) {
    if (text[i] == '\n') {
      ++line;
      column = 1;
    } else if ((static_cast<unsigned char>(text[i]) & 0xC0) != 0x80) {
      ++column;
    }
  }
  return std::to_string(line) + ":" + std::to_string(column);
}

std::string Quoted(const std::string& s) {
  constexpr std::size_t kMax = 40;
  return "'" + (s.size() <= kMax ? s : s.substr(0, kMax) + "...") + "'";
}

std::string Describe(const json& v) {
  switch (v.type()) {
    case json::value_t::null:
      return "null";
    case json::value_t::boolean:
      return v.get<bool>() ? "true" : "false";
    case json::value_t::string:
      return "the string " + Quoted(v.get<std::string>());
    case json::value_t::array:
      return "an array of " + std::to_string(v.size()) +
             (v.size() == 1 ? " element" : " elements");
    case json::value_t::object:
      return "an object";
    default:
      return "the number " + v.dump();
  }
}

std::string Join(const std::string& path, const std::string& key) {
  return path.empty() ? key : path + "." + key;
}

std::string Index(const std::string& path, std::size_t i) {
  return path + "[" + std::to_string(i) + "]";
}

enum class Nullable { kNo, kYes };

// Checks values against the writer's schema; the first failure is kept.
class Reader {
 public:
  explicit Reader(std::string_view source) : source_(source) {}

  const Status& status() const { return status_; }

  bool Fail(const std::string& path, const std::string& message) {
    status_ = Status::ParseError(std::string(source_) + ": key '" + path +
                                 "': " + message);
    return false;
  }
  bool FailDocument(const std::string& message) {
    status_ = Status::ParseError(std::string(source_) + ": " + message);
    return false;
  }

  // `v` is an object with exactly `keys`.
  bool Object(const json& v, const std::string& path,
              std::initializer_list<const char*> keys) {
    if (!v.is_object()) {
      return Fail(path, "expected an object, got " + Describe(v));
    }
    std::string unknown;
    for (const auto& item : v.items()) {
      if (std::none_of(keys.begin(), keys.end(),
                       [&](const char* k) { return item.key() == k; })) {
        unknown = item.key();
        break;
      }
    }
    for (const char* k : keys) {
      if (!v.contains(k)) {
        return FailDocument("missing key '" + Join(path, k) + "'" +
                            (unknown.empty() ? ""
                                             : " (found unknown key '" +
                                                   Join(path, unknown) + "')"));
      }
    }
    if (!unknown.empty()) {
      std::string expected;
      for (const char* k : keys)
        expected += (expected.empty() ? "" : ", ") + std::string(k);
      return FailDocument("unknown key '" + Join(path, unknown) +
                          "'; expected only " + expected);
    }
    return true;
  }

  bool Number(const json& v, const std::string& path, Nullable nullable,
              double* out) {
    if (v.is_null() && nullable == Nullable::kYes) {
      *out = std::numeric_limits<double>::quiet_NaN();
      return true;
    }
    if (!v.is_number()) {
      return Fail(path, std::string(nullable == Nullable::kYes
                                        ? "expected a number or null"
                                        : "expected a finite number") +
                            ", got " + Describe(v));
    }
    *out = v.get<double>();
    if (!std::isfinite(*out)) {
      return Fail(path, "expected a finite number, got " + v.dump());
    }
    return true;
  }

  bool Positive(const json& v, const std::string& path, double* out) {
    if (!Number(v, path, Nullable::kNo, out)) return false;
    if (!(*out > 0.0)) {
      return Fail(path, "must be positive (mm), got " + v.dump());
    }
    return true;
  }

  template <typename Int>
  bool Integer(const json& v, const std::string& path, Int min, Int* out) {
    constexpr Int kMax = std::numeric_limits<Int>::max();
    if (!v.is_number_integer()) {
      return Fail(path, "expected an integer, got " + Describe(v));
    }
    bool in_range = false;
    if (v.is_number_unsigned()) {
      const std::uint64_t u = v.get<std::uint64_t>();
      in_range = u <= static_cast<std::uint64_t>(kMax) &&
                 (min <= 0 || u >= static_cast<std::uint64_t>(min));
    } else {
      const std::int64_t i = v.get<std::int64_t>();
      in_range = i >= static_cast<std::int64_t>(min) &&
                 (i < 0 || static_cast<std::uint64_t>(i) <=
                               static_cast<std::uint64_t>(kMax));
    }
    if (!in_range) {
      return Fail(path, "integer " + v.dump() + " is out of range (" +
                            std::to_string(min) + " to " +
                            std::to_string(kMax) + ")");
    }
    *out = v.is_number_unsigned() ? static_cast<Int>(v.get<std::uint64_t>())
                                  : static_cast<Int>(v.get<std::int64_t>());
    return true;
  }

  bool Bool(const json& v, const std::string& path, bool* out) {
    if (!v.is_boolean()) {
      return Fail(path, "expected true or false, got " + Describe(v));
    }
    *out = v.get<bool>();
    return true;
  }

  bool String(const json& v, const std::string& path, std::string* out) {
    if (!v.is_string()) {
      return Fail(path, "expected a string, got " + Describe(v));
    }
    *out = v.get<std::string>();
    return true;
  }

  bool Array(const json& v, const std::string& path) {
    if (!v.is_array()) {
      return Fail(path, "expected an array, got " + Describe(v));
    }
    return true;
  }

  bool Vector(const json& v, const std::string& path, Nullable nullable,
              Eigen::Vector3d* out) {
    if (!v.is_array() || v.size() != 3) {
      return Fail(path, "expected an array of 3 numbers, got " + Describe(v));
    }
    Eigen::Vector3d value = Eigen::Vector3d::Zero();
    for (int i = 0; i < 3; ++i) {
      if (!Number(v[i], Index(path, i), nullable, &value(i))) return false;
    }
    *out = value;
    return true;
  }

  bool Matrix(const json& v, const std::string& path, Nullable nullable,
              Eigen::Matrix3d* out) {
    if (!v.is_array() || v.size() != 3) {
      return Fail(path, "expected 3 rows of 3 numbers, got " + Describe(v));
    }
    Eigen::Matrix3d value;
    for (int r = 0; r < 3; ++r) {
      Eigen::Vector3d row = Eigen::Vector3d::Zero();
      if (!Vector(v[r], Index(path, r), nullable, &row)) return false;
      value.row(r) = row.transpose();
    }
    *out = value;
    return true;
  }

  // {"x": [3], "y": [3], "z": [3]}: the columns of `out`.
  bool Axes(const json& v, const std::string& path, Nullable nullable,
            Eigen::Matrix3d* out) {
    if (!Object(v, path, {"x", "y", "z"})) return false;
    Eigen::Matrix3d value;
    const char* names[3] = {"x", "y", "z"};
    for (int c = 0; c < 3; ++c) {
      Eigen::Vector3d column = Eigen::Vector3d::Zero();
      if (!Vector(v[names[c]], Join(path, names[c]), nullable, &column)) {
        return false;
      }
      value.col(c) = column;
    }
    *out = value;
    return true;
  }

  bool Vectors(const json& v, const std::string& path, Nullable nullable,
               std::vector<Eigen::Vector3d>* out) {
    if (!Array(v, path)) return false;
    std::vector<Eigen::Vector3d> values(v.size());
    for (std::size_t i = 0; i < v.size(); ++i) {
      if (!Vector(v[i], Index(path, i), nullable, &values[i])) return false;
    }
    *out = std::move(values);
    return true;
  }

 private:
  std::string_view source_;
  Status status_;
};

bool NearlyEqual(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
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

bool ReadCalibrationBody(const json& doc, Reader& r, CalibrationResult* out) {
  // The calibration proper.
  std::string model;
  if (!r.String(doc["model"], "model", &model)) return false;
  if (!ParseModelType(model, &out->model)) {
    return r.Fail("model", "unknown model " + Quoted(model) +
                               "; expected paper5, rigid or linear");
  }
  if (!r.Positive(doc["sphere_radius"], "sphere_radius", &out->sphere_radius) ||
      !r.Positive(doc["tip_radius"], "tip_radius", &out->tip_radius) ||
      !r.Vector(doc["sphere_center"], "sphere_center", Nullable::kNo,
                &out->sphere_center) ||
      !r.Matrix(doc["matrix"], "matrix", Nullable::kNo,
                &out->machine_from_probe) ||
      !r.Axes(doc["axes"], "axes", Nullable::kNo, &out->unit_axes) ||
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
                  "(method.md M4), got " +
                      doc["offsets"][0].dump());
  }
  const json& params = doc["model_parameters"];
  if (!r.Array(params, "model_parameters")) return false;
  const int num_params = core::NumParameters(out->model);
  if (params.size() != static_cast<std::size_t>(num_params)) {
    return r.Fail("model_parameters",
                  "the " + model + " model has " + std::to_string(num_params) +
                      " parameters, got " + Describe(params));
  }
  out->model_parameters.resize(num_params);
  for (int i = 0; i < num_params; ++i) {
    if (!r.Number(params[i], Index("model_parameters", i), Nullable::kNo,
                  &out->model_parameters[i])) {
      return false;
    }
  }
  Eigen::Matrix3d from_params;
  if (core::MatrixFromParameters(out->model, out->model_parameters.data(),
                                 &from_params) != core::CoreStatus::kOk) {
    return r.Fail("model_parameters",
                  "not a valid " + model + " frame (singular parameters)");
  }
  if (!NearlyEqual(from_params, out->machine_from_probe)) {
    return r.Fail("matrix", "does not match the " + model +
                                " model's parameters, which give " +
                                MatrixText(from_params));
  }
  Eigen::Matrix3d axes;
  if (core::UnitAxes<double>(out->machine_from_probe, &axes) !=
          core::CoreStatus::kOk ||
      !NearlyEqual(axes, out->unit_axes)) {
    return r.Fail("axes", "are not the unit columns of the matrix");
  }

  // Residuals.
  const json& res = doc["residuals"];
  if (!r.Object(res, "residuals", {"count", "rms", "max_abs", "form"}) ||
      !r.Integer<std::size_t>(res["count"], "residuals.count", 0,
                              &out->residuals.count) ||
      !r.Number(res["rms"], "residuals.rms", Nullable::kYes,
                &out->residuals.rms) ||
      !r.Number(res["max_abs"], "residuals.max_abs", Nullable::kYes,
                &out->residuals.max_abs) ||
      !r.Number(res["form"], "residuals.form", Nullable::kYes,
                &out->residuals.form)) {
    return false;
  }

  // Standard deviations.
  const json& sd = doc["std_dev"];
  if (!r.Object(sd, "std_dev",
                {"tip_radius", "sphere_center", "matrix", "axes", "offsets"}) ||
      !r.Number(sd["tip_radius"], "std_dev.tip_radius", Nullable::kYes,
                &out->tip_radius_sd) ||
      !r.Vector(sd["sphere_center"], "std_dev.sphere_center", Nullable::kYes,
                &out->sphere_center_sd) ||
      !r.Matrix(sd["matrix"], "std_dev.matrix", Nullable::kYes,
                &out->matrix_sd) ||
      !r.Axes(sd["axes"], "std_dev.axes", Nullable::kYes, &out->unit_axes_sd) ||
      !r.Vectors(sd["offsets"], "std_dev.offsets", Nullable::kYes,
                 &out->offsets_sd)) {
    return false;
  }
  if (out->offsets_sd.size() != out->offsets.size()) {
    return r.Fail("std_dev.offsets",
                  "expected one per orientation (" +
                      std::to_string(out->offsets.size()) + "), got " +
                      std::to_string(out->offsets_sd.size()));
  }

  // Identifiability.
  const json& id = doc["identifiability"];
  if (!r.Object(id, "identifiability",
                {"unknowns", "rank", "condition_number", "residual_sigma",
                 "max_deflection"}) ||
      !r.Integer<int>(id["unknowns"], "identifiability.unknowns", 0,
                      &out->num_unknowns) ||
      !r.Integer<int>(id["rank"], "identifiability.rank", 0, &out->rank) ||
      !r.Number(id["condition_number"], "identifiability.condition_number",
                Nullable::kYes, &out->condition_number) ||
      !r.Number(id["residual_sigma"], "identifiability.residual_sigma",
                Nullable::kYes, &out->residual_sigma) ||
      !r.Number(id["max_deflection"], "identifiability.max_deflection",
                Nullable::kYes, &out->max_deflection)) {
    return false;
  }
  if (out->rank > out->num_unknowns) {
    return r.Fail("identifiability.rank",
                  "rank " + std::to_string(out->rank) + " exceeds the " +
                      std::to_string(out->num_unknowns) + " unknowns");
  }

  // What the data determine.
  if (!r.Bool(doc["determined"], "determined", &out->determined)) return false;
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
  out->undetermined.resize(und.size());
  for (std::size_t i = 0; i < und.size(); ++i) {
    Undetermined& u = out->undetermined[i];
    const std::string path = Index("undetermined_reasons", i);
    std::string quantity;
    if (!r.String(und[i], Index("undetermined", i), &u.quantity) ||
        !r.Object(reasons[i], path, {"quantity", "reason"}) ||
        !r.String(reasons[i]["quantity"], Join(path, "quantity"), &quantity) ||
        !r.String(reasons[i]["reason"], Join(path, "reason"), &u.reason)) {
      return false;
    }
    if (quantity != u.quantity) {
      return r.Fail(Join(path, "quantity"),
                    Quoted(quantity) + " differs from undetermined[" +
                        std::to_string(i) + "] " + Quoted(u.quantity));
    }
  }
  const json& outliers = doc["outliers"];
  if (!r.Array(outliers, "outliers")) return false;
  out->outliers.resize(outliers.size());
  for (std::size_t i = 0; i < outliers.size(); ++i) {
    if (!r.Integer<std::size_t>(outliers[i], Index("outliers", i), 0,
                                &out->outliers[i])) {
      return false;
    }
    if (out->outliers[i] >= out->residuals.count) {
      return r.Fail(Index("outliers", i),
                    "point index " + std::to_string(out->outliers[i]) +
                        " is not below residuals.count " +
                        std::to_string(out->residuals.count));
    }
  }

  // The solver.
  const json& sv = doc["solver"];
  SolverSummary& s = out->summary;
  std::string start, termination;
  if (!r.Object(sv, "solver",
                {"name", "progressive", "stages", "start", "iterations",
                 "evaluations", "seconds", "termination", "message",
                 "initial_cost", "final_cost"}) ||
      !r.String(sv["name"], "solver.name", &s.solver) ||
      !r.String(sv["progressive"], "solver.progressive", &s.progressive) ||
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
  return true;
}

Status ParseDocument(std::string_view text, std::string_view source,
                     CalibrationResult* result) {
  StrictDomBuilder builder;
  const bool parsed =
      json::sax_parse(text.data(), text.data() + text.size(), &builder);
  if (!parsed) {
    if (!builder.duplicate_key().empty()) {
      return Status::ParseError(std::string(source) + ": key '" +
                                builder.duplicate_key() +
                                "' appears twice; a calibration file holds "
                                "each key once");
    }
    return Status::ParseError(
        std::string(source) + ":" + LineColumn(text, builder.error_position()) +
        ": not valid JSON: " + StripNlohmannPrefix(builder.error_message()));
  }
  const json& doc = builder.root();
  Reader r(source);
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
  if (!r.Object(
          doc, "",
          {"format", "version", "model", "sphere_radius", "tip_radius",
           "sphere_center", "matrix", "axes", "offsets", "model_parameters",
           "residuals", "std_dev", "identifiability", "determined",
           "undetermined", "undetermined_reasons", "outliers", "solver"}) ||
      !r.Integer<int>(doc["version"], "version", 0, &version)) {
    return r.status();
  }
  if (version != kVersion) {
    r.Fail("version", "version " + std::to_string(version) +
                          " is not supported; this probecal reads version " +
                          std::to_string(kVersion));
    return r.status();
  }
  CalibrationResult out;
  if (!ReadCalibrationBody(doc, r, &out)) return r.status();
  *result = std::move(out);
  return Status::Ok();
}

// --- The core's struct and the C header ------------------------------------

Status CheckApplicable(const CalibrationResult& r, int max_orientations,
                       const std::string& capacity_note) {
  if (!r.machine_from_probe.allFinite()) {
    return Status::InvalidArgument("the calibration matrix is not finite");
  }
  if (!std::isfinite(r.tip_radius) || !(r.tip_radius > 0.0)) {
    return Status::InvalidArgument(
        "the calibration's tip radius is not a positive number");
  }
  if (r.offsets.empty()) {
    return Status::InvalidArgument(
        "the calibration has no orientation (offsets is empty)");
  }
  if (r.offsets.size() > static_cast<std::size_t>(max_orientations)) {
    return Status::InvalidArgument("the calibration has " +
                                   std::to_string(r.offsets.size()) +
                                   " head orientations; " + capacity_note +
                                   " " + std::to_string(max_orientations));
  }
  for (std::size_t k = 0; k < r.offsets.size(); ++k) {
    if (!r.offsets[k].allFinite()) {
      return Status::InvalidArgument("the offset of orientation " +
                                     std::to_string(k) + " is not finite");
    }
  }
  if (r.offsets[0] != Eigen::Vector3d::Zero()) {
    return Status::InvalidArgument(
        "the reference orientation's offset (offsets[0]) is not zero");
  }
  return Status::Ok();
}

// %.17g, without the locale's say in the decimal point.
std::string Digits(double v, int precision = 17) {
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof(buffer), v,
                                    std::chars_format::general, precision);
  return std::string(buffer, result.ptr);
}

// Text safe inside a C block comment: no "*/", no control characters.
std::string CommentSafe(std::string_view s) {
  std::string out;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const unsigned char c = static_cast<unsigned char>(s[i]);
    if (c < 0x20 || c == 0x7F) {
      out += '?';
    } else {
      out += s[i];
      if (s[i] == '*' && i + 1 < s.size() && s[i + 1] == '/') out += ' ';
    }
  }
  return out;
}

std::string_view BaseName(std::string_view path) {
  const std::size_t slash = path.find_last_of('/');
  return slash == std::string_view::npos ? path : path.substr(slash + 1);
}

std::string IncludeGuard(std::string_view header_name) {
  std::string guard = "PROBECAL_";
  const std::string_view base = BaseName(header_name);
  if (base.empty() || base == "-") return guard + "CALIBRATION_H_";
  for (const char c : base) {
    guard +=
        std::isalnum(static_cast<unsigned char>(c)) &&
                static_cast<unsigned char>(c) < 0x80
            ? static_cast<char>(std::toupper(static_cast<unsigned char>(c)))
            : '_';
  }
  return guard + "_";
}

std::string Triple(const Eigen::Vector3d& v) {
  return "{" + Digits(v(0)) + ", " + Digits(v(1)) + ", " + Digits(v(2)) + "}";
}

}  // namespace

Status ParseCalibrationJson(std::string_view text, std::string_view source_name,
                            CalibrationResult* result) {
  if (result == nullptr) {
    return Status::InvalidArgument("ParseCalibrationJson: result is null");
  }
  // nlohmann reports through the SAX builder and the reader checks types
  // before every access; this is the boundary's guard all the same.
  try {
    return ParseDocument(text, source_name, result);
  } catch (const std::exception& e) {
    return Status::ParseError(std::string(source_name) + ": " + e.what());
  }
}

Status ReadCalibrationJson(const std::string& path, CalibrationResult* result) {
  if (result == nullptr) {
    return Status::InvalidArgument("ReadCalibrationJson: result is null");
  }
  std::string text;
  const Status status = ReadFile(path, &text);
  if (!status.ok()) return status;
  return ParseCalibrationJson(text, path, result);
}

Status ToProbeCalibration(const CalibrationResult& result,
                          FullProbeCalibration* calibration) {
  if (calibration == nullptr) {
    return Status::InvalidArgument("ToProbeCalibration: calibration is null");
  }
  const Status status = CheckApplicable(result, kMaxCalibrationOrientations,
                                        "a calibration holds at most");
  if (!status.ok()) return status;
  calibration->SetIdentity();
  calibration->machine_from_probe = result.machine_from_probe;
  calibration->tip_radius = result.tip_radius;
  calibration->num_orientations = static_cast<int>(result.offsets.size());
  for (std::size_t k = 0; k < result.offsets.size(); ++k) {
    calibration->offset_in_machine[k] = result.offsets[k];
  }
  return Status::Ok();
}

Status CalibrationToCHeader(const CalibrationResult& r,
                            std::string_view source_name,
                            std::string_view header_name, std::string* text) {
  if (text == nullptr) {
    return Status::InvalidArgument("CalibrationToCHeader: text is null");
  }
  const Status status =
      CheckApplicable(r, PROBECAL_C_MAX_ORIENTATIONS,
                      "the C API (probecal/core/c_api.h) holds at most "
                      "PROBECAL_C_MAX_ORIENTATIONS =");
  if (!status.ok()) return status;
  const std::string guard = IncludeGuard(header_name);
  const std::string_view base = BaseName(header_name);
  const char* model = core::ModelName(r.model);
  std::string undetermined;
  for (const Undetermined& u : r.undetermined) {
    undetermined += (undetermined.empty() ? "" : ", ") + u.quantity;
  }
  const int n = static_cast<int>(r.offsets.size());

  std::string h;
  h +=
      "/* " +
      CommentSafe(base.empty() || base == "-" ? "probecal calibration" : base) +
      ": a probe calibration as constants for the probecal C API\n";
  h += " * (probecal/core/c_api.h), written by `probecal export --format "
       "c-header`.\n";
  h += " * Do not edit: export the calibration file again instead.\n *\n";
  h += " *   source        " + CommentSafe(BaseName(source_name)) + "\n";
  h += " *   model         " + std::string(model ? model : "unknown") + "\n";
  h += " *   determined    " + std::string(r.determined ? "yes" : "NO") +
       (undetermined.empty() ? ""
                             : " (not determined by the data: " +
                                   CommentSafe(undetermined) + ")") +
       "\n";
  h += " *   sphere radius " + Digits(r.sphere_radius) + " mm\n";
  h += " *   residuals     " + std::to_string(r.residuals.count) +
       " points, rms " +
       (std::isfinite(r.residuals.rms) ? Digits(r.residuals.rms, 4) + " mm"
                                       : std::string("n/a")) +
       "\n";
  h += " *   solver        " + CommentSafe(r.summary.solver) + ", " +
       TerminationTypeName(r.summary.termination) + "\n";
  h += " *   orientations  " + std::to_string(n) + "\n *\n";
  h += " * tip = scale + A deflection + offset[orientation] (mm), with\n";
  h += " * probecal_tip_centre() and probecal_surface_point(); link\n";
  h += " * probecal::core_c.\n */\n";
  h += "#ifndef " + guard + "\n#define " + guard + "\n\n";
  h += "#include \"probecal/core/c_api.h\"\n\n";
  h += "static const probecal_calibration PROBECAL_CALIBRATION = {\n";
  h += "    /* machine_from_probe A, row-major */\n    {";
  for (int row = 0; row < 3; ++row) {
    h += row ? ",\n     " : "";
    for (int col = 0; col < 3; ++col) {
      h += (col ? ", " : "") + Digits(r.machine_from_probe(row, col));
    }
  }
  h += "},\n";
  h += "    /* tip_radius, mm */\n    " + Digits(r.tip_radius) + ",\n";
  h += "    /* num_orientations */\n    " + std::to_string(n) + ",\n";
  h += "    /* offset_in_machine[orientation], mm; [0] is the reference */\n";
  h += "    {";
  for (int k = 0; k < n; ++k) {
    h += (k ? ",\n     " : "") + Triple(r.offsets[k]);
  }
  h += "}};\n\n#endif /* " + guard + " */\n";
  *text = std::move(h);
  return Status::Ok();
}

Status WriteCalibrationCHeader(const std::string& path,
                               const CalibrationResult& result,
                               std::string_view source_name) {
  std::string text;
  const Status status = CalibrationToCHeader(result, source_name, path, &text);
  if (!status.ok()) return status;
  return WriteFileAtomically(path, text);
}

}  // namespace probecal
