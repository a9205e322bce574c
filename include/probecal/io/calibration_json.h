// Calibration results as JSON (units mm, matrices row-major), the format that
// `probecal calibrate --json` writes and `probecal apply` reads:
//
// {"model", "sphere_radius", "tip_radius", "sphere_center": [3],
//  "matrix": [[3],[3],[3]], "axes": {"x": [3], "y": [3], "z": [3]},
//  "offsets": [[3], ...] (index = orientation, [0] = [0,0,0]),
//  "residuals": {"count", "rms", "max_abs", "form"},
//  "std_dev": {"tip_radius", "sphere_center": [3], "matrix": [[3],[3],[3]],
//              "axes": {...}, "offsets": [[3], ...]},
//  "identifiability": {"unknowns", "rank", "condition_number",
//                      "residual_sigma", "max_deflection"},
//  "determined": bool, "undetermined": [strings], "outliers": [indices],
//  "solver": {"name", "progressive", "stages": [{"points", "iterations",
//             "evaluations", "seconds", "cost"}], "start", "iterations",
//             "evaluations", "seconds",
//             "termination", "message", "initial_cost", "final_cost"}}
//
// Reading accepts exactly that: every key present, no other key, no key
// twice, "format" "probecal-calibration" and "version" 1, arrays of the
// documented shapes, integers where integers are written, a known model and
// start and termination names. The calibration proper (radii, centre, matrix,
// axes, offsets, model parameters) must be finite, the radii positive,
// offsets[0] zero, the matrix that of the model's parameters and the axes its
// unit columns (relative tolerance 1e-9, as core::FormTolerance). Statistics
// (residuals, std_dev, identifiability, solver times and costs) may be null,
// which the writer writes for a non-finite value; they read as NaN.
//
// The calibration as the core's apply struct: io/core_calibration.h; as a C
// header: io/c_header_export.h.
#ifndef PROBECAL_IO_CALIBRATION_JSON_H_
#define PROBECAL_IO_CALIBRATION_JSON_H_

#include <string>
#include <string_view>

#include "probecal/calibration/calibration.h"
#include "probecal/status.h"

namespace probecal {

std::string CalibrationToJson(const CalibrationResult& result);

// Writes CalibrationToJson(result) to `path`, whole or not at all.
Status WriteCalibrationJson(const std::string& path,
                            const CalibrationResult& result);

// Parses calibration JSON held in memory; `source_name` is used in messages.
// On error `result` is left untouched and the message names the source and
// either `line:column` (not JSON) or the key, e.g. `std_dev.matrix[2][0]`.
// Fields the file does not hold (point_residuals, summary.ceres_report) are
// left empty.
Status ParseCalibrationJson(std::string_view text, std::string_view source_name,
                            CalibrationResult* result);

// Reads a calibration written by WriteCalibrationJson.
Status ReadCalibrationJson(const std::string& path, CalibrationResult* result);

}  // namespace probecal

#endif  // PROBECAL_IO_CALIBRATION_JSON_H_
