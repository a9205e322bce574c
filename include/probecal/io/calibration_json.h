// Calibration results as JSON (units mm, matrices row-major), the format that
// `probecal calibrate --json` writes and `probecal apply` reads (format
// version 2; docs/calibration_json.md):
//
// {"format": "probecal-calibration", "version": 2,
//  "model" (paper5|rigid|linear|quadratic),
//  "orientation_model" (offset|frame|tip), "sphere_radius", "tip_radius",
//  "sphere_center": [3], "matrix": [[3],[3],[3]],
//  "axes": {"x": [3], "y": [3], "z": [3]}, "model_parameters": [...],
//  "quadratic": [[6],[6],[6]] (quadratic model only: rows machine x, y, z,
//               columns in the order of core::QuadraticTermsOf),
//  "offsets": [[3], ...] (index = orientation, [0] = [0,0,0]),
//  "orientations": [{"index", "matrix", "axes", "tip_radius",
//                    "model_parameters", "quadratic" (quadratic model),
//                    "offset": [3],
//                    "std_dev": {"matrix", "axes", "tip_radius", "offset",
//                                "quadratic" (quadratic model)},
//                    "residuals": {"count", "mean", "rms", "se"} or null,
//                    "determined", "undetermined": [strings]}, ...]
//                  (one per orientation; in the offset model each entry
//                  repeats the shared frame; "undetermined": the
//                  orientation's own quantities and the shared ones, not
//                  the other orientations' offsets),
//  "residuals": {"count", "rms", "max_abs", "form", "rms_inliers",
//                "by_orientation": [{"orientation", "count", "mean", "rms",
//                                    "se"}],
//                "by_depth": [{"depth_min", "depth_max", "count", "mean",
//                              "rms", "se"}],
//                "by_group": [{"group", "count", "mean", "rms", "se"}]},
//  "std_dev": {"tip_radius", "sphere_center": [3], "matrix": [[3],[3],[3]],
//              "axes": {...}, "offsets": [[3], ...],
//              "quadratic" (quadratic model)},
//  "identifiability": {"unknowns", "rank", "condition_number",
//                      "residual_sigma", "max_deflection"},
//  "determined": bool, "undetermined": [strings],
//  "undetermined_reasons": [{"quantity", "reason", "orientation" (-1:
//                            shared)}],
//  "outliers": [indices],
//  "outlier_lines": [1-based lines of the outliers in the dataset file],
//  "adequate": bool,
//  "inadequacies": [{"check", "detail", "statistic", "p_value"}],
//  "adequacy": {"p_threshold", "checks": [{"check", "detail", "statistic",
//                                          "p_value", "failed"}]},
//  "probe_noise_bias_sd",
//  "model_selection": {"criterion", "chosen", "candidates": [{"model",
//                      "orientation_model", "unknowns", "sigma",
//                      "criterion", "adequate", "determined", "solved",
//                      "message"}]} (--model auto only),
//  "solver": {"name", "progressive", "stages": [{"points", "iterations",
//             "evaluations", "seconds", "cost"}], "start", "iterations",
//             "evaluations", "seconds",
//             "termination", "message", "initial_cost", "final_cost",
//             "loss", "loss_scale", "loss_scale_from_data",
//             "excluded_points", "noise_weighted", "scale_noise",
//             "probe_noise"}},
//  "calibrated_at": "YYYY-MM-DDTHH:MM:SSZ" (UTC)}
//
// The top-level frame keys describe orientation 0 (the reference), so a
// reader of version 1 files finds what it knew there.
//
// Reading accepts exactly that, and version 1 files (without
// "orientation_model", "orientations", "quadratic", "model_selection" and
// the reasons' "orientation": one frame shared by every orientation): every
// key present, no other key, no key twice, "format" "probecal-calibration",
// arrays of the documented shapes, integers where integers are written, a
// known model, orientation model and start and termination names. The
// model-adequacy keys (residuals' "rms_inliers" and breakdowns,
// "outlier_lines", "adequate", "inadequacies", "adequacy",
// "probe_noise_bias_sd", the solver's loss and noise keys) and
// "calibrated_at" may be absent, as in files written before they existed:
// they then read as a result's defaults (adequate, no checks, no loss, no
// noise given) and no date.
// "scale_noise" and "probe_noise" are null when not given. The calibration
// proper (radii, center, matrices, axes, offsets, model parameters) must be
// finite, the radii positive, offsets[0] zero, each matrix (and Q) that of
// its model parameters and the axes its unit columns (relative tolerance
// 1e-9, as core::FormTolerance); in the frame model every tip radius equals
// orientation 0's. What "orientations" repeats of the other keys (offsets,
// their sds, the residual breakdown, the undetermined quantities, orientation
// 0's frame, and in the offset model the shared frame) must be exactly what
// they give. Statistics (residuals, std_dev, identifiability, solver times
// and costs, the adequacy's statistics and p-values, the candidates' sigma
// and criterion) may be null, which the writer writes for a non-finite
// value; they read as NaN.
//
// The calibration as the core's apply struct: io/core_calibration.h; as a C
// header: io/c_header_export.h.
#ifndef PROBECAL_IO_CALIBRATION_JSON_H_
#define PROBECAL_IO_CALIBRATION_JSON_H_

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "probecal/calibration/calibration.h"
#include "probecal/io/csv.h"
#include "probecal/status.h"

namespace probecal {

// `point_lines`: each point's 1-based line in its dataset file (dataset
// order, as ReadDatasetCsv gives them), for "outlier_lines"; empty (or too
// short for an outlier): the key is left out. `calibrated_at`: the
// "calibrated_at" date (CalibrationDate); empty: the key is left out.
std::string CalibrationToJson(
    const CalibrationResult& result,
    const DatasetLines& point_lines = DatasetLines(),
    std::string_view calibrated_at = std::string_view());

// Writes CalibrationToJson(result, point_lines, calibrated_at) to `path`,
// whole or not at all.
Status WriteCalibrationJson(const std::string& path,
                            const CalibrationResult& result,
                            const DatasetLines& point_lines = DatasetLines(),
                            std::string_view calibrated_at =
                                std::string_view());

// "YYYY-MM-DDTHH:MM:SSZ" for `seconds` since 1970-01-01T00:00:00Z, in
// [0, kMaxDateSeconds] (years 1970 to 9999).
inline constexpr std::int64_t kMaxDateSeconds = 253402300799;
std::string UtcDateText(std::int64_t seconds);

// The date a calibration made now records: SOURCE_DATE_EPOCH's (seconds
// since 1970, UTC) when that environment variable is set, so that outputs
// can be reproduced, else the clock's. kInvalidArgument, naming the
// variable, when it is set but not a decimal integer in [0,
// kMaxDateSeconds].
Status CalibrationDate(std::string* utc);

// Parses calibration JSON held in memory; `source_name` is used in messages.
// On error `result` is left untouched and the message names the source and
// either `line:column` (not JSON) or the key, e.g. `std_dev.matrix[2][0]`.
// Fields the file does not hold (point_residuals, summary.ceres_report) are
// left empty. With `outlier_lines`, the file's "outlier_lines" (empty when
// the file has none); with `calibrated_at`, its "calibrated_at" (empty when
// it has none; a date that is not of the form above, or not a date of the
// calendar, is an error).
Status ParseCalibrationJson(std::string_view text, std::string_view source_name,
                            CalibrationResult* result,
                            std::vector<std::size_t>* outlier_lines = nullptr,
                            std::string* calibrated_at = nullptr);

// Reads a calibration written by WriteCalibrationJson.
Status ReadCalibrationJson(const std::string& path, CalibrationResult* result,
                           std::vector<std::size_t>* outlier_lines = nullptr,
                           std::string* calibrated_at = nullptr);

}  // namespace probecal

#endif  // PROBECAL_IO_CALIBRATION_JSON_H_
