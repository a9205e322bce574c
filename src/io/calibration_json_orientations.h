// The parts of the calibration JSON (io/calibration_json.h) that format
// version 2 added: the per-orientation list, the quadratic terms and the
// model selection. The writer (calibration_json.cc) builds them; the reader
// (calibration_json_reader.cc) reads the frames from them and checks the
// rest, which repeats the file's other keys, against what the writer builds
// from the calibration it has read.
#ifndef PROBECAL_SRC_IO_CALIBRATION_JSON_ORIENTATIONS_H_
#define PROBECAL_SRC_IO_CALIBRATION_JSON_ORIENTATIONS_H_

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <vector>

#include "probecal/calibration/calibration.h"

namespace probecal::internal {

// 3 rows (machine x, y, z) of 6 columns in the order of core::QuadraticTermsOf.
nlohmann::json JsonQuadratic(const Eigen::Matrix<double, 3, 6>& q);

// The undetermined quantities that orientation k's calibration depends on:
// those of orientation k and the shared ones (Undetermined::orientation -1),
// without the offsets of the other orientations.
std::vector<Undetermined> UndeterminedOfOrientation(
    const CalibrationUncertainty& unc, int k);

// The "orientations" list: one entry per orientation (one per offset), each
// its frame, offset, their sds, its residuals and what it leaves undetermined.
nlohmann::json JsonOrientations(const CalibrationResult& r);

// The "model_selection" object (ModelSelection::used).
nlohmann::json JsonModelSelection(const ModelSelection& selection);

}  // namespace probecal::internal

#endif  // PROBECAL_SRC_IO_CALIBRATION_JSON_ORIENTATIONS_H_
