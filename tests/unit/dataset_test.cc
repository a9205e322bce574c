#include "probecal/dataset.h"

#include <gtest/gtest.h>

#include <vector>

namespace probecal {
namespace {

// Exact decimal inputs with exact norms (3-4-5, 2-3-6-7 triangles): the
// summary must match to rounding.
constexpr double kTol = 1e-12;  // mm

TEST(DatasetTest, AddReserveClear) {
  Dataset dataset;
  EXPECT_TRUE(dataset.empty());
  dataset.Reserve(10);
  EXPECT_GE(dataset.scale_in_machine.capacity(), 10u);
  EXPECT_GE(dataset.deflection_in_probe.capacity(), 10u);
  EXPECT_GE(dataset.group.capacity(), 10u);
  EXPECT_GE(dataset.orientation.capacity(), 10u);
  EXPECT_TRUE(dataset.empty());

  dataset.Add({1, 2, 3}, {4, 5, 6});
  dataset.Add({7, 8, 9}, {10, 11, 12}, 3, 4);
  ASSERT_EQ(dataset.size(), 2u);
  EXPECT_EQ(dataset.deflection_in_probe.size(), 2u);
  EXPECT_EQ(dataset.scale_in_machine[1], Eigen::Vector3d(7, 8, 9));
  EXPECT_EQ(dataset.deflection_in_probe[0], Eigen::Vector3d(4, 5, 6));
  EXPECT_EQ(dataset.group, (std::vector<int>{0, 3}));
  EXPECT_EQ(dataset.orientation, (std::vector<int>{0, 4}));

  dataset.Clear();
  EXPECT_TRUE(dataset.empty());
  EXPECT_TRUE(dataset.deflection_in_probe.empty());
  EXPECT_TRUE(dataset.group.empty());
  EXPECT_TRUE(dataset.orientation.empty());
}

TEST(DatasetTest, SelectKeepsAllFieldsInIndexOrder) {
  Dataset d;
  for (int i = 0; i < 4; ++i) {
    d.Add(Eigen::Vector3d(i, 0, 0), Eigen::Vector3d(0, i, 0), 10 + i, i % 2);
  }
  const Dataset picked = d.Select({3, 0, 3});
  ASSERT_EQ(picked.size(), 3u);
  EXPECT_EQ(picked.scale_in_machine[0], Eigen::Vector3d(3, 0, 0));
  EXPECT_EQ(picked.deflection_in_probe[1], Eigen::Vector3d(0, 0, 0));
  EXPECT_EQ(picked.group, (std::vector<int>{13, 10, 13}));
  EXPECT_EQ(picked.orientation, (std::vector<int>{1, 0, 1}));
  EXPECT_TRUE(d.Select({}).empty());
}

TEST(SummarizeTest, EmptyDatasetGivesDefaultSummary) {
  const DatasetSummary summary = Summarize(Dataset());
  EXPECT_EQ(summary.num_points, 0u);
  EXPECT_EQ(summary.num_groups, 0);
  EXPECT_EQ(summary.num_orientations, 0);
  EXPECT_EQ(summary.max_group, -1);
  EXPECT_EQ(summary.max_orientation, -1);
  EXPECT_TRUE(summary.points_per_orientation.empty());
  EXPECT_EQ(summary.scale_min, Eigen::Vector3d::Zero());
  EXPECT_EQ(summary.scale_max, Eigen::Vector3d::Zero());
  EXPECT_EQ(summary.deflection_min, 0.0);
  EXPECT_EQ(summary.deflection_max, 0.0);
  EXPECT_EQ(summary.deflection_mean, 0.0);
}

TEST(SummarizeTest, HandComputed) {
  Dataset dataset;
  dataset.Add({1, 2, 3}, {3, 4, 0}, 0, 0);       // |p| = 5
  dataset.Add({-1, 5, 0}, {0, 0, -1}, 2, 0);     // |p| = 1
  dataset.Add({4, -3, 2}, {0, 0.6, 0.8}, 2, 2);  // |p| = 1
  dataset.Add({0, 0, 10}, {2, -3, 6}, 5, 2);     // |p| = 7
  const DatasetSummary summary = Summarize(dataset);
  EXPECT_EQ(summary.num_points, 4u);
  EXPECT_EQ(summary.num_groups, 3);  // {0, 2, 5}
  EXPECT_EQ(summary.max_group, 5);
  EXPECT_EQ(summary.num_orientations, 2);  // {0, 2}
  EXPECT_EQ(summary.max_orientation, 2);
  EXPECT_EQ(summary.points_per_orientation,
            (std::vector<std::size_t>{2, 0, 2}));
  EXPECT_EQ(summary.scale_min, Eigen::Vector3d(-1, -3, 0));
  EXPECT_EQ(summary.scale_max, Eigen::Vector3d(4, 5, 10));
  EXPECT_NEAR(summary.deflection_min, 1.0, kTol);
  EXPECT_NEAR(summary.deflection_max, 7.0, kTol);
  EXPECT_NEAR(summary.deflection_mean, 14.0 / 4.0, kTol);
}

TEST(SummarizeTest, SinglePoint) {
  Dataset dataset;
  dataset.Add({-5, 6, -7}, {0, 0, 0.25}, 1, 3);
  const DatasetSummary summary = Summarize(dataset);
  EXPECT_EQ(summary.num_points, 1u);
  EXPECT_EQ(summary.num_groups, 1);
  EXPECT_EQ(summary.max_group, 1);
  EXPECT_EQ(summary.num_orientations, 1);
  EXPECT_EQ(summary.points_per_orientation,
            (std::vector<std::size_t>{0, 0, 0, 1}));
  EXPECT_EQ(summary.scale_min, Eigen::Vector3d(-5, 6, -7));
  EXPECT_EQ(summary.scale_max, Eigen::Vector3d(-5, 6, -7));
  EXPECT_EQ(summary.deflection_min, 0.25);
  EXPECT_EQ(summary.deflection_max, 0.25);
  EXPECT_EQ(summary.deflection_mean, 0.25);
}

// Sparse, huge group ids are counted without a table the size of the id.
TEST(SummarizeTest, SparseGroupIds) {
  Dataset dataset;
  dataset.Add({0, 0, 0}, {1, 0, 0}, 2000000000, 0);
  dataset.Add({0, 0, 0}, {1, 0, 0}, 7, 0);
  dataset.Add({0, 0, 0}, {1, 0, 0}, 2000000000, 1);
  const DatasetSummary summary = Summarize(dataset);
  EXPECT_EQ(summary.num_groups, 2);
  EXPECT_EQ(summary.max_group, 2000000000);
  EXPECT_EQ(summary.num_orientations, 2);
  EXPECT_EQ(summary.points_per_orientation, (std::vector<std::size_t>{2, 1}));
}

}  // namespace
}  // namespace probecal
