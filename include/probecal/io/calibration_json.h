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
#ifndef PROBECAL_IO_CALIBRATION_JSON_H_
#define PROBECAL_IO_CALIBRATION_JSON_H_

#include <string>
#include <string_view>

#include "probecal/calibration/calibration.h"
#include "probecal/core/apply.h"
#include "probecal/dataset.h"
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

// --- The calibration as the firmware-safe core holds it --------------------

// Head orientations a calibration can hold (the dataset's ids 0..1023).
inline constexpr int kMaxCalibrationOrientations = kMaxOrientationId + 1;
// 24 KiB: allocate it, do not put it on a small stack.
using FullProbeCalibration =
    core::ProbeCalibration<double, kMaxCalibrationOrientations>;

// Fills the core's apply struct (probecal apply uses it with
// ProbeCalibration::TipCenter / SurfacePoint). Rejects a result that holds
// no usable calibration: non-finite values, a tip radius not positive, no
// offsets, more than kMaxCalibrationOrientations, offsets[0] not zero.
Status ToProbeCalibration(const CalibrationResult& result,
                          FullProbeCalibration* calibration);

// The calibration as constants for the firmware C API (core/c_api.h): a C
// header defining
//
//   static const probecal_calibration PROBECAL_CALIBRATION = {...};
//
// with the matrix row-major, doubles with 17 significant digits (they read
// back bit for bit), an include guard made from `header_name`'s file name
// and a comment naming the source file (its file name only, so that the
// output does not depend on where it was made), the model, the determined
// flag and the undetermined quantities; no date, so the same calibration
// gives the same bytes. Rejects what ToProbeCalibration rejects and more
// orientations than PROBECAL_C_MAX_ORIENTATIONS.
Status CalibrationToCHeader(const CalibrationResult& result,
                            std::string_view source_name,
                            std::string_view header_name, std::string* text);

// Writes CalibrationToCHeader(result, source_name, path) to `path`, whole or
// not at all.
Status WriteCalibrationCHeader(const std::string& path,
                               const CalibrationResult& result,
                               std::string_view source_name);

}  // namespace probecal

#endif  // PROBECAL_IO_CALIBRATION_JSON_H_
