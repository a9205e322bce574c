// `probecal calibrate DATA.csv --sphere-radius MM ...`: the calibration.
#ifndef PROBECAL_APPS_PROBECAL_CALIBRATE_H_
#define PROBECAL_APPS_PROBECAL_CALIBRATE_H_

#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>

#include "probecal/io/csv.h"

namespace CLI {
class App;
}

namespace probecal::cli {

struct CalibrateOptions {
  std::string data_path;
  double sphere_radius = 0.0;
  std::string model = "linear";  // or "auto": calibration/model_selection.h
  std::string orientations = "offset";
  std::string solver = "ceres";
  std::string progressive = "none";
  std::uint64_t seed = 1;
  std::optional<double> tip_radius;
  std::string initial_matrix;  // "a11,a12,...,a33"
  std::string loss = "none";
  std::optional<double> loss_scale;  // unset: from the data
  std::optional<double> scale_noise;  // 1 sigma per axis, mm
  std::optional<double> probe_noise;
  bool exclude_outliers = false;
  int threads = 1;
  double undetermined_threshold = 1e-3;
  std::string json_path;
  std::string report_path;  // SVG report
  bool strict = false;
  bool full_report = false;
  std::size_t max_points = kDefaultMaxPoints;  // --max-points
};

std::function<int()> SetupCalibrate(CLI::App& app);

int RunCalibrate(const CalibrateOptions& options);

}  // namespace probecal::cli

#endif  // PROBECAL_APPS_PROBECAL_CALIBRATE_H_
