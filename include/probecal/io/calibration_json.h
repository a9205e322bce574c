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
#ifndef PROBECAL_IO_CALIBRATION_JSON_H_
#define PROBECAL_IO_CALIBRATION_JSON_H_

#include <string>

#include "probecal/calibration/calibration.h"
#include "probecal/status.h"

namespace probecal {

std::string CalibrationToJson(const CalibrationResult& result);

// Writes CalibrationToJson(result) to `path`, whole or not at all.
Status WriteCalibrationJson(const std::string& path,
                            const CalibrationResult& result);

}  // namespace probecal

#endif  // PROBECAL_IO_CALIBRATION_JSON_H_
