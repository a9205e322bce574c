// --max-points: the limit on the points a file may hold, one option for the
// commands that read point files (inspect, calibrate, apply, report,
// fit-sphere). The limit itself is the readers' (probecal/io/csv.h).
#ifndef PROBECAL_APPS_PROBECAL_MAX_POINTS_OPTION_H_
#define PROBECAL_APPS_PROBECAL_MAX_POINTS_OPTION_H_

#include <CLI/CLI.hpp>
#include <cstddef>
#include <string>

#include "probecal/io/csv.h"

namespace probecal::cli {

inline constexpr char kMaxPointsOption[] = "--max-points";

// Adds --max-points to `sub`, stored in *max_points (which holds the
// default, kDefaultMaxPoints).
inline CLI::Option* AddMaxPointsOption(CLI::App* sub, std::size_t* max_points) {
  return sub
      ->add_option(kMaxPointsOption, *max_points,
                   "Refuse a file of more than N points, before it fills the "
                   "memory (calibrating takes about 450 bytes a point)")
      ->type_name("N")
      ->check(CLI::PositiveNumber)
      ->default_str(std::to_string(kDefaultMaxPoints));
}

// The readers' limits for `max_points` from the option.
inline CsvReadLimits MaxPointsLimits(std::size_t max_points) {
  CsvReadLimits limits;
  limits.max_points = max_points;
  limits.max_points_option = kMaxPointsOption;
  return limits;
}

}  // namespace probecal::cli

#endif  // PROBECAL_APPS_PROBECAL_MAX_POINTS_OPTION_H_
