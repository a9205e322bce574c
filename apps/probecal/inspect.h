// `probecal inspect DATA.csv`: validate a dataset and summarise it.
#ifndef PROBECAL_APPS_PROBECAL_INSPECT_H_
#define PROBECAL_APPS_PROBECAL_INSPECT_H_

#include <functional>
#include <string>

namespace CLI {
class App;
}

namespace probecal::cli {

struct InspectOptions {
  std::string data_path;
};

// Adds the subcommand to `app`; the returned callable runs it once parsed.
std::function<int()> SetupInspect(CLI::App& app);

int RunInspect(const InspectOptions& options);

}  // namespace probecal::cli

#endif  // PROBECAL_APPS_PROBECAL_INSPECT_H_
