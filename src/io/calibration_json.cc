#include "probecal/io/calibration_json.h"

#include <nlohmann/json.hpp>

#include "io/json_values.h"
#include "probecal/core/probe_model.h"
#include "probecal/io/atomic_file.h"

namespace probecal {
namespace {

using nlohmann::json;

}  // namespace

std::string CalibrationToJson(const CalibrationResult& r) {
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
        {"form", internal::JsonNumber(r.residuals.form)}}},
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
