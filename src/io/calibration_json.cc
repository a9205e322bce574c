#include "probecal/io/calibration_json.h"

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <system_error>
#include <utility>
#include <vector>

#include "io/calibration_json_orientations.h"
#include "io/json_values.h"
#include "probecal/core/probe_model.h"
#include "probecal/io/atomic_file.h"

namespace probecal {
namespace {

using nlohmann::json;

// A residual breakdown; `key` names its id ("orientation", "group"), null for
// the depth bands, which are named by their |p| range.
json JsonBreakdowns(const std::vector<ResidualBreakdown>& parts,
                    const char* key) {
  json list = json::array();
  for (const ResidualBreakdown& b : parts) {
    json item = {{"count", b.count},
                 {"mean", internal::JsonNumber(b.mean)},
                 {"rms", internal::JsonNumber(b.rms)},
                 {"se", internal::JsonNumber(b.se)}};
    if (key != nullptr) {
      item[key] = b.id;
    } else {
      item["depth_min"] = internal::JsonNumber(b.depth_min);
      item["depth_max"] = internal::JsonNumber(b.depth_max);
    }
    list.push_back(std::move(item));
  }
  return list;
}

json JsonChecks(const std::vector<AdequacyCheck>& checks, bool with_failed) {
  json list = json::array();
  for (const AdequacyCheck& c : checks) {
    json item = {{"check", c.check},
                 {"detail", c.detail},
                 {"statistic", internal::JsonNumber(c.statistic)},
                 {"p_value", internal::JsonNumber(c.p_value)}};
    if (with_failed) item["failed"] = c.failed;
    list.push_back(std::move(item));
  }
  return list;
}

json JsonOptional(const std::optional<double>& v) {
  return v ? internal::JsonNumber(*v) : json(nullptr);
}

// `value` in decimal, zero-padded to `width` digits.
std::string Padded(std::int64_t value, int width) {
  std::string digits = std::to_string(value);
  if (static_cast<int>(digits.size()) < width) {
    digits.insert(0, static_cast<std::size_t>(width) - digits.size(), '0');
  }
  return digits;
}

constexpr char kDateEpochVariable[] = "SOURCE_DATE_EPOCH";

}  // namespace

std::string UtcDateText(std::int64_t seconds) {
  seconds = std::clamp<std::int64_t>(seconds, 0, kMaxDateSeconds);
  const std::int64_t day_seconds = seconds % 86400;
  // The proleptic Gregorian date of a day count (H. Hinnant's
  // civil_from_days), in eras of 400 years from 0000-03-01.
  const std::int64_t z = seconds / 86400 + 719468;
  const std::int64_t era = z / 146097;
  const std::int64_t day_of_era = z - era * 146097;
  const std::int64_t year_of_era =
      (day_of_era - day_of_era / 1460 + day_of_era / 36524 -
       day_of_era / 146096) /
      365;
  const std::int64_t day_of_year =
      day_of_era - (365 * year_of_era + year_of_era / 4 - year_of_era / 100);
  const std::int64_t month_from_march = (5 * day_of_year + 2) / 153;
  const std::int64_t day = day_of_year - (153 * month_from_march + 2) / 5 + 1;
  const std::int64_t month =
      month_from_march < 10 ? month_from_march + 3 : month_from_march - 9;
  const std::int64_t year = year_of_era + era * 400 + (month <= 2 ? 1 : 0);
  return Padded(year, 4) + "-" + Padded(month, 2) + "-" + Padded(day, 2) +
         "T" + Padded(day_seconds / 3600, 2) + ":" +
         Padded(day_seconds / 60 % 60, 2) + ":" + Padded(day_seconds % 60, 2) +
         "Z";
}

Status CalibrationDate(std::string* utc) {
  if (utc == nullptr) {
    return Status::InvalidArgument("CalibrationDate: utc is null");
  }
  const char* epoch = std::getenv(kDateEpochVariable);
  std::int64_t seconds = 0;
  if (epoch == nullptr) {
    seconds = std::chrono::duration_cast<std::chrono::seconds>(
                  std::chrono::system_clock::now().time_since_epoch())
                  .count();
  } else {
    const std::string_view text(epoch);
    const auto [end, error] =
        std::from_chars(text.data(), text.data() + text.size(), seconds);
    if (text.empty() || text.front() == '-' || error != std::errc() ||
        end != text.data() + text.size() || seconds > kMaxDateSeconds) {
      return Status::InvalidArgument(
          std::string(kDateEpochVariable) + " is '" + std::string(text) +
          "'; expected the seconds since 1970-01-01T00:00:00Z, a decimal "
          "integer from 0 to " +
          std::to_string(kMaxDateSeconds));
    }
  }
  *utc = UtcDateText(seconds);
  return Status::Ok();
}

std::string CalibrationToJson(const CalibrationResult& r,
                              const DatasetLines& point_lines,
                              std::string_view calibrated_at) {
  const CalibrationParameters& p = r.parameters;
  const CalibrationUncertainty& unc = r.uncertainty;
  // The top-level keys describe the reference orientation; "orientations"
  // holds every orientation's.
  const ProbeFrame& frame = p.frame();
  const FrameUncertainty& frame_sd = unc.frame();
  json offsets = json::array();
  for (const Eigen::Vector3d& o : p.offsets)
    offsets.push_back(internal::JsonVector(o));
  json offsets_sd = json::array();
  for (const Eigen::Vector3d& o : unc.offsets_sd)
    offsets_sd.push_back(internal::JsonVector(o));
  json undetermined = json::array();
  json undetermined_detail = json::array();
  for (const Undetermined& u : unc.undetermined) {
    undetermined.push_back(u.quantity);
    undetermined_detail.push_back(json{{"quantity", u.quantity},
                                       {"reason", u.reason},
                                       {"orientation", u.orientation}});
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
      {"version", 2},
      {"format_version", 2},
      {"model", core::ModelName(p.model)},
      {"orientation_model", OrientationModelName(p.orientation_model)},
      {"sphere_radius", internal::JsonNumber(p.sphere_radius)},
      {"tip_radius", internal::JsonNumber(frame.tip_radius)},
      {"sphere_center", internal::JsonVector(p.sphere_center)},
      {"matrix", internal::JsonMatrix(frame.machine_from_probe)},
      {"axes", internal::JsonAxes(frame.unit_axes)},
      {"offsets", offsets},
      {"model_parameters", frame.model_parameters},
      {"residuals",
       {{"count", r.residuals.count},
        {"rms", internal::JsonNumber(r.residuals.rms)},
        {"max_abs", internal::JsonNumber(r.residuals.max_abs)},
        {"form", internal::JsonNumber(r.residuals.form)},
        {"rms_inliers", internal::JsonNumber(r.residuals.rms_inliers)},
        {"by_orientation",
         JsonBreakdowns(r.adequacy.by_orientation, "orientation")},
        {"by_depth", JsonBreakdowns(r.adequacy.by_depth, nullptr)},
        {"by_group", JsonBreakdowns(r.adequacy.by_group, "group")}}},
      {"std_dev",
       {{"tip_radius", internal::JsonNumber(frame_sd.tip_radius_sd)},
        {"sphere_center", internal::JsonVector(unc.sphere_center_sd)},
        {"matrix", internal::JsonMatrix(frame_sd.matrix_sd)},
        {"axes", internal::JsonAxes(frame_sd.unit_axes_sd)},
        {"offsets", offsets_sd}}},
      {"identifiability",
       {{"unknowns", unc.num_unknowns},
        {"rank", unc.rank},
        {"condition_number", internal::JsonNumber(unc.condition_number)},
        {"residual_sigma", internal::JsonNumber(r.residuals.sigma)},
        {"max_deflection", internal::JsonNumber(r.max_deflection)}}},
      {"determined", unc.determined},
      {"undetermined", undetermined},
      {"undetermined_reasons", undetermined_detail},
      {"outliers", r.outliers},
      {"adequate", r.adequacy.adequate},
      {"inadequacies", JsonChecks(r.adequacy.inadequacies, false)},
      {"adequacy",
       {{"p_threshold", internal::JsonNumber(r.adequacy.p_threshold)},
        {"checks", JsonChecks(r.adequacy.checks, true)}}},
      {"probe_noise_bias_sd", internal::JsonNumber(r.probe_noise_bias_sd)},
      {"solver",
       {{"name", SolverTypeName(r.summary.solver)},
        {"progressive", ProgressiveOrderName(r.summary.progressive)},
        {"stages", stages},
        {"start", StartKindName(r.summary.start)},
        {"iterations", r.summary.iterations},
        {"evaluations", r.summary.evaluations},
        {"seconds", internal::JsonNumber(r.summary.seconds)},
        {"termination", TerminationTypeName(r.summary.termination)},
        {"message", r.summary.message},
        {"initial_cost", internal::JsonNumber(r.summary.initial_cost)},
        {"final_cost", internal::JsonNumber(r.summary.final_cost)},
        {"loss", LossTypeName(r.summary.loss)},
        {"loss_scale", internal::JsonNumber(r.summary.loss_scale)},
        {"loss_scale_from_data", r.summary.loss_scale_from_data},
        {"excluded_points", r.summary.excluded_points},
        {"noise_weighted", r.summary.noise_weighted},
        {"scale_noise", JsonOptional(r.summary.noise.scale)},
        {"probe_noise", JsonOptional(r.summary.noise.probe)}}},
  };
  doc["orientations"] = internal::JsonOrientations(r);
  if (core::HasQuadratic(p.model)) {
    doc["quadratic"] = internal::JsonQuadratic(frame.quadratic);
    doc["std_dev"]["quadratic"] =
        internal::JsonQuadratic(frame_sd.quadratic_sd);
  }
  if (r.model_selection.used) {
    doc["model_selection"] = internal::JsonModelSelection(r.model_selection);
  }
  // The outliers' lines in the dataset file, where the caller knows them.
  if (!point_lines.empty() &&
      std::all_of(r.outliers.begin(), r.outliers.end(),
                  [&](std::size_t i) { return i < point_lines.size(); })) {
    json lines = json::array();
    for (const std::size_t i : r.outliers) lines.push_back(point_lines[i]);
    doc["outlier_lines"] = std::move(lines);
  }
  if (!calibrated_at.empty()) doc["calibrated_at"] = calibrated_at;
  // 17 significant digits: doubles read back bit for bit.
  return doc.dump(2) + "\n";
}

Status WriteCalibrationJson(const std::string& path,
                            const CalibrationResult& result,
                            const DatasetLines& point_lines,
                            std::string_view calibrated_at) {
  return WriteFileAtomically(
      path, CalibrationToJson(result, point_lines, calibrated_at));
}

}  // namespace probecal
