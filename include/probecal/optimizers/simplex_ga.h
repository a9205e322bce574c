// The paper's hybrid Nelder-Mead / genetic minimiser (docs/method.md M7), for any
// f: R^n -> R. It knows nothing about probes.
//
// The loop, with the counters of M7 (n restarts, m mutations):
//   1. Start X0, steps L (one per variable, > 0), n_max = max_restarts,
//      m_max = max_mutations; n = m = 0.
//   2. Nelder-Mead from X0 (initial simplex X0, X0 + L_i e_i) -> X1, f1.
//   3. Nelder-Mead restarted from S (S = X1, or the genetic algorithm's
//      proposal after a mutation) with the same steps L -> X2, f2;
//      n = n + 1; if n > n_max go to 5.
//   4. If f1 >= f2, X1 = X2, f1 = f2. Then: if the restart improved f1 by
//      more than the Nelder-Mead function tolerance, go to 3 (from X1).
//      Otherwise (it held, or was worse): mutate X1 with the genetic
//      algorithm (its proposal becomes S), m = m + 1; if m <= m_max go to 3,
//      else go to 5. With use_mutation = false the run stops here instead
//      (kConvergence): a plain restarted Nelder-Mead.
//   5. Output the best point ever evaluated (never worse than X1).
// Every step also stops when max_evaluations calls of f have been made.
//
// How step 4 is read. M7 mutates when "f1 < f2", the restart being worse. A
// restart from X1 never is: X1 is vertex 0 of the restart's simplex and
// Nelder-Mead never drops its best vertex, so f2 <= f1; with f2 == f1 the
// restart returns X1 itself (Lagarias' tie rule keeps the older vertex
// first), and M7's "X1 = X2, go to 3" would repeat the same deterministic
// restart until n > n_max without ever mutating. So a restart that holds, to
// within what a Nelder-Mead run resolves (its function-spread tolerance),
// counts as a failed restart: X1 is a local minimum at the scale of L, which
// is what the genetic step is for. After a mutation f2 > f1 can happen (the
// restart from the proposal fell into a worse basin): X1 is kept and mutated
// again, as M7 says.
//
// How "mutate X1 with the genetic algorithm" is read. A real-coded GA with
// elitism around the incumbent:
//   - Population of population_size: X1 itself (value f1, not re-evaluated)
//     and population_size - 1 points X1 + mutation_scale * L (.) z, z a
//     vector of independent standard normal draws (see Seeds below).
//   - Each of `generations` generations keeps the best individual (elitism)
//     and breeds population_size - 1 children: two parents by binary
//     tournament (the lower f wins; ties to the lower index); with
//     probability crossover_rate uniform crossover (each coordinate from
//     either parent with probability 1/2), else a copy of the first parent;
//     then Gaussian mutation of every coordinate j with standard deviation
//     mutation_scale * L_j.
//   - The proposal is the best *new* individual of the whole run (every one
//     but the copy of X1), even if worse than X1: restarting from X1's own
//     basin could not leave it. The restart from the proposal (step 3)
//     descends into the basin the proposal landed in. X1 and the best-ever
//     point are kept apart, so the output never gets worse.
//   One mutation costs (population_size - 1) * (generations + 1) evaluations.
//
// Counts. M7 tests its limits after the restart (n > n_max) and after the
// mutation (m > m_max), so a run that reaches a limit has made
// max_restarts + 1 restarts or max_mutations + 1 mutations; the last one's
// evaluations still count towards the best-ever point.
//
// Infeasible points: f may return +inf or NaN (also -inf) where it is not
// defined; such a value is taken as +inf and never accepted as a best point.
// f(X0) must be finite.
//
// Seeds: the GA draws from std::mt19937_64 (fully specified by the standard)
// through this file's own transforms: uniforms (raw >> 11) * 2^-53, and
// normals as the Irwin-Hall sum of 12 uniforms minus 6 (mean 0, variance 1,
// support [-6, 6]; additions only). std::normal_distribution's algorithm is
// implementation-defined and Box-Muller needs libm's log/cos, which are not
// correctly rounded, so either would give different bits on other standard
// libraries. Nelder-Mead is deterministic. Same seed, same f, same build:
// the same result, bit for bit.
//
// Nelder-Mead is the standard method in the form of Lagarias, Reeds, Wright
// and Wright (SIAM J. Optim. 9(1), 1998): ordering, acceptance tests and tie
// rules as there, on plain arrays allocated once per call; nothing is
// allocated inside the iterations.
//
// f must not throw; it is called from one thread, in a fixed order.
#ifndef PROBECAL_OPTIMIZERS_SIMPLEX_GA_H_
#define PROBECAL_OPTIMIZERS_SIMPLEX_GA_H_

#include <cstdint>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "probecal/status.h"

namespace probecal {

struct SimplexGaOptions {
  // n_max of M7: the run stops when a restart makes the restart count exceed
  // it (so at most max_restarts + 1 restarts run). Restarts from X1 and from
  // the GA's proposals both count.
  int max_restarts = 100;
  // m_max of M7: the run stops when a mutation makes the mutation count
  // exceed it (at most max_mutations + 1 genetic steps run).
  int max_mutations = 20;
  // Total budget of calls of f, including f(X0), every Nelder-Mead run and
  // every genetic step; the run stops (kBudgetExhausted) when it is spent.
  int max_evaluations = 200000;
  // Cap on the calls of f in one Nelder-Mead run (>= n + 1, checked by
  // MinimizeSimplexGa); a capped run returns its best vertex and the loop
  // goes on.
  int max_evaluations_per_simplex = 20000;

  // A Nelder-Mead run converges when both hold:
  //   size   = max over vertices i, coordinates j of |x_ij - x_best,j| / L_j
  //          <= simplex_tolerance,
  //   spread = f_worst - f_best
  //          <= function_tolerance * |f_best| + absolute_function_tolerance.
  // (the two tests of Lagarias et al. and MATLAB's fminsearch, with the size
  // relative to the steps L so that variables of different units compare).
  // 1e-8 ~ sqrt(epsilon): near a smooth minimum the f-differences across a
  // simplex shrink as size^2, and below sqrt(epsilon) * L they are lost in
  // f's own rounding (epsilon * |f|), so the simplex would steer by noise.
  // The same spread, evaluated at f1, is the least decrease for which a
  // restart counts as an improvement in M7 step 4.
  double simplex_tolerance = 1e-8;
  // Relative spread; 1e-12 ~ 4500 epsilon, reachable above f's rounding.
  double function_tolerance = 1e-12;
  // Absolute spread, in f's units, for minima at f = 0 (exact fits) where
  // the relative test alone can only be met once the simplex collapses.
  // 1e-20: near such a minimum f ~ size^2, so the simplex is then ~1e-10
  // across, inside simplex_tolerance for steps of order 1. Choose it below
  // the smallest difference in f that matters.
  double absolute_function_tolerance = 1e-20;

  // Nelder-Mead coefficients (Lagarias et al. notation): reflection rho > 0,
  // expansion chi > max(1, rho), contraction 0 < gamma < 1, shrink
  // 0 < sigma < 1. The defaults are the standard 1, 2, 1/2, 1/2.
  double reflection = 1.0;
  double expansion = 2.0;
  double contraction = 0.5;
  double shrink = 0.5;

  // Genetic step (see the header comment). Individuals per generation, the
  // incumbent X1 included (>= 2).
  int population_size = 20;
  // Standard deviation of the Gaussian mutation, in units of the step L:
  // coordinate j moves by mutation_scale * L_j * z. The caller's L spans the
  // uncertainty of the start, so 1 samples the neighbouring basins.
  double mutation_scale = 1.0;
  // Probability that a child is a uniform crossover of its two parents
  // rather than a copy of the first, in [0, 1].
  double crossover_rate = 0.7;
  // Generations bred after the initial population (>= 0; 0 keeps only the
  // mutated copies of X1).
  int generations = 5;
  // Seed of the genetic step's std::mt19937_64.
  std::uint64_t seed = 42;
  // false: no genetic step; a restart that fails to improve ends the run
  // (plain restarted Nelder-Mead, for comparison).
  bool use_mutation = true;

  // True if the options can be used; otherwise says why in *error (if
  // non-null).
  bool IsValid(std::string* error) const;
};

enum class SimplexGaTerminationType {
  // Only with use_mutation = false: a restart from X1 did not improve it.
  kConvergence,
  // n > n_max or m > m_max (M7 steps 3 and 4).
  kLimitReached,
  // max_evaluations calls of f made.
  kBudgetExhausted,
  // Nothing was run: bad arguments (e.g. a non-finite start); see message.
  kFailure,
};
const char* SimplexGaTerminationTypeName(SimplexGaTerminationType type);

// Sentinels (value +inf, counts -1) mean "not run".
struct SimplexGaSummary {
  double initial_value = std::numeric_limits<double>::infinity();  // f(X0)
  double best_value = std::numeric_limits<double>::infinity();     // f(output)
  int evaluations = -1;                 // calls of f, all of them
  int nelder_mead_evaluations = -1;     // of which in Nelder-Mead runs
  int genetic_evaluations = -1;         // of which in genetic steps
  int restarts = -1;                    // n of M7
  int mutations = -1;                   // m of M7
  int improving_mutations = -1;         // mutations whose restart improved X1
  int nelder_mead_runs = -1;            // step 2 and every restart
  int converged_nelder_mead_runs = -1;  // runs that met the tolerances
  double seconds = -1.0;                // wall time
  SimplexGaTerminationType termination = SimplexGaTerminationType::kFailure;
  std::string message;
  // Best value ever seen after each restart (non-increasing; one entry per
  // restart, so its size is `restarts`).
  std::vector<double> best_value_per_restart;

  // A finite best value from a run that started (anything but kFailure).
  bool IsSolutionUsable() const;
  // One line: termination, best value, counts.
  std::string BriefReport() const;
  // Several lines: the counts split by phase, the message and the trace.
  std::string FullReport() const;
};

// Minimises f from x (X0) with steps step[0..n-1] (L of M7, each finite and
// > 0). On success x holds the best point ever evaluated and *summary (if
// non-null) the run's account. A run stopped by a limit or by the budget is
// still a success (Status OK; see summary->termination).
// kInvalidArgument, with nothing written to x, for: empty f, n < 1, null
// step or x, a non-finite or non-positive step, a non-finite X0 (or X0 + L),
// invalid options, max_evaluations_per_simplex < n + 1, or f(X0) not finite
// (f is then called once). The summary then says kFailure with the message.
Status MinimizeSimplexGa(const std::function<double(const double* x)>& f, int n,
                         const double* step, const SimplexGaOptions& options,
                         double* x, SimplexGaSummary* summary);

}  // namespace probecal

#endif  // PROBECAL_OPTIMIZERS_SIMPLEX_GA_H_
