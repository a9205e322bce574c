// `probecal apply CAL.json DATA.csv -o OUT.csv [--surface]`: a calibration
// applied to raw readings, giving tip centres (and surface points).
#ifndef PROBECAL_APPS_PROBECAL_APPLY_H_
#define PROBECAL_APPS_PROBECAL_APPLY_H_

#include <cstddef>
#include <functional>
#include <string>

#include "probecal/core/apply.h"
#include "probecal/io/csv.h"

namespace CLI {
class App;
}

namespace probecal::cli {

struct ApplyOptions {
  std::string calibration_path;
  std::string data_path;
  std::string output_path;  // "-": standard output
  bool surface = false;
  double min_deflection = core::kDefaultMinDeflection;  // mm
  std::size_t max_points = kDefaultMaxPoints;           // --max-points
};

std::function<int()> SetupApply(CLI::App& app);

int RunApply(const ApplyOptions& options);

}  // namespace probecal::cli

#endif  // PROBECAL_APPS_PROBECAL_APPLY_H_
