// `probecal report`.
#ifndef PROBECAL_APPS_PROBECAL_REPORT_H_
#define PROBECAL_APPS_PROBECAL_REPORT_H_

#include <functional>

namespace CLI {
class App;
}

namespace probecal::cli {

std::function<int()> SetupReport(CLI::App& app);

}  // namespace probecal::cli

#endif  // PROBECAL_APPS_PROBECAL_REPORT_H_
