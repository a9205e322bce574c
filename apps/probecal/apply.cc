#include "apply.h"

#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>
#include <system_error>

#include "exit_codes.h"
#include "max_points_option.h"
#include "probecal/calibration/calibration.h"
#include "probecal/io/applied_csv.h"
#include "probecal/io/atomic_file.h"
#include "probecal/io/calibration_json.h"
#include "probecal/io/core_calibration.h"
#include "probecal/io/csv.h"

namespace probecal::cli {
namespace {

// True if `output` names the same existing file as `input`.
bool SameFile(const std::string& output, const std::string& input) {
  std::error_code error;
  return std::filesystem::equivalent(output, input, error) && !error;
}

int Fail(const std::string& message) {
  std::fprintf(stderr, "probecal apply: %s\n", message.c_str());
  return kExitBadInput;
}

}  // namespace

std::function<int()> SetupApply(CLI::App& app) {
  auto o = std::make_shared<ApplyOptions>();
  CLI::App* sub = app.add_subcommand(
      "apply",
      "Apply a calibration to raw readings: tip centres (and surface points) "
      "in machine coordinates");
  sub->add_option("CAL.json", o->calibration_path,
                  "Calibration written by `probecal calibrate --json`")
      ->required();
  sub->add_option("DATA.csv", o->data_path,
                  "Readings: sx,sy,sz,px,py,pz[,orientation] and any other "
                  "columns, which are kept")
      ->required();
  sub->add_option("-o,--output", o->output_path,
                  "Output CSV: the input's columns and rows followed by "
                  "x,y,z (and qx,qy,qz); '-' for standard output")
      ->required();
  CLI::Option* surface =
      sub->add_flag("--surface", o->surface,
                    "Also the surface contact points qx,qy,qz: the tip "
                    "centre minus the tip radius along the deflection");
  sub->add_option("--min-deflection", o->min_deflection,
                  "With --surface: below this |A p| the contact direction "
                  "is undefined and q is left empty, mm")
      ->check(CLI::Validator(
          [](std::string& text) -> std::string {
            char* end = nullptr;
            const double value = std::strtod(text.c_str(), &end);
            const bool ok = !text.empty() && *end == '\0' &&
                            std::isfinite(value) && value >= 0.0;
            return ok ? std::string()
                      : "expected a non-negative number of mm, got '" + text +
                            "'";
          },
          "MM"))
      ->needs(surface)
      ->default_str("0.001");
  AddMaxPointsOption(sub, &o->max_points);
  sub->footer(
      "Examples:\n"
      "  probecal apply cal.json scan.csv -o tips.csv\n"
      "  probecal apply cal.json scan.csv -o - --surface --min-deflection "
      "0.005\n"
      "Every input row is kept, in order, with its text unchanged; values "
      "are written in the shortest form that reads back exactly. A row "
      "whose orientation is not in the calibration is an error. The output "
      "is written whole or not at all.\n"
      "Exit codes: 0 applied (rows without a contact direction are counted "
      "in a warning), 2 bad usage or bad input.");
  return [o, sub]() -> int { return sub->parsed() ? RunApply(*o) : -1; };
}

int RunApply(const ApplyOptions& o) {
  const bool to_stdout = o.output_path == "-";
  if (!to_stdout && (SameFile(o.output_path, o.calibration_path) ||
                     SameFile(o.output_path, o.data_path))) {
    return Fail("--output '" + o.output_path +
                "' names an input file; refusing to overwrite it");
  }
  CalibrationResult calibration;
  Status status = ReadCalibrationJson(o.calibration_path, &calibration);
  if (!status.ok()) return Fail(status.message());
  // The core's struct, about 250 KiB: on the heap. Each orientation is
  // applied with its own frame, tip radius and (quadratic model) Q.
  auto core_calibration = std::make_unique<FullProbeCalibration>();
  status = ToProbeCalibration(calibration.parameters, core_calibration.get());
  if (!status.ok()) return Fail(o.calibration_path + ": " + status.message());

  DatasetRows rows;
  status =
      ReadDatasetCsvRows(o.data_path, &rows, MaxPointsLimits(o.max_points));
  if (!status.ok()) return Fail(status.message());

  const std::size_t n = rows.size();
  const Dataset& data = rows.dataset;
  AppliedColumns applied;
  applied.with_surface = o.surface;
  applied.tip_in_machine.resize(n);
  if (o.surface) {
    applied.surface_in_machine.resize(n);
    applied.surface_defined.assign(n, 0);
  }
  std::size_t undefined = 0, first_undefined = 0;
  // Runs of rows with one orientation go through the core's batched calls
  // (bit for bit the per-row results), in chunks whose count fits an int;
  // the first failing row is reported as a row-by-row loop would.
  static_assert(sizeof(Eigen::Vector3d) == 3 * sizeof(double),
                "a std::vector<Eigen::Vector3d> is an x,y,z array");
  constexpr std::size_t kMaxChunk = std::size_t{1} << 16;
  for (std::size_t begin = 0; begin < n;) {
    const int k = data.orientation[begin];
    std::size_t end = begin + 1;
    while (end < n && end - begin < kMaxChunk && data.orientation[end] == k) {
      ++end;
    }
    const int count = static_cast<int>(end - begin);
    const double* s = data.scale_in_machine[begin].data();
    const double* p = data.deflection_in_probe[begin].data();
    double* tip = applied.tip_in_machine[begin].data();
    core::BatchReport report;
    core::CoreStatus result = core::CoreStatus::kOk;
    if (o.surface) {
      result = core_calibration->SurfacePoints(
          s, p, count, k, o.min_deflection,
          applied.surface_in_machine[begin].data(), tip,
          reinterpret_cast<unsigned char*>(&applied.surface_defined[begin]),
          &report);
      if (result == core::CoreStatus::kUndefinedDirection) {
        if (undefined == 0) first_undefined = begin + report.first_undefined;
        undefined += static_cast<std::size_t>(report.num_undefined);
        result = core::CoreStatus::kOk;  // The tip centres were written.
      }
    } else {
      result = core_calibration->TipCenters(s, p, count, k, tip, &report);
    }
    if (result == core::CoreStatus::kBadOrientation) {
      return Fail(rows.Location(begin, rows.orientation_column) +
                  ": orientation " + std::to_string(k) +
                  " is not in the calibration " + o.calibration_path +
                  " (it holds orientations 0 to " +
                  std::to_string(core_calibration->num_orientations - 1) + ")");
    }
    if (result != core::CoreStatus::kOk) {
      const std::size_t at =
          result == core::CoreStatus::kNonFinite && report.first_non_finite >= 0
              ? begin + static_cast<std::size_t>(report.first_non_finite)
              : begin;
      return Fail(rows.Location(at, -1) + ": " + core::CoreStatusName(result));
    }
    begin = end;
  }

  std::string csv;
  status = FormatAppliedCsv(rows, applied, &csv);
  if (!status.ok()) return Fail(status.message());
  if (to_stdout) {
    if (std::fwrite(csv.data(), 1, csv.size(), stdout) != csv.size() ||
        std::fflush(stdout) != 0) {
      return Fail("cannot write to standard output");
    }
  } else {
    status = WriteFileAtomically(o.output_path, csv);
    if (!status.ok()) return Fail(status.message());
  }

  if (n == 0) {
    std::fprintf(stderr, "probecal apply: warning: %s has no data rows\n",
                 o.data_path.c_str());
  }
  if (undefined > 0) {
    std::fprintf(stderr,
                 "probecal apply: warning: %zu of %zu points have a deflection "
                 "%s below %g mm: no contact direction, qx,qy,qz left "
                 "empty (first at %s)\n",
                 undefined, n,
                 core_calibration->has_quadratic ? "|A p + Q m(p)|" : "|A p|",
                 o.min_deflection,
                 rows.Location(first_undefined, -1).c_str());
  }
  if (!to_stdout) {
    std::printf("%s: %zu points, tip centres%s, from %s and %s\n",
                o.output_path.c_str(), n,
                o.surface ? " and surface points" : "",
                o.calibration_path.c_str(), o.data_path.c_str());
  }
  return kExitOk;
}

}  // namespace probecal::cli
