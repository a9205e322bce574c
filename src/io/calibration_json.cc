#include "probecal/io/calibration_json.h"

#include <cmath>
#include <nlohmann/json.hpp>

#include "probecal/io/atomic_file.h"

namespace probecal {
namespace {

using nlohmann::json;

// Non-finite numbers have no JSON form; a calibration never holds one on
// success, but a standard deviation may be infinite in principle.
json Number(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

json Vector(const Eigen::Vector3d& v) {
  return json::array({Number(v(0)), Number(v(1)), Number(v(2))});
}

json Matrix(const Eigen::Matrix3d& m) {
  json rows = json::array();
  for (int r = 0; r < 3; ++r) rows.push_back(Vector(m.row(r).transpose()));
  return rows;
}

json Axes(const Eigen::Matrix3d& columns) {
  return json{{"x", Vector(columns.col(0))},
              {"y", Vector(columns.col(1))},
              {"z", Vector(columns.col(2))}};
}

}  // namespace

std::string CalibrationToJson(const CalibrationResult& r) {
  json offsets = json::array();
  for (const Eigen::Vector3d& o : r.offsets) offsets.push_back(Vector(o));
  json offsets_sd = json::array();
  for (const Eigen::Vector3d& o : r.offsets_sd) offsets_sd.push_back(Vector(o));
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
                          {"seconds", Number(st.seconds)},
                          {"cost", Number(st.cost)}});
  }
  json doc = {
      {"format", "probecal-calibration"},
      {"version", 1},
      {"model", core::ModelName(r.model)},
      {"sphere_radius", Number(r.sphere_radius)},
      {"tip_radius", Number(r.tip_radius)},
      {"sphere_center", Vector(r.sphere_center)},
      {"matrix", Matrix(r.machine_from_probe)},
      {"axes", Axes(r.unit_axes)},
      {"offsets", offsets},
      {"model_parameters", r.model_parameters},
      {"residuals",
       {{"count", r.residuals.count},
        {"rms", Number(r.residuals.rms)},
        {"max_abs", Number(r.residuals.max_abs)},
        {"form", Number(r.residuals.form)}}},
      {"std_dev",
       {{"tip_radius", Number(r.tip_radius_sd)},
        {"sphere_center", Vector(r.sphere_center_sd)},
        {"matrix", Matrix(r.matrix_sd)},
        {"axes", Axes(r.unit_axes_sd)},
        {"offsets", offsets_sd}}},
      {"identifiability",
       {{"unknowns", r.num_unknowns},
        {"rank", r.rank},
        {"condition_number", Number(r.condition_number)},
        {"residual_sigma", Number(r.residual_sigma)},
        {"max_deflection", Number(r.max_deflection)}}},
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
        {"seconds", Number(r.summary.seconds)},
        {"termination", TerminationTypeName(r.summary.termination)},
        {"message", r.summary.message},
        {"initial_cost", Number(r.summary.initial_cost)},
        {"final_cost", Number(r.summary.final_cost)}}},
  };
  // 17 significant digits: doubles read back bit for bit.
  return doc.dump(2) + "\n";
}

Status WriteCalibrationJson(const std::string& path,
                            const CalibrationResult& result) {
  return WriteFileAtomically(path, CalibrationToJson(result));
}

}  // namespace probecal
