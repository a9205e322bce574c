// `probecal design`: the Cramer-Rao bound of scan plans (docs/physics.md P2), a
// markdown table sweeping depths, tangential ratio, points per circle and
// latitude circles (simulation/design_study.h; docs/design.md).
#include "design.h"

#include <CLI/CLI.hpp>
#include <Eigen/Core>
#include <algorithm>
#include <cstddef>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "exit_codes.h"
#include "probecal/calibration/calibration.h"
#include "probecal/simulation/design_study.h"
#include "probecal/simulation/simulate.h"

namespace probecal::cli {
namespace {

struct DesignOptions {
  std::string model = "rigid";
  std::string orientations = "offset";
  std::string head_angles;  // "a,b;a,b": one pair per orientation
  std::string tip_radii;    // "r0,r1": one per orientation
  double sigma = 0.0;  // unset: from the scale and probe noise
  double scale_noise = 0.002;
  double probe_noise = 0.002;
  std::vector<std::string> depth_sets = {"0.05", "0.05,0.3"};
  std::vector<std::string> latitude_sets = {"none", "30,60"};
  std::vector<double> friction = {0.0, 0.1, 0.2, 0.4};
  std::vector<int> points = {32, 128, 512};
  bool no_great_circles = false;
  double stem_half_angle = 0.0;
  double sphere_radius = 25.0;
  double tip_radius = 5.0;
  double undetermined_threshold = 1e-3;
};

bool ParseSets(const char* option, const std::vector<std::string>& texts,
               std::vector<std::vector<double>>* sets) {
  sets->clear();
  for (const std::string& text : texts) {
    std::vector<double> values;
    if (!sim::ParseNumberList(text, &values)) {
      std::fprintf(stderr,
                   "probecal design: %s: \"%s\" is not a comma-separated "
                   "list of numbers\n",
                   option, text.c_str());
      return false;
    }
    sets->push_back(values);
  }
  return true;
}

// The orientations of the plan: head angles (each turns the paper's frame,
// sim::HeadFrame) and tip radii, one per orientation; fills truth->frames and
// zero offsets (the bound does not depend on the offsets' values).
bool ParseOrientations(const DesignOptions& o, sim::Truth* truth) {
  std::vector<Eigen::Vector2d> angles;
  std::size_t begin = 0;
  while (!o.head_angles.empty() && begin <= o.head_angles.size()) {
    std::size_t end = o.head_angles.find(';', begin);
    if (end == std::string::npos) end = o.head_angles.size();
    std::vector<double> pair;
    if (!sim::ParseNumberList(o.head_angles.substr(begin, end - begin),
                              &pair) ||
        pair.size() != 2) {
      std::fprintf(stderr,
                   "probecal design: --head-angles: angle pair %zu (from "
                   "column %zu) is not two numbers a,b\n",
                   angles.size() + 1, begin + 1);
      return false;
    }
    angles.emplace_back(pair[0], pair[1]);
    begin = end + 1;
  }
  std::vector<double> radii;
  if (!sim::ParseNumberList(o.tip_radii, &radii)) {
    std::fprintf(stderr,
                 "probecal design: --tip-radii: \"%s\" is not a "
                 "comma-separated list of numbers\n",
                 o.tip_radii.c_str());
    return false;
  }
  const std::size_t n = std::max<std::size_t>(
      {std::size_t{1}, angles.size(), radii.size()});
  if ((!angles.empty() && angles.size() != n) ||
      (!radii.empty() && radii.size() != n)) {
    std::fprintf(stderr,
                 "probecal design: --head-angles and --tip-radii: give one "
                 "per orientation each (%zu angle pairs, %zu radii)\n",
                 angles.size(), radii.size());
    return false;
  }
  truth->offset_in_machine.assign(n, Eigen::Vector3d::Zero());
  if (n == 1 && angles.empty() && radii.empty()) return true;
  const sim::TruthFrame home = truth->FrameOf(0);
  truth->frames.assign(n, home);
  for (std::size_t k = 0; k < n; ++k) {
    if (!angles.empty()) {
      truth->frames[k] = sim::HeadFrame(home, angles[k](0), angles[k](1));
    }
    if (!radii.empty()) truth->frames[k].tip_radius = radii[k];
  }
  return true;
}

int RunDesign(const DesignOptions& o, bool sigma_given) {
  sim::DesignSweep sweep;
  if (!ParseModelType(o.model, &sweep.model)) {
    std::fprintf(stderr, "probecal design: bad --model\n");
    return kExitBadInput;
  }
  if (!ParseOrientationModel(o.orientations, &sweep.orientations)) {
    std::fprintf(stderr, "probecal design: bad --orientations\n");
    return kExitBadInput;
  }
  sweep.sigma_mm = sigma_given
                       ? o.sigma
                       : sim::NoiseAlongNormal(o.scale_noise, o.probe_noise);
  if (!ParseSets("--depths", o.depth_sets, &sweep.depth_sets) ||
      !ParseSets("--latitudes", o.latitude_sets, &sweep.latitude_sets)) {
    return kExitBadInput;
  }
  sweep.friction_ratios = o.friction;
  sweep.points_per_circle = o.points;
  sweep.base.great_circles = !o.no_great_circles;
  sweep.base.stem_half_angle_deg = o.stem_half_angle;
  sweep.undetermined_threshold = o.undetermined_threshold;
  sim::Truth truth = sim::PaperTruth();
  truth.sphere_radius = o.sphere_radius;
  truth.tip_radius = o.tip_radius;
  if (!ParseOrientations(o, &truth)) return kExitBadInput;
  if (sweep.orientations != OrientationModel::kTip && truth.TipRadiiDiffer()) {
    std::fprintf(stderr,
                 "probecal design: --tip-radii differ: one tip radius per "
                 "orientation needs --orientations tip\n");
    return kExitBadInput;
  }

  std::vector<sim::DesignBound> bounds;
  const Status status = sim::RunDesignSweep(truth, sweep, &bounds);
  if (!status.ok()) {
    std::fprintf(stderr, "probecal design: %s\n", status.message().c_str());
    return kExitBadInput;
  }
  if (truth.NumOrientations() > 1) {
    std::printf(
        "%d orientations (%s mode), each its own scan of the plan; the "
        "columns are the worst over the orientations.\n",
        truth.NumOrientations(), OrientationModelName(sweep.orientations));
  }
  std::printf(
      "Cramer-Rao bound (docs/physics.md P2), model %s, residual noise sigma = "
      "%.4g um along the normal, sphere R = %g mm, tip r = %g mm, the "
      "paper's probe frame; %s great circles%s, stem half angle %g deg; "
      "undetermined threshold %g um on a point.\n\n",
      core::ModelName(sweep.model), sweep.sigma_mm * 1e3, truth.sphere_radius,
      truth.tip_radius, sweep.base.great_circles ? "with" : "without",
      sweep.base.great_circles ? " (about X, Y, Z)" : "",
      sweep.base.stem_half_angle_deg, sweep.undetermined_threshold * 1e3);
  std::printf("%s", sim::FormatDesignTable(bounds).c_str());
  return kExitOk;
}

}  // namespace

std::function<int()> SetupDesign(CLI::App& app) {
  auto o = std::make_shared<DesignOptions>();
  CLI::App* sub = app.add_subcommand(
      "design",
      "Cramer-Rao bound of scan plans: how well a plan can determine the "
      "probe frame and the tip radius (a markdown table)");
  sub->add_option("--model", o->model, "Probe model")
      ->check(CLI::IsMember({"paper5", "rigid", "linear", "quadratic"}))
      ->default_str("rigid");
  sub->add_option("--orientations", o->orientations,
                  "What each head orientation has of its own: offset (a "
                  "translation), frame (a frame and offset) or tip (a frame, "
                  "tip radius and offset)")
      ->check(CLI::IsMember({"offset", "frame", "tip"}))
      ->default_str("offset");
  sub->add_option("--head-angles", o->head_angles,
                  "Head orientations: angles a,b per orientation, ';' "
                  "between them, degrees; orientation k's frame is Rz(b) "
                  "Rx(a) times the paper's")
      ->default_str("one orientation");
  sub->add_option("--tip-radii", o->tip_radii,
                  "One tip radius per orientation, comma-separated, mm "
                  "(--orientations tip; replaces --tip-radius)")
      ->default_str("none");
  CLI::Option* sigma =
      sub->add_option("--sigma", o->sigma,
                      "Residual noise along the sphere normal, mm (default: "
                      "sqrt(scale-noise^2 + probe-noise^2))")
          ->check(CLI::PositiveNumber);
  sub->add_option("--scale-noise", o->scale_noise,
                  "Scale noise per machine axis, mm (without --sigma)")
      ->check(CLI::NonNegativeNumber)
      ->default_str("0.002")
      ->excludes(sigma);
  sub->add_option("--probe-noise", o->probe_noise,
                  "Probe noise per probe axis, mm (without --sigma)")
      ->check(CLI::NonNegativeNumber)
      ->default_str("0.002")
      ->excludes(sigma);
  sub->add_option("--depths", o->depth_sets,
                  "A set of touch depths, comma-separated, mm; repeat for "
                  "each set to sweep")
      ->default_str("0.05 0.05,0.3");
  sub->add_option("--latitudes", o->latitude_sets,
                  "A set of latitude-circle elevations, comma-separated, "
                  "degrees, or none; repeat for each set to sweep")
      ->default_str("none 30,60");
  sub->add_option("--friction", o->friction,
                  "Tangential deflection ratios to sweep, comma-separated")
      ->delimiter(',')
      ->check(CLI::Range(0.0, 1.0))
      ->default_str("0,0.1,0.2,0.4");
  sub->add_option("--points", o->points,
                  "Points per circle to sweep, comma-separated")
      ->delimiter(',')
      ->check(CLI::Range(1, 1000000))
      ->default_str("32,128,512");
  sub->add_flag("--no-great-circles", o->no_great_circles,
                "Leave out the great circles about X, Y, Z (latitude circles "
                "only)");
  sub->add_option("--stem-half-angle", o->stem_half_angle,
                  "Points within this angle of the stem (-Z) are blocked, "
                  "degrees")
      ->check(CLI::Range(0.0, 89.0))
      ->default_str("0");
  sub->add_option("--sphere-radius", o->sphere_radius,
                  "Reference sphere radius R, mm")
      ->check(CLI::PositiveNumber)
      ->default_str("25");
  sub->add_option("--tip-radius", o->tip_radius, "Tip radius r, mm")
      ->check(CLI::PositiveNumber)
      ->default_str("5");
  sub->add_option("--undetermined-threshold", o->undetermined_threshold,
                  "A quantity whose bound sd (as an effect on a point) "
                  "exceeds this is flagged, mm")
      ->check(CLI::PositiveNumber)
      ->default_str("0.001");
  sub->footer(
      "Examples:\n"
      "  probecal design                       # the table of docs/design.md\n"
      "  probecal design --model linear --points 48 --friction 0.2,0.3\n"
      "  probecal design --sigma 0.0005 --depths 0.1,0.2,0.3 "
      "--latitudes 30,60\n"
      "  probecal design --model linear --orientations frame --head-angles "
      "'0,0;0,30;0,90' --friction 0.2 --depths 0.05,0.3 --latitudes 30,60\n"
      "  probecal design --model quadratic --depths 0.1,0.3,0.5 --latitudes "
      "30,60 --friction 0.2\n"
      "Exit codes: 0 table printed, 2 bad usage or a plan the simulator "
      "rejects.");
  return [o, sub, sigma]() -> int {
    return sub->parsed() ? RunDesign(*o, sigma->count() > 0) : -1;
  };
}

}  // namespace probecal::cli
