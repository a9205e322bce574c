#include "simulate.h"

#include <CLI/CLI.hpp>
#include <Eigen/Core>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "exit_codes.h"
#include "number_options.h"
#include "probecal/dataset.h"
#include "probecal/io/matrix_text.h"
#include "probecal/io/truth_json.h"
#include "probecal/simulation/simulate.h"

namespace probecal::cli {
namespace {

constexpr const char* kCommand = "probecal simulate";

// Comma-separated finite numbers (spaces allowed, a leading '+' accepted);
// empty text is an empty list. The error names the 1-based column.
Status ParseNumbers(std::string_view text, std::vector<double>* values) {
  std::vector<double> out;
  std::size_t pos = 0;
  auto skip_blanks = [&] {
    while (pos < text.size() && (text[pos] == ' ' || text[pos] == '\t')) ++pos;
  };
  skip_blanks();
  if (pos == text.size()) {
    values->clear();
    return Status::Ok();
  }
  while (true) {
    skip_blanks();
    const std::size_t start = pos;
    if (pos < text.size() && text[pos] == '+') ++pos;
    double value = 0.0;
    const auto [ptr, ec] =
        std::from_chars(text.data() + pos, text.data() + text.size(), value);
    if (ec != std::errc() || !std::isfinite(value)) {
      return Status::InvalidArgument("expected a finite number at column " +
                                     std::to_string(start + 1));
    }
    out.push_back(value);
    pos = static_cast<std::size_t>(ptr - text.data());
    skip_blanks();
    if (pos == text.size()) break;
    if (text[pos] != ',') {
      return Status::InvalidArgument("expected ',' at column " +
                                     std::to_string(pos + 1));
    }
    ++pos;
  }
  *values = std::move(out);
  return Status::Ok();
}

Status ParseVector3(std::string_view text, Eigen::Vector3d* v) {
  std::vector<double> values;
  const Status status = ParseNumbers(text, &values);
  if (!status.ok()) return status;
  if (values.size() != 3) {
    return Status::InvalidArgument("expected 3 numbers x,y,z, got " +
                                   std::to_string(values.size()));
  }
  *v = Eigen::Vector3d(values[0], values[1], values[2]);
  return Status::Ok();
}

// Items separated by ';', each parsed by `parse`; the error names the item
// (1-based, as `what` n) and the column it starts at.
template <typename T, typename Parse>
Status ParseItems(std::string_view text, const char* what, Parse parse,
                  std::vector<T>* items) {
  std::vector<T> out;
  std::size_t start = 0;
  while (true) {
    const std::size_t end = text.find(';', start);
    const std::string_view item = text.substr(
        start,
        end == std::string_view::npos ? std::string_view::npos : end - start);
    T value;
    const Status status = parse(item, &value);
    if (!status.ok()) {
      return Status::InvalidArgument(
          std::string(what) + " " + std::to_string(out.size() + 1) +
          " (from column " + std::to_string(start + 1) +
          "): " + status.message());
    }
    out.push_back(value);
    if (end == std::string_view::npos) break;
    start = end + 1;
  }
  *items = std::move(out);
  return Status::Ok();
}

// "x,y,z;x,y,z": one offset per extra head orientation.
Status ParseOffsets(std::string_view text,
                    std::vector<Eigen::Vector3d>* offsets) {
  return ParseItems<Eigen::Vector3d>(text, "offset", ParseVector3, offsets);
}

// Exactly `count` numbers.
Status ParseCount(std::string_view text, std::size_t count,
                  std::vector<double>* values) {
  const Status status = ParseNumbers(text, values);
  if (!status.ok()) return status;
  if (values->size() != count) {
    return Status::InvalidArgument("expected " + std::to_string(count) +
                                   " numbers, got " +
                                   std::to_string(values->size()));
  }
  return Status::Ok();
}

Status ParseQuadratic(std::string_view text, Eigen::Matrix<double, 3, 6>* q) {
  std::vector<double> values;
  const Status status = ParseCount(text, 18, &values);
  if (!status.ok()) return status;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 6; ++j) (*q)(i, j) = values[6 * i + j];
  }
  return Status::Ok();
}

Status ParseAngles(std::string_view text, Eigen::Vector2d* angles) {
  std::vector<double> values;
  const Status status = ParseCount(text, 2, &values);
  if (status.ok()) *angles = Eigen::Vector2d(values[0], values[1]);
  return status;
}

// The simulator's messages name its fields; say which options set them.
std::string OptionsNamedIn(const std::string& message) {
  static const std::pair<const char*, const char*> kFields[] = {
      {"sphere radius", "--sphere-radius"},
      {"sphere center", "--sphere-center"},
      {"tip radius", "--tip-radius"},
      {"machine from probe", "--matrix"},
      {"offset in machine", "--offsets"},
      {"quadratic", "--quadratic"},
      {"frames[", "--head-angles, --matrices, --tip-radii"},
      {"points per circle", "--points-per-circle"},
      {"points requested", "--points-per-circle"},
      {"great circles", "--no-great-circles"},
      {"latitude", "--latitudes"},
      {"depth", "--depths"},
      {"friction", "--friction"},
      {"compliance", "--compliance"},
      {"stem direction", "--stem-direction"},
      {"stem half angle", "--stem-half-angle"},
      {"path sigma", "--path-sigma"},
      {"touch sigma", "--touch-sigma"},
      {"scale noise", "--scale-noise"},
      {"probe noise", "--probe-noise"},
      {"form error", "--form-error"},
      {"lobing amplitude", "--lobing-amplitude"},
      {"lobing order", "--lobing-order"},
  };
  std::string text = message;
  for (char& c : text) {
    c = c == '_'
            ? ' '
            : static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  }
  std::string names;
  for (const auto& [field, option] : kFields) {
    if (text.find(field) == std::string::npos) continue;
    if (names.find(option) != std::string::npos) continue;
    names += names.empty() ? option : std::string(", ") + option;
  }
  return names;
}

int BadOption(const char* option, const Status& status);

// The per-orientation options: frames of their own (head angles or matrices,
// tip radii), one per orientation. Fills truth->frames (left empty if none is
// given); returns kExitOk or the exit code after the message.
int ApplyFrameOptions(const SimulateOptions& o, sim::Truth* truth) {
  if (!o.head_angles && !o.matrices && !o.tip_radii) return kExitOk;
  const std::size_t n = truth->offset_in_machine.size();
  auto count_error = [n](std::size_t got) {
    return Status::InvalidArgument(
        "give one per orientation (" + std::to_string(n) +
        ": orientation 0 and one per --offsets entry), got " +
        std::to_string(got));
  };
  sim::TruthFrame home;
  home.machine_from_probe = truth->machine_from_probe;
  home.quadratic = truth->quadratic;
  home.tip_radius = truth->tip_radius;
  std::vector<sim::TruthFrame> frames(n, home);
  if (o.head_angles) {
    std::vector<Eigen::Vector2d> angles;
    Status s = ParseItems<Eigen::Vector2d>(*o.head_angles, "angle pair",
                                           ParseAngles, &angles);
    if (s.ok() && angles.size() != n) s = count_error(angles.size());
    if (!s.ok()) return BadOption("--head-angles", s);
    for (std::size_t k = 0; k < n; ++k) {
      frames[k] = sim::HeadFrame(home, angles[k](0), angles[k](1));
    }
  }
  if (o.matrices) {
    std::vector<Eigen::Matrix3d> matrices;
    Status s = ParseItems<Eigen::Matrix3d>(*o.matrices, "matrix",
                                           ParseMatrixText, &matrices);
    if (s.ok() && matrices.size() != n) s = count_error(matrices.size());
    if (!s.ok()) return BadOption("--matrices", s);
    for (std::size_t k = 0; k < n; ++k) {
      frames[k].machine_from_probe = matrices[k];
    }
  }
  if (o.tip_radii) {
    std::vector<double> radii;
    Status s = ParseNumbers(*o.tip_radii, &radii);
    if (s.ok() && radii.size() != n) s = count_error(radii.size());
    if (!s.ok()) return BadOption("--tip-radii", s);
    for (std::size_t k = 0; k < n; ++k) frames[k].tip_radius = radii[k];
  }
  truth->frames = std::move(frames);
  return kExitOk;
}

// CLI11's unsigned conversion wraps a negative seed around and clamps one
// beyond 2^64 - 1: accept plain decimal digits that fit.
CLI::Validator SeedText() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        std::uint64_t value = 0;
        const auto [ptr, ec] =
            std::from_chars(text.data(), text.data() + text.size(), value);
        if (text.empty() || ec != std::errc() ||
            ptr != text.data() + text.size()) {
          return "expected an integer in 0..18446744073709551615, got " + text;
        }
        return {};
      },
      "");
}

int BadOption(const char* option, const Status& status) {
  std::fprintf(stderr, "%s: %s: %s\n", kCommand, option,
               status.message().c_str());
  return kExitBadInput;
}

}  // namespace

std::function<int()> SetupSimulate(CLI::App& app) {
  auto o = std::make_shared<SimulateOptions>();
  CLI::App* sub = app.add_subcommand(
      "simulate",
      "Write a simulated reference-sphere scan (the paper's data sets or "
      "your own plan) and its truth");

  sub->add_option("-o,--output", o->data_path,
                  "Dataset CSV file to write (the format inspect and "
                  "calibrate read)")
      ->required();
  sub->add_option("--truth", o->truth_path,
                  "Also write the truth (sphere, matrix, axes, tip, offsets) "
                  "and every plan and error setting, with the seed, as JSON");
  sub->add_option("--experiment", o->experiment,
                  "The paper's data set 1..4 (docs/method.md M8): 1 no error, 2 "
                  "+2 um machine error, 3 +2 um probe error, 4 +2 um sphere "
                  "(form) error; 384 points on three great circles. Excludes "
                  "the truth, plan and error options below")
      ->check(CLI::Range(1, 4));
  sub->add_flag("--noise", o->noise,
                "With --experiment: the measurement-noise reading (the "
                "scales and the probe report noisy values) instead of the "
                "positioning reading (the path and touch depth vary, the "
                "data stay exactly consistent); docs/physics.md P3");
  sub->add_option("--seed", o->seed,
                  "Seed of every random draw; the same seed gives the same "
                  "file")
      ->check(SeedText())
      ->default_str("1");

  const std::string truth_group = "Truth (default: the paper's, docs/method.md M8)";
  sub->add_option("--sphere-radius", o->sphere_radius,
                  "Reference sphere radius R, mm")
      ->check(Positive())
      ->default_str("25")
      ->group(truth_group);
  sub->add_option("--sphere-center", o->sphere_center,
                  "Sphere centre x,y,z in the machine frame, mm")
      ->default_str("0,0,0")
      ->group(truth_group);
  sub->add_option("--tip-radius", o->tip_radius, "Stylus tip radius r, mm")
      ->check(Positive())
      ->default_str("5")
      ->group(truth_group);
  sub->add_option("--matrix", o->matrix,
                  "Probe matrix A (columns: the probe's axes in machine "
                  "coordinates, any gains), row-major a11,a12,...,a33")
      ->default_str("the paper's axes")
      ->group(truth_group);
  sub->add_option("--offsets", o->offsets,
                  "Extra head orientations (docs/method.md M4): one machine-frame "
                  "offset x,y,z per orientation, ';' between them, mm; "
                  "orientation 0 has offset 0")
      ->default_str("none")
      ->group(truth_group);
  sub->add_option("--quadratic", o->quadratic,
                  "A non-linear probe: its second-order terms Q, 18 numbers "
                  "row-major (3 rows: machine x, y, z; 6 columns: px^2, "
                  "py^2, pz^2, px py, px pz, py pz), mm^-1; the deflection "
                  "is A p + Q m(p). Scan at three or more --depths to "
                  "determine it")
      ->default_str("0 (linear)")
      ->group(truth_group);
  sub->add_option("--head-angles", o->head_angles,
                  "An articulating head: angles a,b per orientation (0 "
                  "first, one more than --offsets), ';' between them, "
                  "degrees; orientation k's frame is Rz(b) Rx(a) times "
                  "--matrix (and Q turns with it)")
      ->default_str("none")
      ->group(truth_group);
  sub->add_option("--matrices", o->matrices,
                  "A star stylus or stylus changes: one probe matrix "
                  "a11,...,a33 per orientation (0 first), ';' between them; "
                  "replaces --matrix (excludes --head-angles)")
      ->default_str("none")
      ->group(truth_group);
  sub->add_option("--tip-radii", o->tip_radii,
                  "One tip (ball) radius per orientation (0 first), "
                  "comma-separated, mm; replaces --tip-radius")
      ->default_str("none")
      ->group(truth_group);

  const std::string plan_group = "Scan plan (default: the paper's)";
  sub->add_option("--points-per-circle", o->points_per_circle,
                  "Points N on each circle, before the stem blocks any")
      ->check(Positive())
      ->default_str("128")
      ->group(plan_group);
  sub->add_flag("--no-great-circles", o->no_great_circles,
                "Leave out the three great circles about X, Y, Z (then give "
                "--latitudes)")
      ->group(plan_group);
  sub->add_option("--latitudes", o->latitudes,
                  "Latitude circles about Z at these elevations, degrees in "
                  "(-90, 90), comma-separated")
      ->default_str("none")
      ->group(plan_group);
  sub->add_option("--depths", o->depths,
                  "Touch depths, mm, comma-separated: each circle is scanned "
                  "at each (two or more separate gain from tip radius, "
                  "docs/physics.md P1)")
      ->default_str("0.05")
      ->group(plan_group);
  sub->add_option("--friction", o->friction,
                  "Tangential force against the scan direction as a fraction "
                  "of the normal force, in [0, 1] (makes the orientation "
                  "observable, docs/physics.md P1)")
      ->check(CLI::Range(0.0, 1.0))
      ->default_str("0")
      ->group(plan_group);
  sub->add_option("--stem-direction", o->stem_direction,
                  "Direction x,y,z of the sphere's stem from its centre")
      ->default_str("0,0,-1")
      ->group(plan_group);
  sub->add_option("--stem-half-angle", o->stem_half_angle,
                  "Points within this angle of the stem are blocked and "
                  "skipped, degrees in [0, 90); 0 = no stem")
      ->check(CLI::Range(0.0, 90.0))
      ->default_str("0")
      ->group(plan_group);
  sub->add_option("--compliance", o->compliance,
                  "Probe compliance per probe axis cx,cy,cz, > 0, only ratios "
                  "matter (at most 100): stiffness anisotropy tilts the "
                  "deflection off the normal; 1,1,1 = isotropic")
      ->default_str("1,1,1")
      ->group(plan_group);

  const std::string error_group =
      "Errors (one standard deviation, mm; default: none)";
  sub->add_option("--path-sigma", o->path_sigma,
                  "Positioning: the contact point moves along the surface "
                  "(data stay exactly consistent)")
      ->check(NonNegative())
      ->group(error_group);
  sub->add_option("--touch-sigma", o->touch_sigma,
                  "Positioning: the touch depth varies (data stay exactly "
                  "consistent); 8 sigma must stay below the smallest depth")
      ->check(NonNegative())
      ->group(error_group);
  sub->add_option("--scale-noise", o->scale_noise,
                  "Measurement noise on each machine scale reading")
      ->check(NonNegative())
      ->group(error_group);
  sub->add_option("--probe-noise", o->probe_noise,
                  "Measurement noise on each probe axis reading")
      ->check(NonNegative())
      ->group(error_group);
  sub->add_option("--form-error", o->form_error,
                  "Random radial deviation of the sphere's surface per point")
      ->check(NonNegative())
      ->group(error_group);
  sub->add_option("--lobing-amplitude", o->lobing_amplitude,
                  "Deterministic lobing of the sphere, a cos^m(elevation) "
                  "cos(m azimuth), mm, any sign")
      ->group(error_group);
  sub->add_option("--lobing-order", o->lobing_order, "Lobing order m, 1..1000")
      ->check(CLI::Range(1, sim::ErrorModel::kMaxLobingOrder))
      ->default_str("3")
      ->group(error_group);

  sub->footer(
      "Examples:\n"
      "  probecal simulate --experiment 2 -o exp2.csv --truth exp2.json\n"
      "  probecal simulate --experiment 3 --noise --seed 7 -o exp3_noise.csv\n"
      "  probecal simulate -o scan.csv --truth truth.json --points-per-circle "
      "36 \\\n"
      "      --latitudes 30,60 --depths 0.05,0.3 --friction 0.2 "
      "--stem-half-angle 30 \\\n"
      "      --scale-noise 0.0005 --seed 3\n"
      "  probecal calibrate scan.csv --sphere-radius 25 --strict\n"
      "  probecal simulate -o head.csv --truth head.json --offsets "
      "'0,10,0;-10,0,0' \\\n"
      "      --head-angles '0,0;30,0;30,90' --latitudes 30,60 --depths "
      "0.05,0.3 --friction 0.2\n"
      "  probecal simulate -o nonlinear.csv --depths 0.1,0.3,0.5 "
      "--quadratic 0.01,0,0,0,0,0,0,0.01,0,0,0,0,0,0,0.01,0,0,0\n"
      "Units mm and degrees. Without --experiment every setting not given is "
      "the paper's, without errors (= experiment 1). Both files are written "
      "whole or not at all.\n"
      "Exit codes: 0 written, 2 bad usage, bad settings or a file that "
      "cannot be written.");
  return [o, sub]() -> int { return sub->parsed() ? RunSimulate(*o) : -1; };
}

int RunSimulate(const SimulateOptions& o) {
  // Options that describe one's own set-up (everything but the seed).
  const std::pair<const char*, bool> own_settings[] = {
      {"--sphere-radius", o.sphere_radius.has_value()},
      {"--sphere-center", o.sphere_center.has_value()},
      {"--tip-radius", o.tip_radius.has_value()},
      {"--matrix", o.matrix.has_value()},
      {"--offsets", o.offsets.has_value()},
      {"--quadratic", o.quadratic.has_value()},
      {"--head-angles", o.head_angles.has_value()},
      {"--matrices", o.matrices.has_value()},
      {"--tip-radii", o.tip_radii.has_value()},
      {"--points-per-circle", o.points_per_circle.has_value()},
      {"--no-great-circles", o.no_great_circles},
      {"--latitudes", o.latitudes.has_value()},
      {"--depths", o.depths.has_value()},
      {"--friction", o.friction.has_value()},
      {"--stem-direction", o.stem_direction.has_value()},
      {"--stem-half-angle", o.stem_half_angle.has_value()},
      {"--compliance", o.compliance.has_value()},
      {"--path-sigma", o.path_sigma.has_value()},
      {"--touch-sigma", o.touch_sigma.has_value()},
      {"--scale-noise", o.scale_noise.has_value()},
      {"--probe-noise", o.probe_noise.has_value()},
      {"--form-error", o.form_error.has_value()},
      {"--lobing-amplitude", o.lobing_amplitude.has_value()},
      {"--lobing-order", o.lobing_order.has_value()},
  };
  if (o.experiment) {
    for (const auto& [name, given] : own_settings) {
      if (!given) continue;
      std::fprintf(stderr,
                   "%s: --experiment %d fixes every setting; it cannot be "
                   "combined with %s (leave out --experiment to simulate your "
                   "own set-up)\n",
                   kCommand, *o.experiment, name);
      return kExitBadInput;
    }
  } else if (o.noise) {
    std::fprintf(stderr,
                 "%s: --noise selects a reading of --experiment and needs it; "
                 "for your own set-up give --scale-noise, --probe-noise or "
                 "--form-error\n",
                 kCommand);
    return kExitBadInput;
  }

  sim::Truth truth = sim::PaperTruth();
  sim::ScanPlan plan = sim::PaperPlan();
  sim::ErrorModel errors;
  errors.seed = o.seed;
  if (o.experiment) errors = sim::PaperErrors(*o.experiment, o.noise, o.seed);

  // Truth.
  if (o.sphere_radius) truth.sphere_radius = *o.sphere_radius;
  if (o.tip_radius) truth.tip_radius = *o.tip_radius;
  if (o.sphere_center) {
    const Status s = ParseVector3(*o.sphere_center, &truth.sphere_center);
    if (!s.ok()) return BadOption("--sphere-center", s);
  }
  if (o.matrix) {
    const Status s = ParseMatrixText(*o.matrix, &truth.machine_from_probe);
    if (!s.ok()) return BadOption("--matrix", s);
  }
  if (o.offsets) {
    std::vector<Eigen::Vector3d> extra;
    const Status s = ParseOffsets(*o.offsets, &extra);
    if (!s.ok()) return BadOption("--offsets", s);
    truth.offset_in_machine.assign(1, Eigen::Vector3d::Zero());
    truth.offset_in_machine.insert(truth.offset_in_machine.end(), extra.begin(),
                                   extra.end());
    if (truth.offset_in_machine.size() > kMaxOrientationId + 1u) {
      std::fprintf(stderr, "%s: --offsets: at most %d extra orientations\n",
                   kCommand, kMaxOrientationId);
      return kExitBadInput;
    }
  }

  if (o.quadratic) {
    const Status s = ParseQuadratic(*o.quadratic, &truth.quadratic);
    if (!s.ok()) return BadOption("--quadratic", s);
  }
  if (o.head_angles && o.matrices) {
    return BadOption("--matrices",
                     Status::InvalidArgument(
                         "give either --head-angles (frames rotated from "
                         "--matrix) or --matrices, not both"));
  }
  if (const int code = ApplyFrameOptions(o, &truth); code != kExitOk) {
    return code;
  }

  // Scan plan.
  if (o.points_per_circle) plan.points_per_circle = *o.points_per_circle;
  if (o.no_great_circles) plan.great_circles = false;
  if (o.latitudes) {
    const Status s = ParseNumbers(*o.latitudes, &plan.latitude_elevations_deg);
    if (!s.ok()) return BadOption("--latitudes", s);
  }
  if (o.depths) {
    const Status s = ParseNumbers(*o.depths, &plan.depths_mm);
    if (!s.ok()) return BadOption("--depths", s);
    if (plan.depths_mm.empty()) {
      return BadOption("--depths",
                       Status::InvalidArgument("give at least one depth"));
    }
  }
  if (o.friction) plan.friction_ratio = *o.friction;
  if (o.stem_direction) {
    const Status s = ParseVector3(*o.stem_direction, &plan.stem_direction);
    if (!s.ok()) return BadOption("--stem-direction", s);
  }
  if (o.stem_half_angle) plan.stem_half_angle_deg = *o.stem_half_angle;
  if (o.compliance) {
    const Status s = ParseVector3(*o.compliance, &plan.compliance_in_probe);
    if (!s.ok()) return BadOption("--compliance", s);
  }

  // Error model.
  if (o.path_sigma) errors.path_sigma_mm = *o.path_sigma;
  if (o.touch_sigma) errors.touch_sigma_mm = *o.touch_sigma;
  if (o.scale_noise) errors.scale_noise_mm = *o.scale_noise;
  if (o.probe_noise) errors.probe_noise_mm = *o.probe_noise;
  if (o.form_error) errors.form_error_mm = *o.form_error;
  if (o.lobing_amplitude) errors.lobing_amplitude_mm = *o.lobing_amplitude;
  if (o.lobing_order) errors.lobing_order = *o.lobing_order;

  // Simulate validates every setting and their combinations.
  Dataset data;
  Status status = sim::Simulate(truth, plan, errors, &data);
  if (!status.ok()) {
    const std::string options = OptionsNamedIn(status.message());
    std::fprintf(stderr, "%s: %s%s%s\n", kCommand,
                 options.empty() ? "" : options.c_str(),
                 options.empty() ? "" : ": ", status.message().c_str());
    return kExitBadInput;
  }
  if (data.empty()) {
    std::fprintf(stderr,
                 "%s: --stem-half-angle, --stem-direction: the stem blocks "
                 "every point of the plan\n",
                 kCommand);
    return kExitBadInput;
  }

  status = WriteSimulationFiles(o.data_path, data, o.truth_path, truth, plan,
                                errors);
  if (!status.ok()) {
    std::fprintf(stderr, "%s: %s\n", kCommand, status.message().c_str());
    return kExitBadInput;
  }

  const DatasetSummary summary = Summarize(data);
  const std::string what = o.experiment
                               ? "experiment " + std::to_string(*o.experiment) +
                                     (o.noise ? ", measurement-noise reading"
                                              : ", positioning reading")
                               : std::string("own set-up");
  std::printf(
      "%s: %zu points, %d groups, %d orientations (%s, seed %llu) -> "
      "%s%s%s\n",
      kCommand, summary.num_points, summary.num_groups,
      summary.num_orientations, what.c_str(),
      static_cast<unsigned long long>(o.seed), o.data_path.c_str(),
      o.truth_path.empty() ? "" : ", truth ", o.truth_path.c_str());
  return kExitOk;
}

}  // namespace probecal::cli
