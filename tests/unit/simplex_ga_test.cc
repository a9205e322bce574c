#include "probecal/optimizers/simplex_ga.h"

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <new>
#include <random>
#include <string>
#include <vector>

// Counts operator new while enabled, to show that the Nelder-Mead iterations
// allocate nothing: a call's allocations do not grow with its evaluations.
#include "allocation_counter.h"

using probecal::test::g_allocations;
using probecal::test::g_count_allocations;

namespace probecal {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kPi = 3.14159265358979323846;

// --- Test functions -------------------------------------------------------

// sum_i 100 (x_{i+1} - x_i^2)^2 + (1 - x_i)^2; minimum 0 at (1, ..., 1). For
// n >= 4 it also has a local minimum near (-1, 1, ..., 1).
double Rosenbrock(const double* x, int n) {
  double f = 0.0;
  for (int i = 0; i + 1 < n; ++i) {
    const double a = x[i + 1] - x[i] * x[i];
    const double b = 1.0 - x[i];
    f += 100.0 * a * a + b * b;
  }
  return f;
}

// Smallest eigenvalue of Rosenbrock's Hessian at (1, ..., 1): there the
// residuals vanish, so H = 2 J^T J exactly.
double RosenbrockMinHessianEigenvalue(int n) {
  Eigen::MatrixXd h = Eigen::MatrixXd::Zero(n, n);
  for (int i = 0; i + 1 < n; ++i) {
    Eigen::VectorXd a = Eigen::VectorXd::Zero(n);  // grad of 10 (x' - x^2)
    a(i) = -20.0;
    a(i + 1) = 10.0;
    Eigen::VectorXd b = Eigen::VectorXd::Zero(n);  // grad of 1 - x
    b(i) = -1.0;
    h += 2.0 * (a * a.transpose() + b * b.transpose());
  }
  return Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(h).eigenvalues()(0);
}

// (x^2 + y - 11)^2 + (x + y^2 - 7)^2: four minima, all with value 0.
double Himmelblau(const double* x) {
  const double a = x[0] * x[0] + x[1] - 11.0;
  const double b = x[0] + x[1] * x[1] - 7.0;
  return a * a + b * b;
}

// 10 n + sum_i x_i^2 - 10 cos(2 pi x_i): global minimum 0 at 0, local minima
// near every integer point, the next best ~0.995.
double Rastrigin(const double* x, int n) {
  double f = 10.0 * n;
  for (int i = 0; i < n; ++i)
    f += x[i] * x[i] - 10.0 * std::cos(2 * kPi * x[i]);
  return f;
}

// --- Named tolerances -----------------------------------------------------

// Value tolerance at a minimum where f* = 0. The default stopping rule needs
// the f-spread over the final simplex below absolute_function_tolerance =
// 1e-20 and the simplex within simplex_tolerance = 1e-8 of L around the best
// vertex; the best vertex of a simplex whose values agree to 1e-20 lies in a
// basin no deeper than that spread plus its own curvature term, and the
// confirming restart (M7 step 3, with the full step L) found nothing lower.
// 1e-14 leaves six decades for the ill-conditioned Rosenbrock valley, where a
// simplex can stall along the valley floor (Hessian condition ~2.5e3 in 2-D).
constexpr double kZeroMinimumValueTol = 1e-14;

// The matching position tolerance: near a minimum with Hessian H,
// f(x) - f* >= 1/2 lambda_min |x - x*|^2, so f <= tol puts x within
// sqrt(2 tol / lambda_min) of x* (~2.2e-7 for 2-D Rosenbrock).
double PositionTolFromValueTol(double value_tol, double lambda_min) {
  return std::sqrt(2.0 * value_tol / lambda_min);
}

// Rastrigin: f < 0.5 only in the global basin. Each term x^2 + 10 (1 -
// cos 2 pi x) is >= x^2, so f < 0.5 forces |x_i| < 0.71, and then the cosine
// term < 0.5 forces |x_i| < 0.036: no other basin's floor (>= 0.995) is
// that low.
constexpr double kRastriginGlobalBasinValue = 0.5;

// Portable uniform draws for the test's own start points.
double Uniform(std::mt19937_64& engine, double lo, double hi) {
  return lo + (hi - lo) * (static_cast<double>(engine() >> 11) * 0x1.0p-53);
}

std::uint64_t Bits(double v) {
  std::uint64_t b;
  std::memcpy(&b, &v, sizeof b);
  return b;
}

// --- Convergence on smooth problems ---------------------------------------

TEST(SimplexGaTest, Rosenbrock2dReachesTheMinimum) {
  const int n = 2;
  double x[n] = {-1.2, 1.0};
  const double step[n] = {0.5, 0.5};
  SimplexGaOptions options;
  SimplexGaSummary summary;
  ASSERT_TRUE(
      MinimizeSimplexGa([](const double* p) { return Rosenbrock(p, 2); }, n,
                        step, options, x, &summary)
          .ok());
  std::printf("%s\n", summary.BriefReport().c_str());
  EXPECT_TRUE(summary.IsSolutionUsable());
  EXPECT_LE(summary.best_value, kZeroMinimumValueTol);
  const double tol = PositionTolFromValueTol(kZeroMinimumValueTol,
                                             RosenbrockMinHessianEigenvalue(n));
  for (int i = 0; i < n; ++i) EXPECT_NEAR(x[i], 1.0, tol) << i;
}

TEST(SimplexGaTest, Rosenbrock5dReachesTheGlobalMinimum) {
  // From (-1.2, 1, ..., 1) a single Nelder-Mead run can settle in the local
  // minimum near (-1, 1, 1, 1, 1) (value ~3.93).
  const int n = 5;
  double x[n] = {-1.2, 1.0, 1.0, 1.0, 1.0};
  const double step[n] = {0.5, 0.5, 0.5, 0.5, 0.5};
  SimplexGaOptions options;
  SimplexGaSummary summary;
  ASSERT_TRUE(
      MinimizeSimplexGa([](const double* p) { return Rosenbrock(p, 5); }, n,
                        step, options, x, &summary)
          .ok());
  std::printf("%s\n", summary.BriefReport().c_str());
  EXPECT_TRUE(summary.IsSolutionUsable());
  EXPECT_LE(summary.best_value, kZeroMinimumValueTol);
  const double tol = PositionTolFromValueTol(kZeroMinimumValueTol,
                                             RosenbrockMinHessianEigenvalue(n));
  for (int i = 0; i < n; ++i) EXPECT_NEAR(x[i], 1.0, tol) << i;

  // Plain restarted Nelder-Mead from the same start stays in the local
  // minimum: the genetic step is what left it.
  double y[n] = {-1.2, 1.0, 1.0, 1.0, 1.0};
  options.use_mutation = false;
  ASSERT_TRUE(
      MinimizeSimplexGa([](const double* p) { return Rosenbrock(p, 5); }, n,
                        step, options, y, &summary)
          .ok());
  std::printf("plain: %s\n", summary.BriefReport().c_str());
  EXPECT_EQ(summary.termination, SimplexGaTerminationType::kConvergence);
  EXPECT_GT(summary.best_value, 3.9);
}

TEST(SimplexGaTest, HimmelblauReachesOneOfItsFourMinima) {
  // The minima (Himmelblau 1972; the last three to 6 digits, which is all the
  // position test below needs).
  const double minima[4][2] = {{3.0, 2.0},
                               {-2.805118, 3.131312},
                               {-3.779310, -3.283186},
                               {3.584428, -1.848126}};
  // The tabulated minima carry <= 5e-7 of rounding; a value <= 1e-14 puts x
  // within sqrt(2e-14 / lambda_min) ~ 3e-8 of a minimum (the Hessians there
  // have lambda_min > 25), so 1e-5 is loose yet tells the four apart.
  constexpr double kHimmelblauPositionTol = 1e-5;
  std::mt19937_64 engine(7);
  for (int trial = 0; trial < 10; ++trial) {
    double x[2] = {Uniform(engine, -5, 5), Uniform(engine, -5, 5)};
    const double step[2] = {1.0, 1.0};
    SimplexGaOptions options;
    options.seed = trial;
    SimplexGaSummary summary;
    ASSERT_TRUE(
        MinimizeSimplexGa(Himmelblau, 2, step, options, x, &summary).ok());
    EXPECT_LE(summary.best_value, kZeroMinimumValueTol) << trial;
    int found = -1;
    for (int k = 0; k < 4; ++k) {
      if (std::abs(x[0] - minima[k][0]) < kHimmelblauPositionTol &&
          std::abs(x[1] - minima[k][1]) < kHimmelblauPositionTol) {
        found = k;
      }
    }
    EXPECT_GE(found, 0) << "trial " << trial << " ended at (" << x[0] << ", "
                        << x[1] << ")";
  }
}

TEST(SimplexGaTest, OneDimension) {
  double x[1] = {10.0};
  const double step[1] = {1.0};
  SimplexGaOptions options;
  SimplexGaSummary summary;
  ASSERT_TRUE(
      MinimizeSimplexGa([](const double* p) { return (p[0] - 3) * (p[0] - 3); },
                        1, step, options, x, &summary)
          .ok());
  // f = (x - 3)^2: lambda_min = 2.
  EXPECT_NEAR(x[0], 3.0, PositionTolFromValueTol(kZeroMinimumValueTol, 2.0));
}

// --- The genetic step against plain restarted Nelder-Mead -----------------

struct Comparison {
  int global_with = 0;     // runs ending in the global basin, with mutation
  int global_without = 0;  // ... plain restarted Nelder-Mead
  double mean_with = 0.0;  // mean best value
  double mean_without = 0.0;
  double mean_evaluations_with = 0.0;
  double mean_evaluations_without = 0.0;
};

// Both versions from the same `starts` start points (uniform in Rastrigin's
// usual box [-5.12, 5.12]^n), steps L = `step` in every coordinate, the same
// budget, limits on restarts and mutations out of reach.
Comparison CompareOnRastrigin(int n, double step_size, int starts, int budget) {
  std::mt19937_64 engine(20240611);
  Comparison c;
  for (int s = 0; s < starts; ++s) {
    std::vector<double> x0(n);
    for (double& v : x0) v = Uniform(engine, -5.12, 5.12);
    const std::vector<double> step(n, step_size);
    for (bool mutation : {true, false}) {
      SimplexGaOptions options;
      options.max_evaluations = budget;
      options.max_restarts = 1000000;
      options.max_mutations = 1000000;
      options.use_mutation = mutation;
      options.seed = 1000 + s;
      std::vector<double> x = x0;
      SimplexGaSummary summary;
      EXPECT_TRUE(
          MinimizeSimplexGa([n](const double* p) { return Rastrigin(p, n); }, n,
                            step.data(), options, x.data(), &summary)
              .ok());
      EXPECT_LE(summary.evaluations, budget);
      const bool global = summary.best_value < kRastriginGlobalBasinValue;
      (mutation ? c.global_with : c.global_without) += global ? 1 : 0;
      (mutation ? c.mean_with : c.mean_without) += summary.best_value / starts;
      (mutation ? c.mean_evaluations_with : c.mean_evaluations_without) +=
          static_cast<double>(summary.evaluations) / starts;
    }
  }
  std::printf(
      "Rastrigin %d-D, L = %g, %d starts, budget %d: global minimum reached "
      "%d (mutation) vs %d (plain); mean best %.4g vs %.4g; mean evaluations "
      "used %.0f vs %.0f\n",
      n, step_size, starts, budget, c.global_with, c.global_without,
      c.mean_with, c.mean_without, c.mean_evaluations_with,
      c.mean_evaluations_without);
  return c;
}

// Measured with this seed set (gcc 12, x86-64): 2-D, L = 0.5, budget 5000:
// 49 vs 0 runs in the global basin, mean best 0.0199 vs 16.6; 4-D, L = 1,
// budget 20000: 48 vs 8, mean best 0.0398 vs 15.8. Plain restarted
// Nelder-Mead stops at its first fixed point (a restart that does not
// improve), after ~240 and ~1700 evaluations: it cannot use the rest of the
// budget, since a restart from the same point repeats itself. The asserted
// margins are ~3/4 of the measured ones, so that a different rounding (FMA
// contraction, another compiler) that moves a few runs does not fail the
// test while any loss of the genetic step's effect does. (With L = 1 in 2-D
// the restarts alone reach the global minimum from all 50 starts: one period
// per step is enough for Nelder-Mead's expansions there.)
TEST(SimplexGaTest, MutationBeatsPlainRestartsOnRastrigin2d) {
  const Comparison c = CompareOnRastrigin(2, 0.5, 50, 5000);
  EXPECT_GE(c.global_with, c.global_without + 35);
  EXPECT_LT(c.mean_with, 0.1 * c.mean_without);
}

TEST(SimplexGaTest, MutationBeatsPlainRestartsOnRastrigin4d) {
  const Comparison c = CompareOnRastrigin(4, 1.0, 50, 20000);
  EXPECT_GE(c.global_with, c.global_without + 30);
  EXPECT_LT(c.mean_with, 0.1 * c.mean_without);
}

// --- Determinism ----------------------------------------------------------

struct Outcome {
  std::vector<double> x;
  SimplexGaSummary summary;
};

Outcome RunRastrigin4d(std::uint64_t seed) {
  Outcome out;
  out.x = {3.3, -2.1, 4.7, 0.6};
  const double step[4] = {1.0, 1.0, 1.0, 1.0};
  SimplexGaOptions options;
  options.max_evaluations = 8000;
  options.seed = seed;
  EXPECT_TRUE(MinimizeSimplexGa([](const double* p) { return Rastrigin(p, 4); },
                                4, step, options, out.x.data(), &out.summary)
                  .ok());
  return out;
}

bool SameBits(const Outcome& a, const Outcome& b) {
  if (a.summary.evaluations != b.summary.evaluations ||
      a.summary.restarts != b.summary.restarts ||
      a.summary.mutations != b.summary.mutations ||
      Bits(a.summary.best_value) != Bits(b.summary.best_value) ||
      a.summary.best_value_per_restart.size() !=
          b.summary.best_value_per_restart.size()) {
    return false;
  }
  for (std::size_t i = 0; i < a.x.size(); ++i) {
    if (Bits(a.x[i]) != Bits(b.x[i])) return false;
  }
  for (std::size_t i = 0; i < a.summary.best_value_per_restart.size(); ++i) {
    if (Bits(a.summary.best_value_per_restart[i]) !=
        Bits(b.summary.best_value_per_restart[i])) {
      return false;
    }
  }
  return true;
}

TEST(SimplexGaTest, SameSeedSameBits) {
  for (std::uint64_t seed : {0ull, 1ull, 42ull, 0xFFFFFFFFFFFFFFFFull}) {
    const Outcome a = RunRastrigin4d(seed);
    const Outcome b = RunRastrigin4d(seed);
    EXPECT_TRUE(SameBits(a, b)) << "seed " << seed;
  }
}

TEST(SimplexGaTest, TheSeedIsUsed) {
  // Different seeds may agree (they can reach the same minimum by the same
  // restarts); over five seeds at least one run must differ, or the seed
  // would not reach the genetic step.
  const Outcome reference = RunRastrigin4d(0);
  int different = 0;
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    different += SameBits(reference, RunRastrigin4d(seed)) ? 0 : 1;
  }
  EXPECT_GE(different, 1);
}

// --- The summary ----------------------------------------------------------

TEST(SimplexGaTest, SummaryIsConsistent) {
  for (bool mutation : {true, false}) {
    for (int budget : {300, 3000, 30000}) {
      int calls = 0;
      auto f = [&calls](const double* p) {
        ++calls;
        return Rastrigin(p, 3);
      };
      double x[3] = {2.2, -3.4, 1.3};
      const double x0[3] = {2.2, -3.4, 1.3};
      const double step[3] = {1.0, 1.0, 1.0};
      SimplexGaOptions options;
      options.max_evaluations = budget;
      options.max_restarts = 30;
      options.max_mutations = 10;
      options.use_mutation = mutation;
      SimplexGaSummary s;
      ASSERT_TRUE(MinimizeSimplexGa(f, 3, step, options, x, &s).ok());
      SCOPED_TRACE(s.FullReport());
      EXPECT_TRUE(s.IsSolutionUsable());
      EXPECT_EQ(s.evaluations, calls);
      EXPECT_EQ(s.evaluations,
                1 + s.nelder_mead_evaluations + s.genetic_evaluations);
      EXPECT_LE(s.evaluations, budget);
      EXPECT_EQ(s.best_value_per_restart.size(),
                static_cast<std::size_t>(s.restarts));
      EXPECT_LE(s.restarts, options.max_restarts + 1);
      EXPECT_LE(s.mutations, options.max_mutations + 1);
      EXPECT_LE(s.improving_mutations, s.mutations);
      EXPECT_EQ(s.nelder_mead_runs, s.restarts + 1);
      EXPECT_LE(s.converged_nelder_mead_runs, s.nelder_mead_runs);
      EXPECT_EQ(Bits(s.initial_value), Bits(Rastrigin(x0, 3)));
      EXPECT_LE(s.best_value, s.initial_value);
      for (std::size_t i = 1; i < s.best_value_per_restart.size(); ++i) {
        EXPECT_LE(s.best_value_per_restart[i], s.best_value_per_restart[i - 1]);
      }
      if (!s.best_value_per_restart.empty()) {
        EXPECT_LE(s.best_value, s.best_value_per_restart.back());
      }
      // The output is the point whose value is reported.
      EXPECT_EQ(Bits(Rastrigin(x, 3)), Bits(s.best_value));
      if (!mutation) {
        EXPECT_EQ(s.mutations, 0);
        EXPECT_EQ(s.genetic_evaluations, 0);
      }
      if (s.termination == SimplexGaTerminationType::kBudgetExhausted) {
        EXPECT_EQ(s.evaluations, budget);
      }
      EXPECT_NE(
          s.BriefReport().find(SimplexGaTerminationTypeName(s.termination)),
          std::string::npos);
      EXPECT_NE(s.FullReport().find(s.message), std::string::npos);
    }
  }
}

TEST(SimplexGaTest, RestartLimitFollowsM7) {
  // M7 step 3 counts the restart, then stops when n > n_max.
  double x[2] = {3.3, -2.1};
  const double step[2] = {1.0, 1.0};
  SimplexGaOptions options;
  options.max_restarts = 3;
  options.max_mutations = 1000;
  SimplexGaSummary s;
  ASSERT_TRUE(MinimizeSimplexGa([](const double* p) { return Rastrigin(p, 2); },
                                2, step, options, x, &s)
                  .ok());
  EXPECT_EQ(s.termination, SimplexGaTerminationType::kLimitReached);
  EXPECT_EQ(s.restarts, 4);
  EXPECT_EQ(s.best_value_per_restart.size(), 4u);
}

TEST(SimplexGaTest, MutationLimitFollowsM7) {
  // M7 step 4 counts the mutation, then stops when m > m_max.
  double x[2] = {3.3, -2.1};
  const double step[2] = {1.0, 1.0};
  SimplexGaOptions options;
  options.max_restarts = 1000;
  options.max_mutations = 2;
  SimplexGaSummary s;
  ASSERT_TRUE(MinimizeSimplexGa([](const double* p) { return Rastrigin(p, 2); },
                                2, step, options, x, &s)
                  .ok());
  EXPECT_EQ(s.termination, SimplexGaTerminationType::kLimitReached);
  EXPECT_EQ(s.mutations, 3);
  // Each mutation is one GA run of (population - 1) * (generations + 1).
  EXPECT_EQ(s.genetic_evaluations,
            3 * (options.population_size - 1) * (options.generations + 1));
}

TEST(SimplexGaTest, BudgetIsExact) {
  for (int budget : {1, 2, 5, 137, 1001}) {
    int calls = 0;
    auto f = [&calls](const double* p) {
      ++calls;
      return Rosenbrock(p, 4);
    };
    double x[4] = {-1.2, 1.0, -1.2, 1.0};
    const double step[4] = {0.5, 0.5, 0.5, 0.5};
    SimplexGaOptions options;
    options.max_evaluations = budget;
    SimplexGaSummary s;
    ASSERT_TRUE(MinimizeSimplexGa(f, 4, step, options, x, &s).ok());
    EXPECT_EQ(s.termination, SimplexGaTerminationType::kBudgetExhausted);
    EXPECT_EQ(s.evaluations, budget);
    EXPECT_EQ(calls, budget);
    EXPECT_TRUE(s.IsSolutionUsable());
    EXPECT_EQ(Bits(Rosenbrock(x, 4)), Bits(s.best_value));
  }
}

TEST(SimplexGaTest, PerSimplexCapStopsEachRun) {
  double x[2] = {-1.2, 1.0};
  const double step[2] = {0.5, 0.5};
  SimplexGaOptions options;
  options.max_evaluations_per_simplex = 3;  // n + 1: one reflection per run
  options.max_restarts = 5;
  SimplexGaSummary s;
  ASSERT_TRUE(
      MinimizeSimplexGa([](const double* p) { return Rosenbrock(p, 2); }, 2,
                        step, options, x, &s)
          .ok());
  EXPECT_EQ(s.converged_nelder_mead_runs, 0);
  EXPECT_LE(s.nelder_mead_evaluations, 3 * s.nelder_mead_runs);
  EXPECT_TRUE(s.IsSolutionUsable());
}

TEST(SimplexGaTest, PlainRestartsConvergeOnAConvexQuadratic) {
  double x[3] = {5.0, -4.0, 2.0};
  const double step[3] = {1.0, 1.0, 1.0};
  SimplexGaOptions options;
  options.use_mutation = false;
  SimplexGaSummary s;
  ASSERT_TRUE(MinimizeSimplexGa(
                  [](const double* p) {
                    return p[0] * p[0] + 2 * p[1] * p[1] + 3 * p[2] * p[2];
                  },
                  3, step, options, x, &s)
                  .ok());
  EXPECT_EQ(s.termination, SimplexGaTerminationType::kConvergence);
  EXPECT_EQ(s.mutations, 0);
  EXPECT_LE(s.best_value, kZeroMinimumValueTol);
  // lambda_min of the Hessian diag(2, 4, 6) is 2.
  const double tol = PositionTolFromValueTol(kZeroMinimumValueTol, 2.0);
  for (double v : x) EXPECT_NEAR(v, 0.0, tol);
}

TEST(SimplexGaTest, NelderMeadIterationsDoNotAllocate) {
  // Two runs of very different length allocate the same: the storage is
  // made once per call, nothing per iteration.
  auto allocations = [](double simplex_tolerance, int* evaluations) {
    const std::function<double(const double*)> f = [](const double* p) {
      return Rosenbrock(p, 2);
    };
    double x[2] = {-1.2, 1.0};
    const double step[2] = {0.5, 0.5};
    SimplexGaOptions options;
    options.use_mutation = false;
    options.max_restarts = 0;
    options.simplex_tolerance = simplex_tolerance;
    options.absolute_function_tolerance = 1e-3 * simplex_tolerance;
    SimplexGaSummary s;
    s.message.reserve(256);
    s.best_value_per_restart.reserve(4);
    g_allocations = 0;
    g_count_allocations = true;
    const Status status = MinimizeSimplexGa(f, 2, step, options, x, &s);
    g_count_allocations = false;
    EXPECT_TRUE(status.ok());
    *evaluations = s.evaluations;
    return g_allocations;
  };
  int short_run = 0, long_run = 0;
  const std::size_t a = allocations(1e-2, &short_run);
  const std::size_t b = allocations(1e-9, &long_run);
  EXPECT_GT(long_run, 2 * short_run);
  EXPECT_EQ(a, b);
  EXPECT_LE(b, 32u);
}

// --- Infeasible points ----------------------------------------------------

TEST(SimplexGaTest, InfeasibleRegionsAreNeverAccepted) {
  // (x - 2)^2 + (y - 1)^2 on the feasible set x <= 1.5, y >= 0, y <= 3; NaN
  // beyond x = 1.5, +inf below y = 0, -inf above y = 3 (also infeasible).
  // The constrained minimum is (1.5, 1), value 0.25.
  int nan_calls = 0, inf_calls = 0, minus_inf_calls = 0;
  auto f = [&](const double* p) {
    if (p[0] > 1.5) {
      ++nan_calls;
      return kNaN;
    }
    if (p[1] < 0.0) {
      ++inf_calls;
      return kInf;
    }
    if (p[1] > 3.0) {
      ++minus_inf_calls;
      return -kInf;
    }
    return (p[0] - 2) * (p[0] - 2) + (p[1] - 1) * (p[1] - 1);
  };
  for (bool mutation : {true, false}) {
    double x[2] = {-2.0, 0.5};
    const double step[2] = {1.0, 1.0};
    SimplexGaOptions options;
    options.use_mutation = mutation;
    SimplexGaSummary s;
    ASSERT_TRUE(MinimizeSimplexGa(f, 2, step, options, x, &s).ok());
    SCOPED_TRACE(s.FullReport());
    EXPECT_TRUE(s.IsSolutionUsable());
    EXPECT_TRUE(x[0] <= 1.5 && x[1] >= 0.0 && x[1] <= 3.0);
    EXPECT_GE(s.best_value, 0.25);
    // A simplex against a wall contracts towards it geometrically; 1e-6 in
    // f is ~2e-6 in x from the wall here (df/dx = 1 at the minimum).
    constexpr double kWallValueTol = 1e-6;
    EXPECT_LE(s.best_value, 0.25 + kWallValueTol);
    EXPECT_NEAR(x[1], 1.0, 1e-3);
  }
  // Every kind of infeasible value was met (else the test proves nothing).
  EXPECT_GT(nan_calls, 0);
  EXPECT_GT(inf_calls, 0);
  EXPECT_GT(minus_inf_calls, 0);
}

TEST(SimplexGaTest, AllInfeasibleNeighbourhoodKeepsTheStart) {
  // Feasible only within 1e-3 of X0; every simplex vertex and nearly every
  // GA individual is infeasible. The output must be a feasible point.
  auto f = [](const double* p) {
    const double r2 = p[0] * p[0] + p[1] * p[1];
    return r2 < 1e-6 ? r2 : kNaN;
  };
  double x[2] = {0.0005, 0.0};
  const double step[2] = {1.0, 1.0};
  SimplexGaOptions options;
  options.max_evaluations = 5000;
  SimplexGaSummary s;
  ASSERT_TRUE(MinimizeSimplexGa(f, 2, step, options, x, &s).ok());
  EXPECT_TRUE(std::isfinite(s.best_value));
  EXPECT_LE(s.best_value, 0.0005 * 0.0005);
  EXPECT_EQ(Bits(f(x)), Bits(s.best_value));
}

// --- Invalid input --------------------------------------------------------

TEST(SimplexGaTest, OptionsValidation) {
  std::string error;
  EXPECT_TRUE(SimplexGaOptions().IsValid(&error)) << error;
  EXPECT_TRUE(SimplexGaOptions().IsValid(nullptr));
  using Mutator = void (*)(SimplexGaOptions*);
  const Mutator bad[] = {
      [](SimplexGaOptions* o) { o->max_restarts = -1; },
      [](SimplexGaOptions* o) { o->max_mutations = -1; },
      [](SimplexGaOptions* o) { o->max_evaluations = 0; },
      [](SimplexGaOptions* o) { o->max_evaluations_per_simplex = 1; },
      [](SimplexGaOptions* o) { o->simplex_tolerance = -1e-9; },
      [](SimplexGaOptions* o) { o->simplex_tolerance = kNaN; },
      [](SimplexGaOptions* o) { o->function_tolerance = -1.0; },
      [](SimplexGaOptions* o) { o->absolute_function_tolerance = kInf; },
      [](SimplexGaOptions* o) { o->reflection = 0.0; },
      [](SimplexGaOptions* o) { o->expansion = 1.0; },
      [](SimplexGaOptions* o) {
        o->reflection = 3.0;
        o->expansion = 2.0;
      },
      [](SimplexGaOptions* o) { o->contraction = 0.0; },
      [](SimplexGaOptions* o) { o->contraction = 1.0; },
      [](SimplexGaOptions* o) { o->shrink = 1.0; },
      [](SimplexGaOptions* o) { o->shrink = kNaN; },
      [](SimplexGaOptions* o) { o->population_size = 1; },
      [](SimplexGaOptions* o) { o->mutation_scale = 0.0; },
      [](SimplexGaOptions* o) { o->mutation_scale = kInf; },
      [](SimplexGaOptions* o) { o->crossover_rate = 1.5; },
      [](SimplexGaOptions* o) { o->crossover_rate = kNaN; },
      [](SimplexGaOptions* o) { o->generations = -1; },
  };
  for (std::size_t i = 0; i < sizeof bad / sizeof bad[0]; ++i) {
    SimplexGaOptions o;
    bad[i](&o);
    error.clear();
    EXPECT_FALSE(o.IsValid(&error)) << "case " << i;
    EXPECT_FALSE(error.empty()) << "case " << i;
    EXPECT_FALSE(o.IsValid(nullptr)) << "case " << i;
  }
}

TEST(SimplexGaTest, InvalidArgumentsAreRejectedAndXIsUntouched) {
  int calls = 0;
  const std::function<double(const double*)> quadratic =
      [&calls](const double* p) {
        ++calls;
        return p[0] * p[0] + p[1] * p[1];
      };
  struct Case {
    const char* name;
    std::function<double(const double*)> f;
    int n;
    double step[2];
    double x[2];
    SimplexGaOptions options;
    bool null_step = false;
    bool null_x = false;
    int expected_calls = 0;
  };
  std::vector<Case> cases;
  auto add = [&](const char* name) -> Case& {
    cases.push_back(Case{name, quadratic, 2, {1.0, 1.0}, {1.0, 2.0}, {}});
    return cases.back();
  };
  add("empty f").f = nullptr;
  add("n = 0").n = 0;
  add("n < 0").n = -3;
  add("null step").null_step = true;
  add("null x").null_x = true;
  add("zero step").step[1] = 0.0;
  add("negative step").step[0] = -1.0;
  add("NaN step").step[0] = kNaN;
  add("infinite step").step[1] = kInf;
  add("NaN start").x[0] = kNaN;
  add("infinite start").x[1] = -kInf;
  {
    Case& c = add("start + step overflows");
    c.x[0] = std::numeric_limits<double>::max();
    c.step[0] = std::numeric_limits<double>::max();
  }
  add("invalid options").options.population_size = 0;
  add("per-simplex cap below n + 1").options.max_evaluations_per_simplex = 2;
  {
    Case& c = add("f(X0) NaN");
    c.f = [&calls](const double*) {
      ++calls;
      return kNaN;
    };
    c.expected_calls = 1;
  }
  {
    Case& c = add("f(X0) +inf");
    c.f = [&calls](const double*) {
      ++calls;
      return kInf;
    };
    c.expected_calls = 1;
  }
  {
    Case& c = add("f(X0) -inf");
    c.f = [&calls](const double*) {
      ++calls;
      return -kInf;
    };
    c.expected_calls = 1;
  }
  for (Case& c : cases) {
    SCOPED_TRACE(c.name);
    calls = 0;
    double x[2] = {c.x[0], c.x[1]};
    SimplexGaSummary s;
    const Status status =
        MinimizeSimplexGa(c.f, c.n, c.null_step ? nullptr : c.step, c.options,
                          c.null_x ? nullptr : x, &s);
    EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
    EXPECT_FALSE(status.message().empty());
    EXPECT_EQ(Bits(x[0]), Bits(c.x[0]));
    EXPECT_EQ(Bits(x[1]), Bits(c.x[1]));
    EXPECT_EQ(calls, c.expected_calls);
    EXPECT_EQ(s.termination, SimplexGaTerminationType::kFailure);
    EXPECT_EQ(s.message, status.message());
    EXPECT_FALSE(s.IsSolutionUsable());
    EXPECT_TRUE(s.best_value_per_restart.empty());
    // And without a summary.
    EXPECT_EQ(MinimizeSimplexGa(c.f, c.n, c.null_step ? nullptr : c.step,
                                c.options, c.null_x ? nullptr : x, nullptr)
                  .code(),
              StatusCode::kInvalidArgument);
  }
}

TEST(SimplexGaTest, SummaryIsOptional) {
  double x[2] = {3.0, -1.0};
  const double step[2] = {1.0, 1.0};
  ASSERT_TRUE(
      MinimizeSimplexGa(Himmelblau, 2, step, SimplexGaOptions(), x, nullptr)
          .ok());
  EXPECT_LE(Himmelblau(x), kZeroMinimumValueTol);
}

}  // namespace
}  // namespace probecal
