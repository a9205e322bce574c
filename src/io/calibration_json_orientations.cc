#include "io/calibration_json_orientations.h"

#include <cstddef>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "io/json_values.h"
#include "probecal/core/probe_model.h"

namespace probecal::internal {
namespace {

using nlohmann::json;

// Orientation k's frame and its sds: the shared one when there is one.
const ProbeFrame& FrameAt(const CalibrationParameters& p, std::size_t k) {
  return k < p.frames.size() ? p.frames[k] : p.frames[0];
}
const FrameUncertainty& FrameSdAt(const CalibrationUncertainty& u,
                                  std::size_t k) {
  return k < u.frames.size() ? u.frames[k] : u.frames[0];
}

// The residual breakdown of orientation k, null when there is none.
json OrientationResiduals(const ModelAdequacy& a, std::size_t k) {
  for (const ResidualBreakdown& b : a.by_orientation) {
    if (b.id == static_cast<int>(k)) {
      return json{{"count", b.count},
                  {"mean", JsonNumber(b.mean)},
                  {"rms", JsonNumber(b.rms)},
                  {"se", JsonNumber(b.se)}};
    }
  }
  return nullptr;
}

// "offsets[j]..." for an orientation j other than k.
bool IsOtherOffset(const std::string& quantity, int k) {
  const std::string prefix = "offsets[";
  return quantity.rfind(prefix, 0) == 0 &&
         quantity.rfind(prefix + std::to_string(k) + "]", 0) != 0;
}

}  // namespace

json JsonQuadratic(const Eigen::Matrix<double, 3, 6>& q) {
  json rows = json::array();
  for (int r = 0; r < 3; ++r) {
    json row = json::array();
    for (int c = 0; c < 6; ++c) row.push_back(JsonNumber(q(r, c)));
    rows.push_back(std::move(row));
  }
  return rows;
}

std::vector<Undetermined> UndeterminedOfOrientation(
    const CalibrationUncertainty& unc, int k) {
  std::vector<Undetermined> list;
  for (const Undetermined& u : unc.undetermined) {
    if (u.orientation == k ||
        (u.orientation == -1 && !IsOtherOffset(u.quantity, k))) {
      list.push_back(u);
    }
  }
  return list;
}

json JsonOrientations(const CalibrationResult& r) {
  const CalibrationParameters& p = r.parameters;
  const CalibrationUncertainty& unc = r.uncertainty;
  const bool quadratic = core::HasQuadratic(p.model);
  json list = json::array();
  for (std::size_t k = 0; k < p.offsets.size(); ++k) {
    const ProbeFrame& frame = FrameAt(p, k);
    const FrameUncertainty& sd = FrameSdAt(unc, k);
    const Eigen::Vector3d offset_sd =
        k < unc.offsets_sd.size()
            ? unc.offsets_sd[k]
            : Eigen::Vector3d::Constant(
                  std::numeric_limits<double>::quiet_NaN());
    json std_dev = {{"matrix", JsonMatrix(sd.matrix_sd)},
                    {"axes", JsonAxes(sd.unit_axes_sd)},
                    {"tip_radius", JsonNumber(sd.tip_radius_sd)},
                    {"offset", JsonVector(offset_sd)}};
    json undetermined = json::array();
    for (const Undetermined& u :
         UndeterminedOfOrientation(unc, static_cast<int>(k))) {
      undetermined.push_back(u.quantity);
    }
    // Undetermined without a named quantity: nothing is known per orientation.
    const bool determined = undetermined.empty() &&
                            (unc.determined || !unc.undetermined.empty());
    json entry = {{"index", k},
                  {"matrix", JsonMatrix(frame.machine_from_probe)},
                  {"axes", JsonAxes(frame.unit_axes)},
                  {"tip_radius", JsonNumber(frame.tip_radius)},
                  {"model_parameters", JsonNumbers(frame.model_parameters)},
                  {"offset", JsonVector(p.offsets[k])},
                  {"residuals", OrientationResiduals(r.adequacy, k)},
                  {"determined", determined},
                  {"undetermined", std::move(undetermined)}};
    if (quadratic) {
      entry["quadratic"] = JsonQuadratic(frame.quadratic);
      std_dev["quadratic"] = JsonQuadratic(sd.quadratic_sd);
    }
    entry["std_dev"] = std::move(std_dev);
    list.push_back(std::move(entry));
  }
  return list;
}

json JsonModelSelection(const ModelSelection& selection) {
  json candidates = json::array();
  for (const ModelCandidate& c : selection.candidates) {
    candidates.push_back(
        json{{"model", core::ModelName(c.model)},
             {"orientation_model", OrientationModelName(c.orientations)},
             {"unknowns", c.unknowns},
             {"sigma", JsonNumber(c.sigma)},
             {"criterion", JsonNumber(c.criterion)},
             {"adequate", c.adequate},
             {"determined", c.determined},
             {"solved", c.solved},
             {"message", c.message}});
  }
  return json{{"criterion", selection.criterion},
              {"chosen", selection.chosen},
              {"candidates", std::move(candidates)}};
}

}  // namespace probecal::internal
