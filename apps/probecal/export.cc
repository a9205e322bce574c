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
#include "probecal/status.h"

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
  sub->add_option("--precision", o->precision,
                  "double (probecal_calibration, 17 significant digits) or "
                  "float (probecal_calibration_f, 9 digits: the float "
                  "nearest each value)")
      ->check(CLI::IsMember({"double", "float"}))
      ->capture_default_str();
  sub->add_option("--name", o->name,
                  "Name of the constant (a C identifier; NAME_ID, "
                  "NAME_MODEL and NAME_CALIBRATED_AT are defined too): "
                  "headers of different names go into one C file")
      ->capture_default_str();
  sub->add_flag("--force", o->force,
                "Export a calibration its data do not determine or whose "
                "model does not fit (a warning, and the header says so)");
  sub->footer(
      "Example:\n"
      "  probecal export cal.json --format c-header --precision float "
      "--name STYLUS_A -o stylus_a.h\n"
      "The header (C99, designated initialisers) defines `static const "
      "probecal_calibration NAME` (probecal_calibration_f with --precision "
      "float) for probecal_tip_center() and probecal_surface_point() (their "
      "_f and _mixed forms for float), checks at compile time that "
      "c_api.h's PROBECAL_C_API_VERSION is the one it was written for "
      "(#error if not: export again), and names the calibration's id "
      "(FNV-1a 64 of the file's bytes), date and model. The same file gives "
      "the same bytes.\n"
      "Exit codes: 0 exported, 2 bad usage, bad input, a calibration the C "
      "API cannot hold (more than PROBECAL_C_MAX_ORIENTATIONS "
      "orientations), or one not determined by its data or whose model "
      "does not fit it (without --force).");
  return [o, sub]() -> int { return sub->parsed() ? RunExport(*o) : -1; };
}

int RunExport(const ExportOptions& o) {
  if (o.format != "c-header") {
    return Fail("unknown --format '" + o.format + "'; expected c-header");
  }
  CHeaderOptions header_options;
  if (o.precision == "float") {
    header_options.precision = CHeaderPrecision::kFloat;
  } else if (o.precision != "double") {
    return Fail("unknown --precision '" + o.precision +
                "'; expected double or float");
  }
  Status status = CheckCHeaderName(o.name);
  if (!status.ok()) return Fail(status.message());
  const bool to_stdout = o.output_path == "-";
  std::error_code error;
  if (!to_stdout &&
      std::filesystem::equivalent(o.output_path, o.calibration_path, error) &&
      !error) {
    return Fail("--output '" + o.output_path +
                "' names the calibration file; refusing to overwrite it");
  }
  // The id is the hash of the bytes read, the calibration parsed from them.
  std::string bytes;
  status = ReadFile(o.calibration_path, &bytes);
  if (!status.ok()) return Fail(status.message());
  CalibrationResult calibration;
  status = ParseCalibrationJson(bytes, o.calibration_path, &calibration,
                                nullptr, &header_options.calibrated_at);
  if (!status.ok()) return Fail(status.message());
  const Status fitness = CheckExportable(calibration);
  if (!fitness.ok() && !o.force) {
    return Fail(o.calibration_path +
                ": refusing to export a calibration unfit for measurement: " +
                fitness.message() + "; --force exports it all the same");
  }
  header_options.name = o.name;
  header_options.source_name = o.calibration_path;
  header_options.header_name = to_stdout ? "" : o.output_path;
  header_options.calibration_id = CalibrationId(bytes);
  header_options.force = o.force;
  std::string header;
  status = CalibrationToCHeader(calibration, header_options, &header);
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
  if (!fitness.ok()) {
    std::fprintf(stderr,
                 "probecal export: warning: --force: %s is unfit for "
                 "measurement: %s; exported all the same, and the header "
                 "says so\n",
                 o.calibration_path.c_str(), fitness.message().c_str());
  }
  return kExitOk;
}

}  // namespace probecal::cli
