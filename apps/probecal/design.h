// `probecal design`: the scan-design study (Cramer-Rao bounds of scan plans).
#ifndef PROBECAL_APPS_PROBECAL_DESIGN_H_
#define PROBECAL_APPS_PROBECAL_DESIGN_H_

#include <functional>

namespace CLI {
class App;
}

namespace probecal::cli {

std::function<int()> SetupDesign(CLI::App& app);

}  // namespace probecal::cli

#endif  // PROBECAL_APPS_PROBECAL_DESIGN_H_
