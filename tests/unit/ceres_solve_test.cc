// The Ceres driver (calibration/ceres_solve.h): a solve from the start
// values fills the summary and leaves the solution in the parameters; the
// valley restarts say so and share one iteration budget.
#include "calibration/ceres_solve.h"

#include <gtest/gtest.h>

#include <string>

#include "calibration/initial_guess.h"
#include "calibration/problem.h"
#include "probecal/simulation/simulate.h"
#include "support/sim_support.h"

namespace probecal::internal {
namespace {

// The paper's experiment 3 read as positioning error (exact data), rigid:
// a solve that walks down the second-order valley (docs/physics.md P3).
struct PaperSolve {
  explicit PaperSolve(int max_iterations) {
    data = test::SimulateOrDie(truth, sim::PaperPlan(),
                               sim::PaperErrors(3, false, 2013));
    options.model = core::ModelType::kRigid;
    options.sphere_radius = truth.sphere_radius;
    options.stopping.max_iterations = max_iterations;
    EXPECT_TRUE(ComputeStartValues(data, 1, options, &start).ok());
    EXPECT_TRUE(SetParameters(options.model, start.machine_from_probe,
                              start.sphere_center, start.tip_radius,
                              start.offsets, 1, &params));
    sorted = SortByOrientation(data, 1);
    BuildProblem(options, sorted, &params, &problem);
    SolveWithCeres(options, sorted, start, &params, &problem, &summary);
  }

  // Largest error of the solution's unit axes.
  double AxisError() const {
    Eigen::Matrix3d a;
    EXPECT_EQ(core::MatrixFromParameters(options.model, params.frames[0].data(), &a),
              core::CoreStatus::kOk);
    return (a - truth.machine_from_probe).cwiseAbs().maxCoeff();
  }

  const sim::Truth truth = sim::PaperTruth();
  Dataset data;
  CalibrationOptions options;
  StartValues start;
  Parameters params;
  SortedPoints sorted;
  ceres::Problem problem;
  SolverSummary summary;
};

TEST(SolveWithCeres, FillsTheSummaryAndLeavesTheSolution) {
  const PaperSolve solve(1000);
  const SolverSummary& s = solve.summary;
  EXPECT_EQ(s.solver, SolverType::kCeres);
  EXPECT_EQ(s.termination, TerminationType::kConvergence);
  EXPECT_GT(s.iterations, 0);
  EXPECT_GE(s.evaluations, s.iterations);
  EXPECT_GT(s.initial_cost, s.final_cost);
  EXPECT_NE(s.ceres_report.find("Solver Summary"), std::string::npos);
  // The valley was jumped down and the message says how often.
  EXPECT_NE(s.message.find("valley extrapolation"), std::string::npos)
      << s.message;
  // The engine's 1e-6 on the axes (rigid: the matrix is its unit axes).
  EXPECT_LE(solve.AxisError(), 1e-6);
}

TEST(SolveWithCeres, TheRestartsShareOneIterationBudget) {
  const PaperSolve full(1000);
  ASSERT_GT(full.summary.iterations, 3);
  const PaperSolve short_of_it(3);
  EXPECT_LE(short_of_it.summary.iterations, 3);
  EXPECT_EQ(short_of_it.summary.termination, TerminationType::kNoConvergence);
}

}  // namespace
}  // namespace probecal::internal
