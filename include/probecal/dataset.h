// A dataset: the points logged while scanning a reference sphere.
//
// Each point pairs the machine's scale reading (where the undeflected tip
// centre is, machine frame) with the probe's deflection reading (probe frame),
// docs/method.md M1, and tags it with the scan-path segment (`group`, e.g. one
// circle, docs/method.md M5/M6) and the head orientation (docs/method.md M4; 0 is the
// reference orientation). Units are mm.
//
// Stored as a structure of arrays: 56 bytes a point, contiguous per quantity,
// so that large scans (10^6 points) stay small and stream well.
#ifndef PROBECAL_DATASET_H_
#define PROBECAL_DATASET_H_

#include <Eigen/Core>
#include <cstddef>
#include <vector>

namespace probecal {

// Head orientation ids run from 0 to this (an articulating head has at most a
// few hundred indexed positions); readers reject larger ids so that per-
// orientation tables stay small.
inline constexpr int kMaxOrientationId = 1023;

// The four arrays always have the same length (Add keeps them so; code that
// fills them directly must too).
struct Dataset {
  std::vector<Eigen::Vector3d> scale_in_machine;     // s = (sx, sy, sz)
  std::vector<Eigen::Vector3d> deflection_in_probe;  // p = (px, py, pz)
  std::vector<int> group;                            // >= 0
  std::vector<int> orientation;                      // >= 0

  std::size_t size() const { return scale_in_machine.size(); }
  bool empty() const { return scale_in_machine.empty(); }
  void Reserve(std::size_t n);
  void Clear();
  void Add(const Eigen::Vector3d& scale, const Eigen::Vector3d& deflection,
           int group_id = 0, int orientation_id = 0);
  // Appends point i of `source` (all four fields).
  void AddPointOf(const Dataset& source, std::size_t i);
  // The points at `indices`, in that order (repeats allowed).
  Dataset Select(const std::vector<std::size_t>& indices) const;
};

// What `probecal inspect` prints: counts and ranges of a dataset.
struct DatasetSummary {
  std::size_t num_points = 0;
  int num_groups = 0;        // distinct group ids
  int num_orientations = 0;  // distinct orientation ids
  int max_group = -1;
  int max_orientation = -1;
  std::vector<std::size_t> points_per_orientation;  // index = orientation id
  Eigen::Vector3d scale_min = Eigen::Vector3d::Zero();
  Eigen::Vector3d scale_max = Eigen::Vector3d::Zero();
  double deflection_min = 0.0;   // min |p|, mm
  double deflection_max = 0.0;   // max |p|, mm
  double deflection_mean = 0.0;  // mean |p|, mm
};

DatasetSummary Summarize(const Dataset& dataset);

}  // namespace probecal

#endif  // PROBECAL_DATASET_H_
