#include "export.h"

#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <system_error>

#include "exit_codes.h"
#include "probecal/calibration/calibration.h"
#include "probecal/io/atomic_file.h"
#include "probecal/io/c_header_export.h"
#include "probecal/io/calibration_json.h"

namespace probecal::cli {
namespace {

int Fail(const std::string& message) {
  std::fprintf(stderr, "probecal export: %s\n", message.c_str());
  return kExitBadInput;
}

}  // namespace

std::function<int()> SetupExport(CLI::App& app) {
  auto o = std::make_shared<ExportOptions>();
  CLI::App* sub = app.add_subcommand(
      "export",
      "Export a calibration for firmware: a C header for the probecal C API");
  sub->add_option("CAL.json", o->calibration_path,
                  "Calibration written by `probecal calibrate --json`")
      ->required();
  sub->add_option("--format", o->format,
                  "Output format: c-header (constants for "
                  "probecal/core/c_api.h)")
      ->required()
      ->check(CLI::IsMember({"c-header"}));
  sub->add_option("-o,--output", o->output_path,
                  "Output file; '-' for standard output")
      ->required();
  sub->footer(
      "Example:\n"
      "  probecal export cal.json --format c-header -o probe_cal.h\n"
      "The header defines `static const probecal_calibration "
      "PROBECAL_CALIBRATION` (17 significant digits: the doubles read back "
      "exactly) for probecal_tip_center() and probecal_surface_point(); it "
      "holds no date, so the same calibration gives the same bytes.\n"
      "Exit codes: 0 exported, 2 bad usage, bad input or a calibration the C "
      "API cannot hold (more than PROBECAL_C_MAX_ORIENTATIONS "
      "orientations).");
  return [o, sub]() -> int { return sub->parsed() ? RunExport(*o) : -1; };
}

int RunExport(const ExportOptions& o) {
  if (o.format != "c-header") {
    return Fail("unknown --format '" + o.format + "'; expected c-header");
  }
  const bool to_stdout = o.output_path == "-";
  std::error_code error;
  if (!to_stdout &&
      std::filesystem::equivalent(o.output_path, o.calibration_path, error) &&
      !error) {
    return Fail("--output '" + o.output_path +
                "' names the calibration file; refusing to overwrite it");
  }
  CalibrationResult calibration;
  Status status = ReadCalibrationJson(o.calibration_path, &calibration);
  if (!status.ok()) return Fail(status.message());
  std::string header;
  status = CalibrationToCHeader(calibration, o.calibration_path,
                                to_stdout ? "" : o.output_path, &header);
  if (!status.ok()) return Fail(o.calibration_path + ": " + status.message());
  if (to_stdout) {
    if (std::fwrite(header.data(), 1, header.size(), stdout) != header.size() ||
        std::fflush(stdout) != 0) {
      return Fail("cannot write to standard output");
    }
  } else {
    status = WriteFileAtomically(o.output_path, header);
    if (!status.ok()) return Fail(status.message());
  }
  if (!calibration.uncertainty.determined) {
    std::fprintf(stderr,
                 "probecal export: warning: %s is not determined by its data "
                 "(%zu quantities); the header says so\n",
                 o.calibration_path.c_str(),
                 calibration.uncertainty.undetermined.size());
  }
  return kExitOk;
}

}  // namespace probecal::cli
