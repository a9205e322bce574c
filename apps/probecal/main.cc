// probecal: calibrate 3D scanning probes on coordinate measuring machines.
// The command table: each subcommand lives in its own file.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>
#include <functional>
#include <vector>

#include "apply.h"
#include "calibrate.h"
#include "design.h"
#include "exit_codes.h"
#include "export.h"
#include "fit_sphere.h"
#include "inspect.h"
#include "report.h"
#include "simulate.h"

namespace {

// The command line run; an exception it lets out is an internal error, which
// main reports.
int Run(int argc, char** argv) {
  CLI::App app{
      "probecal: calibrate 3D analog scanning probes on coordinate measuring "
      "machines from scans of a reference sphere.",
      "probecal"};
  app.set_version_flag("--version", "probecal 0.1.0");
  app.require_subcommand(1);
  app.footer(
      "Exit codes: 0 success, 1 internal error, 2 bad usage or bad input,\n"
      "3 solver failed, 4 undetermined with --strict.\n"
      "Run 'probecal SUBCOMMAND --help' for a subcommand's options.");

  std::vector<std::function<int()>> commands;
  commands.push_back(probecal::cli::SetupInspect(app));
  commands.push_back(probecal::cli::SetupCalibrate(app));
  commands.push_back(probecal::cli::SetupSimulate(app));
  commands.push_back(probecal::cli::SetupDesign(app));
  commands.push_back(probecal::cli::SetupApply(app));
  commands.push_back(probecal::cli::SetupReport(app));
  commands.push_back(probecal::cli::SetupFitSphere(app));
  commands.push_back(probecal::cli::SetupExport(app));

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);  // Prints the message and usage hint on stderr.
    return probecal::cli::kExitBadInput;
  }
  for (const auto& run : commands) {
    const int code = run();
    if (code >= 0) return code;
  }
  return probecal::cli::kExitBadInput;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return Run(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "probecal: internal error: %s\n", e.what());
  } catch (...) {
    std::fprintf(stderr, "probecal: internal error: unknown exception\n");
  }
  return probecal::cli::kExitInternal;
}
