#include "probecal/io/calibration_json.h"

#include <algorithm>
#include <cstddef>
#include <nlohmann/json.hpp>
#include <optional>
#include <utility>
#include <vector>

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

}  // namespace

std::string CalibrationToJson(const CalibrationResult& r,
                              const DatasetLines& point_lines) {
  const CalibrationParameters& p = r.parameters;
  const CalibrationUncertainty& unc = r.uncertainty;
  // The file holds one frame: the reference orientation's.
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
      {"model", core::ModelName(p.model)},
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
  // The outliers' lines in the dataset file, where the caller knows them.
  if (!point_lines.empty() &&
      std::all_of(r.outliers.begin(), r.outliers.end(),
                  [&](std::size_t i) { return i < point_lines.size(); })) {
    json lines = json::array();
    for (const std::size_t i : r.outliers) lines.push_back(point_lines[i]);
    doc["outlier_lines"] = std::move(lines);
  }
  // 17 significant digits: doubles read back bit for bit.
  return doc.dump(2) + "\n";
}

Status WriteCalibrationJson(const std::string& path,
                            const CalibrationResult& result,
                            const DatasetLines& point_lines) {
  return WriteFileAtomically(path, CalibrationToJson(result, point_lines));
}

}  // namespace probecal
