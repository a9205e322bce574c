// `probecal export CAL.json --format c-header -o probe_cal.h`: a calibration
// in a form firmware builds take without a JSON parser.
#ifndef PROBECAL_APPS_PROBECAL_EXPORT_H_
#define PROBECAL_APPS_PROBECAL_EXPORT_H_

#include <functional>
#include <string>

namespace CLI {
class App;
}

namespace probecal::cli {

struct ExportOptions {
  std::string calibration_path;
  std::string format;       // "c-header"
  std::string output_path;  // "-": standard output
  std::string precision = "double";  // "double" or "float"
  std::string name = "PROBECAL_CALIBRATION";
  bool force = false;  // export an undetermined or inadequate calibration
};

std::function<int()> SetupExport(CLI::App& app);

int RunExport(const ExportOptions& options);

}  // namespace probecal::cli

#endif  // PROBECAL_APPS_PROBECAL_EXPORT_H_
