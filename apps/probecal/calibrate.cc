#include "calibrate.h"

#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "exit_codes.h"
#include "max_points_option.h"
#include "number_options.h"
#include "probecal/calibration/calibration.h"
#include "probecal/calibration/model_selection.h"
#include "probecal/calibration/report.h"
#include "probecal/io/calibration_json.h"
#include "probecal/io/csv.h"
#include "probecal/io/matrix_text.h"
#include "probecal/io/svg_report.h"

namespace probecal::cli {

std::function<int()> SetupCalibrate(CLI::App& app) {
  auto o = std::make_shared<CalibrateOptions>();
  CLI::App* sub = app.add_subcommand(
      "calibrate",
      "Calibrate the probe matrix and tip radius from a reference-sphere scan");
  sub->add_option("DATA.csv", o->data_path, "Dataset CSV file")->required();
  sub->add_option("--sphere-radius", o->sphere_radius,
                  "Certified radius R of the reference sphere, mm")
      ->required()
      ->check(CLI::PositiveNumber);
  sub->add_option("--model", o->model,
                  "Probe model: paper5, rigid (a rotation), linear (any "
                  "3x3 matrix), quadratic (linear plus 18 second-order "
                  "terms; needs two or more deflection depths, three "
                  "spread over the range to know Q well) or auto (fit "
                  "rigid, linear and quadratic, with several orientations "
                  "each with --orientations offset, frame and tip, and keep "
                  "the one of least BIC that fits the data; --orientations "
                  "frame or tip limits it to that mode: "
                  "docs/model_selection.md)")
      ->check(CLI::IsMember({"paper5", "rigid", "linear", "quadratic", "auto"}))
      ->default_str("linear");
  sub->add_option("--orientations", o->orientations,
                  "What each head orientation has of its own: offset (one "
                  "frame and tip radius, a translation per orientation), "
                  "frame (its own frame and offset, one tip radius: a head's "
                  "angles with one stylus) or tip (its own frame, tip radius "
                  "and offset: star styli, stylus changes). One sphere "
                  "center throughout; orientation 0 is the reference")
      ->check(CLI::IsMember({"offset", "frame", "tip"}))
      ->default_str("offset");
  sub->add_option("--solver", o->solver,
                  "Minimiser: Levenberg-Marquardt (ceres) or the paper's "
                  "hybrid Nelder-Mead/GA (simplex-ga)")
      ->check(CLI::IsMember({"ceres", "simplex-ga"}))
      ->default_str("ceres");
  sub->add_option("--progressive", o->progressive,
                  "Progressive-subset driver: none, paper (first 2^j points "
                  "of each group) or spread (spread over each group)")
      ->check(CLI::IsMember({"none", "paper", "spread"}))
      ->default_str("none");
  sub->add_option("--seed", o->seed,
                  "Seed of the simplex-ga solver's genetic step")
      ->default_str("1");
  sub->add_option("--tip-radius", o->tip_radius,
                  "Tip radius start value, mm (default: from a sphere fit)")
      ->check(CLI::PositiveNumber);
  sub->add_option("--initial-matrix", o->initial_matrix,
                  "Start matrix A, row-major \"a11,a12,a13,a21,...,a33\" "
                  "(default: the better of identity and a closed-form "
                  "estimate)");
  sub->add_option("--loss", o->loss, "Robust loss on each residual")
      ->check(CLI::IsMember({"none", "huber", "cauchy"}))
      ->default_str("none");
  sub->add_option("--loss-scale", o->loss_scale,
                  "Robust loss scale, mm (default: from the data, 1.345 "
                  "robust sigmas for huber and 2.385 for cauchy, the robust "
                  "sigma 1.4826 MAD of the residuals of a first plain fit)")
      ->check(CLI::PositiveNumber);
  sub->add_option("--scale-noise", o->scale_noise,
                  "Noise of the machine's scale readings, 1 sigma per axis, "
                  "mm: residuals are weighted by their predicted sd and "
                  "tested against it")
      ->check(NonNegative());
  sub->add_option("--probe-noise", o->probe_noise,
                  "Noise of the probe's deflection readings, 1 sigma per "
                  "axis, mm (with it, probe-reading noise no longer biases "
                  "the matrix)")
      ->check(NonNegative());
  sub->add_flag("--exclude-outliers", o->exclude_outliers,
                "Refit without the outliers: the estimates and their sds "
                "then come from the inliers alone");
  sub->add_option("--undetermined-threshold", o->undetermined_threshold,
                  "A quantity whose sd (as an effect on a point) exceeds this "
                  "is reported undetermined, mm")
      ->check(CLI::PositiveNumber)
      ->default_str("0.001");
  sub->add_option("--json", o->json_path,
                  "Write the calibration as JSON to this file");
  sub->add_option("--report", o->report_path,
                  "Write the SVG report (residuals per group, histogram, "
                  "the calibration with its sds) to this file");
  sub->add_option("--threads", o->threads,
                  "Threads for the residual, Jacobian and covariance "
                  "evaluation (more than 1 is faster on large scans; the last "
                  "digits of the result may then differ from run to run)")
      ->check(CLI::Range(1, 256))
      ->default_str("1");
  sub->add_flag("--strict", o->strict,
                "Exit 4 when any quantity is undetermined or the model does "
                "not fit the data");
  sub->add_flag("--full-report", o->full_report,
                "Also print the solver's full report");
  AddMaxPointsOption(sub, &o->max_points);
  sub->footer(
      "Examples:\n"
      "  probecal calibrate data/sample.csv --sphere-radius 25\n"
      "  probecal calibrate scan.csv --sphere-radius 12.7 --model rigid "
      "--json cal.json --strict\n"
      "  probecal calibrate scan.csv --sphere-radius 25 --report report.svg\n"
      "  probecal calibrate head.csv --sphere-radius 25 --orientations frame\n"
      "  probecal calibrate scan.csv --sphere-radius 25 --model auto --json "
      "cal.json\n"
      "  probecal calibrate scan.csv --sphere-radius 25 --solver simplex-ga "
      "--progressive spread\n"
      "  probecal calibrate scan.csv --sphere-radius 25 --loss huber "
      "--scale-noise 0.0002 --probe-noise 0.0003\n"
      "Exit codes: 0 calibrated (undetermined quantities and a model that "
      "does not fit are reported, not fatal), 2 bad usage or bad input, 3 the "
      "solver failed, 4 with --strict something is undetermined or the model "
      "does not fit the data.");
  return [o, sub]() -> int { return sub->parsed() ? RunCalibrate(*o) : -1; };
}

int RunCalibrate(const CalibrateOptions& o) {
  CalibrationOptions options;
  const bool auto_model = o.model == "auto";
  if ((!auto_model && !ParseModelType(o.model, &options.model)) ||
      !ParseOrientationModel(o.orientations, &options.orientations) ||
      !ParseLossType(o.loss, &options.loss) ||
      !ParseSolverType(o.solver, &options.solver) ||
      !ParseProgressiveOrder(o.progressive, &options.progressive)) {
    std::fprintf(stderr,
                 "probecal calibrate: bad --model, --orientations, --loss, "
                 "--solver or --progressive\n");
    return kExitBadInput;
  }
  options.sphere_radius = o.sphere_radius;
  options.simplex_ga.seed = o.seed;
  options.tip_radius = o.tip_radius;
  options.loss_scale = o.loss_scale;
  options.noise.scale = o.scale_noise;
  options.noise.probe = o.probe_noise;
  options.outliers.exclude = o.exclude_outliers;
  for (const auto& [name, value] :
       {std::pair{"--scale-noise", o.scale_noise},
        std::pair{"--probe-noise", o.probe_noise}}) {
    if (value && !std::isfinite(*value)) {
      std::fprintf(stderr,
                   "probecal calibrate: %s: expected a finite number, got "
                   "%g\n",
                   name, *value);
      return kExitBadInput;
    }
  }
  if (options.noise.given() && !(o.scale_noise.value_or(0.0) > 0.0 ||
                                 o.probe_noise.value_or(0.0) > 0.0)) {
    std::fprintf(stderr,
                 "probecal calibrate: --scale-noise and --probe-noise: at "
                 "least one must be positive\n");
    return kExitBadInput;
  }
  options.num_threads = o.threads;
  options.identifiability.undetermined_threshold = o.undetermined_threshold;
  if (!o.initial_matrix.empty()) {
    Eigen::Matrix3d m;
    const Status status = ParseMatrixText(o.initial_matrix, &m);
    if (!status.ok()) {
      std::fprintf(stderr, "probecal calibrate: --initial-matrix: %s\n",
                   status.message().c_str());
      return kExitBadInput;
    }
    options.initial_matrix = m;
  }
  std::string error;
  if (!options.IsValid(&error)) {
    std::fprintf(stderr, "probecal calibrate: %s\n", error.c_str());
    return kExitBadInput;
  }

  std::string calibrated_at;  // for the JSON's calibrated_at
  if (!o.json_path.empty()) {
    const Status status = CalibrationDate(&calibrated_at);
    if (!status.ok()) {
      std::fprintf(stderr, "probecal calibrate: %s\n",
                   status.message().c_str());
      return kExitBadInput;
    }
  }

  Dataset dataset;
  DatasetLines point_lines;  // for the JSON's outlier_lines
  Status status = ReadDatasetCsv(o.data_path, &dataset,
                                 MaxPointsLimits(o.max_points), &point_lines);
  if (!status.ok()) {
    std::fprintf(stderr, "probecal calibrate: %s\n", status.message().c_str());
    return kExitBadInput;
  }
  CalibrationResult result;
  status = auto_model ? SelectModel(dataset, options, &result)
                      : Calibrate(dataset, options, &result);
  if (!status.ok()) {
    std::fprintf(stderr, "probecal calibrate: %s: %s\n", o.data_path.c_str(),
                 status.message().c_str());
    if (status.code() == StatusCode::kNumericalError) {
      // The solver's report explains a solver failure; a converged result
      // refused as implausible is explained by the message alone.
      if (!result.summary.IsSolutionUsable()) {
        std::fprintf(stderr, "%s", result.summary.FullReport().c_str());
      }
      return kExitSolverFailed;
    }
    return kExitBadInput;
  }
  std::printf("%s: calibration\n\n%s", o.data_path.c_str(),
              FormatCalibrationReport(result).c_str());
  if (o.full_report) std::printf("\n%s", result.summary.FullReport().c_str());
  if (!o.json_path.empty()) {
    status =
        WriteCalibrationJson(o.json_path, result, point_lines, calibrated_at);
    if (!status.ok()) {
      std::fprintf(stderr, "probecal calibrate: %s\n",
                   status.message().c_str());
      return kExitBadInput;
    }
  }
  if (!o.report_path.empty()) {
    status =
        WriteCalibrationReportSvg(o.report_path, dataset, result, o.data_path);
    if (!status.ok()) {
      std::fprintf(stderr, "probecal calibrate: --report: %s\n",
                   status.message().c_str());
      return kExitBadInput;
    }
  }
  if (o.strict && !result.uncertainty.determined) {
    std::fprintf(stderr,
                 "probecal calibrate: --strict: %zu quantities are not "
                 "determined by the data\n",
                 result.uncertainty.undetermined.size());
  }
  if (o.strict && !result.adequacy.adequate) {
    std::fprintf(stderr,
                 "probecal calibrate: --strict: the model does not fit the "
                 "data (%zu of %zu checks failed)\n",
                 result.adequacy.inadequacies.size(),
                 result.adequacy.checks.size());
  }
  if (o.strict &&
      (!result.uncertainty.determined || !result.adequacy.adequate)) {
    return kExitUndetermined;
  }
  return kExitOk;
}

}  // namespace probecal::cli
