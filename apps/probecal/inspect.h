// `probecal inspect DATA.csv`: validate a dataset and summarise it.
#ifndef PROBECAL_APPS_PROBECAL_INSPECT_H_
#define PROBECAL_APPS_PROBECAL_INSPECT_H_

#include <cstddef>
#include <functional>
#include <string>

#include "probecal/io/csv.h"

namespace CLI {
class App;
}

namespace probecal::cli {

struct InspectOptions {
  std::string data_path;
  std::size_t max_points = kDefaultMaxPoints;  // --max-points
};

// Adds the subcommand to `app`; the returned callable runs it once parsed.
std::function<int()> SetupInspect(CLI::App& app);

int RunInspect(const InspectOptions& options);

}  // namespace probecal::cli

#endif  // PROBECAL_APPS_PROBECAL_INSPECT_H_
