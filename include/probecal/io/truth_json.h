// The truth behind a simulated data set as JSON (units mm and degrees,
// matrices row-major), the file `probecal simulate --truth` writes. Its first
// keys use the calibration JSON's vocabulary (io/calibration_json.h), so that
// a calibration can be compared with the truth key by key. The top-level
// frame keys describe orientation 0, so readers of version 1 files keep
// working; "format_version" 2 added "quadratic", "orientation_model" and
// "orientations":
//
// {"format": "probecal-truth", "version": 1, "format_version": 2,
//  "sphere_radius", "tip_radius", "sphere_center": [3],
//  "matrix": [[3],[3],[3]] (A, machine_from_probe),
//  "axes": {"x": [3], "y": [3], "z": [3]} (A's columns, unit length),
//  "gains": [3] (A's column lengths),
//  "quadratic": [[6],[6],[6]] (Q, mm^-1, rows machine x, y, z, columns in
//               the order of m(p) = px^2, py^2, pz^2, px py, px pz, py pz),
//  "offsets": [[3], ...] (index = orientation, [0] = [0,0,0]),
//  "orientation_model": "offset" | "frame" | "tip" (the simplest that
//               describes the truth: frames equal, or only the radii equal),
//  "orientations": [{"index", "matrix", "axes", "gains", "quadratic",
//               "tip_radius", "offset"}, ...] (one per orientation, each its
//               own frame; in "offset" they repeat the shared one),
//  "plan": {"points_per_circle", "great_circles", "latitude_elevations_deg",
//           "depths_mm", "friction_ratio", "compliance_in_probe": [3],
//           "stem_direction": [3], "stem_half_angle_deg", "num_circles"},
//  "errors": {"seed", "path_sigma_mm", "touch_sigma_mm", "scale_noise_mm",
//             "probe_noise_mm", "form_error_mm", "lobing_amplitude_mm",
//             "lobing_order", "exactly_consistent"}}
//
// "exactly_consistent" is true when the error model holds positioning error
// only (docs/physics.md P3 reading 1): the data then satisfy the model to rounding
// and a calibration must recover the truth to the solver's precision.
// Doubles are written with 17 significant digits (they read back bit for
// bit); the seed is an unsigned 64-bit integer.
#ifndef PROBECAL_IO_TRUTH_JSON_H_
#define PROBECAL_IO_TRUTH_JSON_H_

#include <string>

#include "probecal/dataset.h"
#include "probecal/simulation/simulate.h"
#include "probecal/status.h"

namespace probecal {

std::string TruthToJson(const sim::Truth& truth, const sim::ScanPlan& plan,
                        const sim::ErrorModel& errors);

// Writes TruthToJson(...) to `path`, whole or not at all. Rejects (without
// writing) settings that fail their IsValid.
Status WriteTruthJson(const std::string& path, const sim::Truth& truth,
                      const sim::ScanPlan& plan, const sim::ErrorModel& errors);

// Writes a simulated data set (csv.h format) to `data_path` and, unless
// `truth_path` is empty, its truth to `truth_path`, as a pair, so that no
// data set is left without its truth nor a truth beside other data: the
// truth is staged beside its target (proving that directory writable), the
// data set written atomically, then the staged truth renamed into place. A
// failure up to the data set's rename changes neither target; should the
// final rename fail (the directory changed meanwhile), the new data file is
// removed again. Rejected before writing: invalid settings, two paths naming
// the same file, a path naming a directory.
Status WriteSimulationFiles(const std::string& data_path, const Dataset& data,
                            const std::string& truth_path,
                            const sim::Truth& truth, const sim::ScanPlan& plan,
                            const sim::ErrorModel& errors);

}  // namespace probecal

#endif  // PROBECAL_IO_TRUTH_JSON_H_
