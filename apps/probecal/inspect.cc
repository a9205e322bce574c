#include "inspect.h"

#include <CLI/CLI.hpp>
#include <cstdio>
#include <memory>

#include "exit_codes.h"
#include "max_points_option.h"
#include "probecal/dataset.h"
#include "probecal/io/csv.h"

namespace probecal::cli {

std::function<int()> SetupInspect(CLI::App& app) {
  auto options = std::make_shared<InspectOptions>();
  CLI::App* sub = app.add_subcommand(
      "inspect", "Validate a dataset CSV and print a summary of it");
  sub->add_option("DATA.csv", options->data_path, "Dataset CSV file")
      ->required();
  AddMaxPointsOption(sub, &options->max_points);
  sub->footer(
      "Example:\n  probecal inspect data/sample.csv\n"
      "Exit 0 when the file is a valid dataset, 2 with the error on stderr "
      "otherwise.");
  return [options, sub]() -> int {
    return sub->parsed() ? RunInspect(*options) : -1;
  };
}

int RunInspect(const InspectOptions& options) {
  Dataset dataset;
  const Status status = ReadDatasetCsv(options.data_path, &dataset,
                                       MaxPointsLimits(options.max_points));
  if (!status.ok()) {
    std::fprintf(stderr, "probecal inspect: %s\n", status.message().c_str());
    return kExitBadInput;
  }
  const DatasetSummary s = Summarize(dataset);
  std::printf("%s: valid probecal dataset\n", options.data_path.c_str());
  std::printf("  points        %zu\n", s.num_points);
  std::printf("  groups        %d (ids 0..%d)\n", s.num_groups, s.max_group);
  std::printf("  orientations  %d (ids 0..%d)\n", s.num_orientations,
              s.max_orientation);
  for (std::size_t k = 0; k < s.points_per_orientation.size(); ++k) {
    if (s.points_per_orientation[k] == 0) continue;
    std::printf("    orientation %zu: %zu points\n", k,
                s.points_per_orientation[k]);
  }
  const char* axis_names[3] = {"sx", "sy", "sz"};
  for (int i = 0; i < 3; ++i) {
    std::printf("  %s            [%.6f, %.6f] mm\n", axis_names[i],
                s.scale_min(i), s.scale_max(i));
  }
  std::printf("  |p|           min %.6f  max %.6f  mean %.6f mm\n",
              s.deflection_min, s.deflection_max, s.deflection_mean);
  return kExitOk;
}

}  // namespace probecal::cli
