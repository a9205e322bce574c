// The progressive-subset driver: stage membership and the staged solve (see
// progressive.h).
#include "calibration/progressive.h"

#include <algorithm>
#include <chrono>
#include <cstddef>
#include <map>
#include <optional>

#include "calibration/calibrate_once.h"

namespace probecal::internal {
namespace {

// Positions 0..n-1 in bit-reversed order of the next power of two: each
// prefix of length 2^j is spread evenly over the n positions.
std::vector<std::size_t> BitReversedOrder(std::size_t n) {
  int bits = 0;
  while ((std::size_t{1} << bits) < n) ++bits;
  std::vector<std::size_t> order;
  order.reserve(n);
  for (std::size_t i = 0; i < (std::size_t{1} << bits); ++i) {
    std::size_t r = 0;
    for (int b = 0; b < bits; ++b) r |= ((i >> b) & 1u) << (bits - 1 - b);
    if (r < n) order.push_back(r);
  }
  return order;
}

}  // namespace

std::vector<std::vector<std::size_t>> ProgressiveStages(
    const Dataset& dataset, ProgressiveOrder order) {
  std::map<int, std::vector<std::size_t>> groups;
  for (std::size_t i = 0; i < dataset.size(); ++i) {
    groups[dataset.group[i]].push_back(i);
  }
  std::size_t largest = 0;
  for (auto& [id, members] : groups) {
    largest = std::max(largest, members.size());
    if (order == ProgressiveOrder::kSpread) {
      const std::vector<std::size_t> positions =
          BitReversedOrder(members.size());
      std::vector<std::size_t> reordered;
      reordered.reserve(members.size());
      for (std::size_t p : positions) reordered.push_back(members[p]);
      members = std::move(reordered);
    }
  }
  std::vector<std::vector<std::size_t>> stages;
  for (std::size_t per_group = 2; per_group < largest; per_group *= 2) {
    std::vector<std::size_t> stage;
    for (const auto& [id, members] : groups) {
      const std::size_t take = std::min(per_group, members.size());
      stage.insert(stage.end(), members.begin(),
                   members.begin() + static_cast<std::ptrdiff_t>(take));
    }
    std::sort(stage.begin(), stage.end());
    stages.push_back(std::move(stage));
  }
  std::vector<std::size_t> all(dataset.size());
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = i;
  stages.push_back(std::move(all));
  return stages;
}

Status CalibrateProgressive(const Dataset& dataset,
                            const CalibrationOptions& options,
                            CalibrationResult* result) {
  const auto t0 = std::chrono::steady_clock::now();
  const std::vector<std::vector<std::size_t>> stages =
      ProgressiveStages(dataset, options.progressive);
  CalibrationOptions stage_options = options;
  stage_options.progressive = ProgressiveOrder::kNone;
  std::vector<StageSummary> summaries;
  int total_iterations = 0;
  int total_evaluations = 0;
  CalibrationResult last;
  Status status;
  std::optional<StartKind> first_start;
  const bool seed_whole = HasFramePerOrientation(options.orientations) ||
                          core::HasQuadratic(options.model);
  std::optional<CalibrationParameters> seed;
  for (std::size_t j = 0; j < stages.size(); ++j) {
    const bool final_stage = j + 1 == stages.size();
    const Dataset subset = final_stage ? Dataset() : dataset.Select(stages[j]);
    const Dataset& data = final_stage ? dataset : subset;
    if (!final_stage && !ValidateCalibrationInput(data, stage_options).ok()) {
      continue;  // Too few points for the unknowns: nothing to solve yet.
    }
    const auto ts = std::chrono::steady_clock::now();
    CalibrationResult stage_result;
    status = CalibrateOnce(data, stage_options, &stage_result,
                           seed ? &*seed : nullptr);
    StageSummary stage;
    stage.points = data.size();
    stage.iterations = stage_result.summary.iterations;
    stage.evaluations = stage_result.summary.evaluations;
    stage.seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - ts)
            .count();
    stage.cost = stage_result.summary.final_cost;
    summaries.push_back(stage);
    total_iterations += std::max(0, stage.iterations);
    total_evaluations += std::max(0, stage.evaluations);
    if (!first_start) first_start = stage_result.summary.start;
    if (status.ok()) {
      // Seed the next stage (docs/method.md M6): a shared linear-or-simpler
      // frame by its matrix and tip radius (the center and offsets then
      // from sphere fits), richer models by the whole solution.
      if (seed_whole) {
        seed = stage_result.parameters;
      } else {
        stage_options.initial_matrix =
            stage_result.parameters.frame().machine_from_probe;
        stage_options.tip_radius = stage_result.parameters.frame().tip_radius;
      }
    }
    // An early stage that fails (a handful of points can reach a
    // non-physical optimum) seeds nothing; the next starts where this did.
    if (final_stage) last = std::move(stage_result);
  }
  last.summary.progressive = options.progressive;
  if (first_start) last.summary.start = *first_start;
  last.summary.stages = std::move(summaries);
  last.summary.iterations = total_iterations;
  last.summary.evaluations = total_evaluations;
  last.summary.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0)
          .count();
  *result = std::move(last);
  return status;
}

}  // namespace probecal::internal
