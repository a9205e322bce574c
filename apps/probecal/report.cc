// `probecal report CAL.json DATA.csv -o REPORT.svg`: the SVG report of a
// calibration on a dataset (the one it was calibrated from, or a later scan
// of the same sphere to check it), residuals recomputed for those data.
#include "report.h"

#include <CLI/CLI.hpp>
#include <cstdio>
#include <memory>
#include <string>

#include "exit_codes.h"
#include "max_points_option.h"
#include "probecal/calibration/adequacy.h"
#include "probecal/calibration/calibration.h"
#include "probecal/calibration/evaluate.h"
#include "probecal/io/calibration_json.h"
#include "probecal/io/csv.h"
#include "probecal/io/svg_report.h"

namespace probecal::cli {
namespace {

struct ReportOptions {
  std::string calibration_path;
  std::string data_path;
  std::string output_path;
  std::size_t max_points = kDefaultMaxPoints;  // --max-points
};

int RunReport(const ReportOptions& o) {
  CalibrationResult calibration;
  Status status = ReadCalibrationJson(o.calibration_path, &calibration);
  if (!status.ok()) {
    std::fprintf(stderr, "probecal report: %s\n", status.message().c_str());
    return kExitBadInput;
  }
  Dataset dataset;
  status = ReadDatasetCsv(o.data_path, &dataset, MaxPointsLimits(o.max_points));
  if (!status.ok()) {
    std::fprintf(stderr, "probecal report: %s\n", status.message().c_str());
    return kExitBadInput;
  }
  // The residuals, statistics, outliers and adequacy checks of these data
  // under the calibration, by the same rules as calibrate's (with the noise
  // the calibration was given), replacing those saved for its own data.
  CalibrationOptions options;
  options.noise = calibration.summary.noise;
  status = EvaluateCalibration(dataset, options, &calibration);
  if (status.ok()) {
    status = AssessAdequacy(dataset, options, calibration,
                            &calibration.adequacy);
  }
  if (!status.ok()) {
    std::fprintf(stderr, "probecal report: %s with calibration %s: %s\n",
                 o.data_path.c_str(), o.calibration_path.c_str(),
                 status.message().c_str());
    return kExitBadInput;
  }
  status = WriteCalibrationReportSvg(
      o.output_path, dataset, calibration,
      o.data_path + " with calibration " + o.calibration_path);
  if (!status.ok()) {
    std::fprintf(stderr, "probecal report: -o: %s\n", status.message().c_str());
    return kExitBadInput;
  }
  std::printf(
      "%s: %zu points of %s, rms %.4f um, max |e| %.4f um, %zu outliers%s%s\n",
      o.output_path.c_str(), dataset.size(), o.data_path.c_str(),
      calibration.residuals.rms * 1e3, calibration.residuals.max_abs * 1e3,
      calibration.outliers.size(),
      calibration.uncertainty.determined ? "" : "; calibration NOT DETERMINED",
      calibration.adequacy.adequate ? "" : "; the model does NOT FIT these data");
  return kExitOk;
}

}  // namespace

std::function<int()> SetupReport(CLI::App& app) {
  auto o = std::make_shared<ReportOptions>();
  CLI::App* sub = app.add_subcommand(
      "report", "Draw a calibration's residuals on a dataset as an SVG report");
  sub->add_option("CAL.json", o->calibration_path,
                  "Calibration written by 'probecal calibrate --json'")
      ->required();
  sub->add_option("DATA.csv", o->data_path,
                  "Dataset CSV file (the calibration's own or a later scan "
                  "of the same sphere)")
      ->required();
  sub->add_option("-o,--output", o->output_path, "SVG file to write")
      ->required();
  AddMaxPointsOption(sub, &o->max_points);
  sub->footer(
      "The report: residual (um) against the angle along each group, one "
      "trace per group, a histogram of the residuals, outliers in red, and "
      "the calibration with its standard deviations; quantities the data do "
      "not determine are red. One self-contained SVG (no network, no "
      "external fonts), written whole or not at all.\n"
      "Examples:\n"
      "  probecal calibrate data/sample.csv --sphere-radius 25 --json "
      "cal.json\n"
      "  probecal report cal.json data/sample.csv -o report.svg\n"
      "  probecal calibrate data/sample.csv --sphere-radius 25 --report "
      "report.svg\n"
      "Exit codes: 0 written, 2 bad usage, a bad or unreadable file, data "
      "with a head orientation the calibration lacks, or an output that "
      "cannot be written.");
  return [o, sub]() -> int { return sub->parsed() ? RunReport(*o) : -1; };
}

}  // namespace probecal::cli
