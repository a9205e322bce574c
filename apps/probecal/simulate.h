// `probecal simulate`: write simulated scan data (and its truth).
#ifndef PROBECAL_APPS_PROBECAL_SIMULATE_H_
#define PROBECAL_APPS_PROBECAL_SIMULATE_H_

#include <cstdint>
#include <functional>
#include <optional>
#include <string>

namespace CLI {
class App;
}

namespace probecal::cli {

// The command line as given: numbers already converted (and range-checked
// by CLI11), lists as their text (parsed by RunSimulate, whose messages name
// the option). An unset optional keeps the paper's setting (docs/method.md M8).
struct SimulateOptions {
  std::optional<int> experiment;  // 1..4: the paper's data sets
  bool noise = false;             // the measurement-noise reading (P3)
  std::uint64_t seed = 1;
  std::string data_path;
  std::string truth_path;

  // Truth.
  std::optional<double> sphere_radius;
  std::optional<std::string> sphere_center;  // "x,y,z"
  std::optional<double> tip_radius;
  std::optional<std::string> matrix;   // "a11,a12,...,a33", row-major
  std::optional<std::string> offsets;  // "x,y,z;x,y,z": orientations 1, 2..
  std::optional<std::string> quadratic;  // Q, 18 numbers row-major (mm^-1)
  // Per orientation (0 first), ';' between them.
  std::optional<std::string> head_angles;  // "a,b;a,b" (degrees)
  std::optional<std::string> matrices;     // "a11,...,a33;a11,...,a33"
  std::optional<std::string> tip_radii;    // "r0,r1,..." (mm)

  // Scan plan.
  std::optional<int> points_per_circle;
  bool no_great_circles = false;
  std::optional<std::string> latitudes;  // "30,60" (degrees); "" = none
  std::optional<std::string> depths;     // "0.05,0.3" (mm)
  std::optional<double> friction;
  std::optional<std::string> stem_direction;  // "x,y,z"
  std::optional<double> stem_half_angle;
  std::optional<std::string> compliance;  // "cx,cy,cz"

  // Error model.
  std::optional<double> path_sigma;
  std::optional<double> touch_sigma;
  std::optional<double> scale_noise;
  std::optional<double> probe_noise;
  std::optional<double> form_error;
  std::optional<double> lobing_amplitude;
  std::optional<int> lobing_order;
};

// Adds the subcommand to `app`; the returned callable runs it once parsed.
std::function<int()> SetupSimulate(CLI::App& app);

int RunSimulate(const SimulateOptions& options);

}  // namespace probecal::cli

#endif  // PROBECAL_APPS_PROBECAL_SIMULATE_H_
