// `probecal fit-sphere`.
#ifndef PROBECAL_APPS_PROBECAL_FIT_SPHERE_H_
#define PROBECAL_APPS_PROBECAL_FIT_SPHERE_H_

#include <functional>

namespace CLI {
class App;
}

namespace probecal::cli {

std::function<int()> SetupFitSphere(CLI::App& app);

}  // namespace probecal::cli

#endif  // PROBECAL_APPS_PROBECAL_FIT_SPHERE_H_
