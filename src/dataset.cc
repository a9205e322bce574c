#include "probecal/dataset.h"

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace probecal {
namespace {

// Number of distinct values in `ids`. A dense table when the ids are small
// (the usual case: a few circles, a few orientations), otherwise a sorted
// copy, so that a stray huge id costs time rather than gigabytes.
int CountDistinct(const std::vector<int>& ids, int min_id, int max_id) {
  if (ids.empty()) return 0;
  const std::int64_t span = static_cast<std::int64_t>(max_id) - min_id + 1;
  if (span <= static_cast<std::int64_t>(ids.size()) + 1024) {
    std::vector<char> seen(static_cast<std::size_t>(span), 0);
    int count = 0;
    for (const int id : ids) {
      char& s = seen[static_cast<std::size_t>(static_cast<std::int64_t>(id) -
                                              min_id)];
      count += s == 0;
      s = 1;
    }
    return count;
  }
  std::vector<int> sorted = ids;
  std::sort(sorted.begin(), sorted.end());
  return static_cast<int>(std::unique(sorted.begin(), sorted.end()) -
                          sorted.begin());
}

}  // namespace

void Dataset::Reserve(std::size_t n) {
  scale_in_machine.reserve(n);
  deflection_in_probe.reserve(n);
  group.reserve(n);
  orientation.reserve(n);
}

void Dataset::Clear() {
  scale_in_machine.clear();
  deflection_in_probe.clear();
  group.clear();
  orientation.clear();
}

void Dataset::Add(const Eigen::Vector3d& scale,
                  const Eigen::Vector3d& deflection, int group_id,
                  int orientation_id) {
  scale_in_machine.push_back(scale);
  deflection_in_probe.push_back(deflection);
  group.push_back(group_id);
  orientation.push_back(orientation_id);
}

void Dataset::AddPointOf(const Dataset& source, std::size_t i) {
  Add(source.scale_in_machine[i], source.deflection_in_probe[i],
      source.group[i], source.orientation[i]);
}

Dataset Dataset::Select(const std::vector<std::size_t>& indices) const {
  Dataset out;
  out.Reserve(indices.size());
  for (std::size_t i : indices) out.AddPointOf(*this, i);
  return out;
}

DatasetSummary Summarize(const Dataset& dataset) {
  DatasetSummary summary;
  const std::size_t n = dataset.size();
  if (n == 0) return summary;
  summary.num_points = n;

  const auto [group_min, group_max] =
      std::minmax_element(dataset.group.begin(), dataset.group.end());
  const auto [orientation_min, orientation_max] = std::minmax_element(
      dataset.orientation.begin(), dataset.orientation.end());
  summary.max_group = *group_max;
  summary.max_orientation = *orientation_max;
  summary.num_groups = CountDistinct(dataset.group, *group_min, *group_max);
  summary.num_orientations =
      CountDistinct(dataset.orientation, *orientation_min, *orientation_max);

  // Indexed by id, as the header promises; negative ids (which the CSV
  // reader rejects) are counted as distinct but have no slot.
  if (summary.max_orientation >= 0) {
    summary.points_per_orientation.assign(
        static_cast<std::size_t>(summary.max_orientation) + 1, 0);
    for (const int id : dataset.orientation) {
      if (id >= 0) ++summary.points_per_orientation[id];
    }
  }

  summary.scale_min = dataset.scale_in_machine[0];
  summary.scale_max = dataset.scale_in_machine[0];
  for (const Eigen::Vector3d& s : dataset.scale_in_machine) {
    summary.scale_min = summary.scale_min.cwiseMin(s);
    summary.scale_max = summary.scale_max.cwiseMax(s);
  }

  double sum = 0.0;
  summary.deflection_min = dataset.deflection_in_probe[0].norm();
  summary.deflection_max = summary.deflection_min;
  for (const Eigen::Vector3d& p : dataset.deflection_in_probe) {
    const double norm = p.norm();
    summary.deflection_min = std::min(summary.deflection_min, norm);
    summary.deflection_max = std::max(summary.deflection_max, norm);
    sum += norm;
  }
  summary.deflection_mean = sum / static_cast<double>(n);
  return summary;
}

}  // namespace probecal
