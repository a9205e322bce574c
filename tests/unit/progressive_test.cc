// The progressive-subset driver (docs/method.md M6): stage membership for both
// orders and any group sizes, and that every driver/solver pair reaches the
// full-data optimum.
#include "calibration/progressive.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <set>

#include "probecal/simulation/simulate.h"

namespace probecal::internal {
namespace {

// Groups of sizes `sizes`, points interleaved so dataset order != group order.
Dataset GroupedDataset(const std::vector<int>& sizes) {
  Dataset data;
  std::vector<int> left = sizes;
  bool any = true;
  while (any) {
    any = false;
    for (std::size_t g = 0; g < left.size(); ++g) {
      if (left[g] == 0) continue;
      --left[g];
      any = true;
      data.Add(Eigen::Vector3d(g, left[g], 0), Eigen::Vector3d(0.05, 0, 0),
               static_cast<int>(g), 0);
    }
  }
  return data;
}

// Position of each point within its group, in dataset order.
std::vector<int> PositionInGroup(const Dataset& data) {
  std::vector<int> pos(data.size());
  std::vector<int> seen(64, 0);
  for (std::size_t i = 0; i < data.size(); ++i) pos[i] = seen[data.group[i]]++;
  return pos;
}

TEST(ProgressiveStages, PaperOrderTakesTheFirstPointsOfEachGroup) {
  const Dataset data = GroupedDataset({16, 16, 16});
  const auto stages = ProgressiveStages(data, ProgressiveOrder::kPaper);
  ASSERT_EQ(stages.size(), 4u);  // 2, 4, 8 per group, then all 16.
  const std::vector<int> pos = PositionInGroup(data);
  for (std::size_t j = 0; j + 1 < stages.size(); ++j) {
    const int per_group = 2 << j;
    EXPECT_EQ(stages[j].size(), 3u * per_group);
    for (std::size_t i : stages[j]) EXPECT_LT(pos[i], per_group);
  }
  EXPECT_EQ(stages.back().size(), data.size());
}

TEST(ProgressiveStages, SpreadOrderCoversEachGroupEvenly) {
  const Dataset data = GroupedDataset({16});
  const auto stages = ProgressiveStages(data, ProgressiveOrder::kSpread);
  ASSERT_EQ(stages.size(), 4u);
  const std::vector<int> pos = PositionInGroup(data);
  // Stage 1: positions 0 and 8; stage 2: 0, 4, 8, 12 (bit-reversed order).
  std::set<int> s1, s2;
  for (std::size_t i : stages[0]) s1.insert(pos[i]);
  for (std::size_t i : stages[1]) s2.insert(pos[i]);
  EXPECT_EQ(s1, (std::set<int>{0, 8}));
  EXPECT_EQ(s2, (std::set<int>{0, 4, 8, 12}));
}

TEST(ProgressiveStages, UnequalNonPowerOfTwoGroupsNestAndEndWithAll) {
  for (ProgressiveOrder order :
       {ProgressiveOrder::kPaper, ProgressiveOrder::kSpread}) {
    const Dataset data = GroupedDataset({3, 11, 40, 1});
    const auto stages = ProgressiveStages(data, order);
    ASSERT_EQ(stages.size(), 6u);  // 2, 4, 8, 16, 32 per group, then all.
    for (std::size_t j = 0; j < stages.size(); ++j) {
      std::vector<int> per_group(4, 0);
      for (std::size_t i : stages[j]) ++per_group[data.group[i]];
      if (j + 1 < stages.size()) {
        const int want = 2 << j;
        EXPECT_EQ(per_group[0], std::min(want, 3));
        EXPECT_EQ(per_group[1], std::min(want, 11));
        EXPECT_EQ(per_group[2], std::min(want, 40));
        EXPECT_EQ(per_group[3], 1);
        // Each stage contains the previous one.
        if (j > 0) {
          EXPECT_TRUE(std::includes(stages[j].begin(), stages[j].end(),
                                    stages[j - 1].begin(),
                                    stages[j - 1].end()));
        }
      }
      // No point twice, indices in range.
      std::set<std::size_t> unique(stages[j].begin(), stages[j].end());
      EXPECT_EQ(unique.size(), stages[j].size());
    }
    EXPECT_EQ(stages.back().size(), data.size());
  }
}

TEST(ProgressiveStages, SingleGroupAndTinyGroup) {
  const Dataset one = GroupedDataset({100});
  EXPECT_EQ(ProgressiveStages(one, ProgressiveOrder::kSpread).size(), 7u);
  const Dataset tiny = GroupedDataset({2});
  EXPECT_EQ(ProgressiveStages(tiny, ProgressiveOrder::kPaper).size(), 1u);
}

// Every solver and order reaches the full-data optimum on exact data.
// Tolerance: rounding-level residuals (2e-13 mm) times the plan's condition
// number (~100) over the deflection (0.05 mm) is ~4e-10 for a matrix entry;
// the hybrid compares costs only, whose quartic floor near the optimum (see
// simplex_ga_solver.h) leaves 1e-7 on well-determined entries. 1e-6 both.
constexpr double kSameOptimumTol = 1e-6;

TEST(CalibrateProgressive, AllDriversAndSolversAgree) {
  sim::Truth truth = sim::PaperTruth();
  truth.sphere_center = Eigen::Vector3d(30, 40, -60);
  sim::ScanPlan plan = sim::ObservablePlan();
  plan.points_per_circle = 40;
  plan.latitude_elevations_deg = {30.0};
  sim::ErrorModel errors;
  errors.path_sigma_mm = 0.002;
  Dataset data;
  ASSERT_TRUE(sim::Simulate(truth, plan, errors, &data).ok());
  for (SolverType solver : {SolverType::kCeres, SolverType::kSimplexGa}) {
    for (ProgressiveOrder order :
         {ProgressiveOrder::kNone, ProgressiveOrder::kPaper,
          ProgressiveOrder::kSpread}) {
      CalibrationOptions options;
      options.model = core::ModelType::kRigid;
      options.sphere_radius = truth.sphere_radius;
      options.solver = solver;
      options.progressive = order;
      CalibrationResult result;
      const Status status = Calibrate(data, options, &result);
      SCOPED_TRACE(std::string(SolverTypeName(solver)) + " / " +
                   ProgressiveOrderName(order));
      ASSERT_TRUE(status.ok()) << status.message();
      EXPECT_LE((result.parameters.frame().machine_from_probe -
                 truth.machine_from_probe)
                    .cwiseAbs()
                    .maxCoeff(),
                kSameOptimumTol);
      EXPECT_NEAR(result.parameters.frame().tip_radius, truth.tip_radius,
                  kSameOptimumTol);
      EXPECT_EQ(result.summary.solver, solver);
      if (order == ProgressiveOrder::kNone) {
        EXPECT_TRUE(result.summary.stages.empty());
      } else {
        ASSERT_GE(result.summary.stages.size(), 2u);
        EXPECT_EQ(result.summary.stages.back().points, data.size());
        EXPECT_EQ(result.summary.progressive, order);
        for (std::size_t j = 1; j < result.summary.stages.size(); ++j) {
          EXPECT_GT(result.summary.stages[j].points,
                    result.summary.stages[j - 1].points);
        }
      }
    }
  }
}

}  // namespace
}  // namespace probecal::internal
