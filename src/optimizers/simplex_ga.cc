// The hybrid Nelder-Mead / genetic minimiser of docs/method.md M7 (see
// simplex_ga.h for the loop, the reading of its steps and the seeds).
#include "probecal/optimizers/simplex_ga.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <limits>
#include <random>
#include <string>
#include <vector>

namespace probecal {
namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();

void Append(std::string* out, const char* fmt, ...) {
  char buffer[512];
  va_list args;
  va_start(args, fmt);
  std::vsnprintf(buffer, sizeof buffer, fmt, args);
  va_end(args);
  *out += buffer;
}

std::string Format(const char* fmt, ...) {
  char buffer[512];
  va_list args;
  va_start(args, fmt);
  std::vsnprintf(buffer, sizeof buffer, fmt, args);
  va_end(args);
  return buffer;
}

// The genetic step's random numbers, from std::mt19937_64's raw output
// through transforms of our own, so that every standard library gives the
// same bits (simplex_ga.h, "Seeds").
class Random {
 public:
  explicit Random(std::uint64_t seed) : engine_(seed) {}

  // Uniform on [0, 1): the top 53 bits of a raw draw, times 2^-53 (exact).
  double Uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }

  // Irwin-Hall: the sum of 12 uniforms less 6 has mean 0 and variance 1
  // (each uniform has variance 1/12), a bell on [-6, 6] within 0.01 of the
  // normal CDF; ample for a mutation, and additions only.
  double Normal() {
    double sum = 0.0;
    for (int k = 0; k < 12; ++k) sum += Uniform();
    return sum - 6.0;
  }

  // Uniform on {0, ..., count - 1}.
  int Index(int count) {
    const int i = static_cast<int>(Uniform() * count);
    return i < count ? i : count - 1;
  }

 private:
  std::mt19937_64 engine_;
};

// Every call of f goes through here: counts it, enforces the total budget,
// maps non-finite values to +inf and keeps the best point ever seen.
class Evaluator {
 public:
  Evaluator(const std::function<double(const double*)>& f, int n, int budget,
            double* best_x)
      : f_(f), n_(n), budget_(budget), best_x_(best_x) {}

  // False, without calling f, once the budget is spent.
  bool Evaluate(const double* x, double* value) {
    if (count_ >= budget_) return false;
    double v = f_(x);
    ++count_;
    if (!std::isfinite(v)) v = kInfinity;
    if (v < best_value_) {
      best_value_ = v;
      std::copy(x, x + n_, best_x_);
    }
    *value = v;
    return true;
  }

  bool exhausted() const { return count_ >= budget_; }
  int count() const { return count_; }
  double best_value() const { return best_value_; }

 private:
  const std::function<double(const double*)>& f_;
  const int n_;
  const int budget_;
  double* const best_x_;
  int count_ = 0;
  double best_value_ = kInfinity;
};

// The least decrease of f1 that counts as an improvement, and the largest
// spread of a converged simplex (SimplexGaOptions::function_tolerance).
double FunctionTolerance(const SimplexGaOptions& o, double f) {
  return o.function_tolerance * std::abs(f) + o.absolute_function_tolerance;
}

enum class RunEnd { kConverged, kRunCap, kBudget, kInfeasible };

// Storage for one call, allocated once.
struct Workspace {
  Workspace(int n, int population)
      : vertices(static_cast<std::size_t>(n + 1) * n),
        values(n + 1),
        order(n + 1),
        centroid(n),
        reflected(n),
        trial(n),
        population(static_cast<std::size_t>(population) * n),
        population_values(population),
        children(static_cast<std::size_t>(population) * n),
        children_values(population) {}

  // Nelder-Mead: vertex i is vertices[i * n, (i + 1) * n); order[0..n]
  // lists the vertices best first.
  std::vector<double> vertices;
  std::vector<double> values;
  std::vector<int> order;
  std::vector<double> centroid;
  std::vector<double> reflected;
  std::vector<double> trial;
  // Genetic step.
  std::vector<double> population;
  std::vector<double> population_values;
  std::vector<double> children;
  std::vector<double> children_values;
};

// One Nelder-Mead run (Lagarias et al. 1998) from `start` (value f_start,
// already known) with the simplex start, start + L_i e_i. Writes the best
// vertex to x_out / *f_out and the calls of f made to *evaluations.
RunEnd NelderMead(Evaluator& evaluator, Workspace& ws, int n,
                  const double* step, const SimplexGaOptions& o,
                  const double* start, double f_start, double* x_out,
                  double* f_out, int* evaluations) {
  double* const v = ws.vertices.data();
  double* const fv = ws.values.data();
  int* const order = ws.order.data();
  double* const c = ws.centroid.data();
  double* const xr = ws.reflected.data();
  double* const xt = ws.trial.data();
  auto vertex = [v, n](int i) { return v + static_cast<std::size_t>(i) * n; };

  int run_evaluations = 0;
  RunEnd end = RunEnd::kConverged;
  // Calls f unless the run's cap or the total budget is reached.
  auto evaluate = [&](const double* p, double* fp) {
    if (run_evaluations >= o.max_evaluations_per_simplex) {
      end = RunEnd::kRunCap;
      return false;
    }
    if (!evaluator.Evaluate(p, fp)) {
      end = RunEnd::kBudget;
      return false;
    }
    ++run_evaluations;
    return true;
  };
  // Stable insertion sort of order[from..n] by value: equal values keep
  // their relative order (Lagarias' tie rules for the initial simplex and
  // after a shrink, where order[0] is the old best and stays first on ties).
  auto sort_order = [&](int from) {
    for (int i = from + 1; i <= n; ++i) {
      const int key = order[i];
      int j = i - 1;
      while (j >= from && fv[order[j]] > fv[key]) {
        order[j + 1] = order[j];
        --j;
      }
      order[j + 1] = key;
    }
  };
  // Replaces the worst vertex by p (value fp) and moves it to its rank: after
  // every vertex whose value is <= fp (Lagarias: the new vertex goes after
  // old ones it ties with).
  auto accept = [&](const double* p, double fp) {
    const int w = order[n];
    std::copy(p, p + n, vertex(w));
    fv[w] = fp;
    int j = n;
    while (j > 0 && fv[order[j - 1]] > fp) {
      order[j] = order[j - 1];
      --j;
    }
    order[j] = w;
  };

  // Initial simplex. Unevaluated vertices (a run stopped while building it)
  // hold +inf and are never the best.
  for (int i = 0; i <= n; ++i) {
    std::copy(start, start + n, vertex(i));
    if (i > 0) vertex(i)[i - 1] += step[i - 1];
    fv[i] = kInfinity;
    order[i] = i;
  }
  fv[0] = f_start;
  bool stopped = false;
  for (int i = 1; i <= n && !stopped; ++i) {
    stopped = !evaluate(vertex(i), &fv[i]);
  }
  sort_order(0);

  while (!stopped) {
    const int best = order[0];
    const int worst = order[n];
    const double f_best = fv[best];
    const double f_worst = fv[worst];
    const double f_second = fv[order[n - 1]];
    if (!(f_best < kInfinity)) {  // Every vertex infeasible: no direction.
      end = RunEnd::kInfeasible;
      break;
    }
    // Convergence (SimplexGaOptions::simplex_tolerance, function_tolerance).
    double size = 0.0;
    const double* xb = vertex(best);
    for (int i = 0; i <= n; ++i) {
      const double* xi = vertex(i);
      for (int j = 0; j < n; ++j) {
        size = std::max(size, std::abs(xi[j] - xb[j]) / step[j]);
      }
    }
    if (size <= o.simplex_tolerance &&
        f_worst - f_best <= FunctionTolerance(o, f_best)) {
      end = RunEnd::kConverged;
      break;
    }

    // Centroid of the n best vertices, summed in rank order.
    std::fill(c, c + n, 0.0);
    for (int k = 0; k < n; ++k) {
      const double* xk = vertex(order[k]);
      for (int j = 0; j < n; ++j) c[j] += xk[j];
    }
    for (int j = 0; j < n; ++j) c[j] /= n;
    const double* xw = vertex(worst);

    // Reflect.
    for (int j = 0; j < n; ++j) xr[j] = c[j] + o.reflection * (c[j] - xw[j]);
    double fr = 0.0;
    if (!evaluate(xr, &fr)) break;
    if (fr < f_best) {
      // Expand.
      for (int j = 0; j < n; ++j) xt[j] = c[j] + o.expansion * (xr[j] - c[j]);
      double fe = 0.0;
      if (!evaluate(xt, &fe)) {
        accept(xr, fr);  // Known to beat the best vertex.
        break;
      }
      if (fe < fr) {
        accept(xt, fe);
      } else {
        accept(xr, fr);
      }
      continue;
    }
    if (fr < f_second) {  // f_best <= fr < f_n.
      accept(xr, fr);
      continue;
    }
    // Contract: outside if fr < f_worst, else inside.
    const bool outside = fr < f_worst;
    for (int j = 0; j < n; ++j) {
      xt[j] = outside ? c[j] + o.contraction * (xr[j] - c[j])
                      : c[j] + o.contraction * (xw[j] - c[j]);
    }
    double fc = 0.0;
    if (!evaluate(xt, &fc)) break;
    if (outside ? fc <= fr : fc < f_worst) {
      accept(xt, fc);
      continue;
    }
    // Shrink towards the best vertex. A vertex is replaced only once it has
    // been evaluated, so a run stopped half-way keeps a valid simplex.
    for (int k = 1; k <= n && !stopped; ++k) {
      double* xk = vertex(order[k]);
      for (int j = 0; j < n; ++j) xt[j] = xb[j] + o.shrink * (xk[j] - xb[j]);
      double fs = 0.0;
      if (evaluate(xt, &fs)) {
        std::copy(xt, xt + n, xk);
        fv[order[k]] = fs;
      } else {
        stopped = true;
      }
    }
    sort_order(0);
  }

  const int best = order[0];
  std::copy(vertex(best), vertex(best) + n, x_out);
  *f_out = fv[best];
  *evaluations = run_evaluations;
  return end;
}

// The genetic step around the incumbent x1 (value f1): writes the best new
// individual to proposal / *f_proposal. False if the budget ran out.
bool Mutate(Evaluator& evaluator, Random& random, Workspace& ws, int n,
            const double* step, const SimplexGaOptions& o, const double* x1,
            double f1, double* proposal, double* f_proposal, int* evaluations) {
  const int size = o.population_size;
  double* pop = ws.population.data();
  double* pop_values = ws.population_values.data();
  double* next = ws.children.data();
  double* next_values = ws.children_values.data();
  auto row = [n](double* base, int i) {
    return base + static_cast<std::size_t>(i) * n;
  };
  *f_proposal = kInfinity;
  bool have_proposal = false;
  const int before = evaluator.count();
  // Evaluates an individual; it becomes the proposal if it is the best new
  // one so far (ties keep the earlier).
  auto evaluate_new = [&](const double* p, double* fp) {
    if (!evaluator.Evaluate(p, fp)) return false;
    if (!have_proposal || *fp < *f_proposal) {
      have_proposal = true;
      *f_proposal = *fp;
      std::copy(p, p + n, proposal);
    }
    return true;
  };
  auto mutate = [&](double* p) {
    for (int j = 0; j < n; ++j) {
      p[j] += o.mutation_scale * step[j] * random.Normal();
    }
  };
  auto tournament = [&]() {
    const int a = random.Index(size);
    const int b = random.Index(size);
    if (pop_values[b] < pop_values[a] ||
        (pop_values[b] == pop_values[a] && b < a)) {
      return b;
    }
    return a;
  };

  bool ok = true;
  std::copy(x1, x1 + n, row(pop, 0));
  pop_values[0] = f1;
  for (int i = 1; i < size && ok; ++i) {
    double* p = row(pop, i);
    std::copy(x1, x1 + n, p);
    mutate(p);
    ok = evaluate_new(p, &pop_values[i]);
  }
  for (int g = 0; g < o.generations && ok; ++g) {
    int elite = 0;
    for (int i = 1; i < size; ++i) {
      if (pop_values[i] < pop_values[elite]) elite = i;
    }
    std::copy(row(pop, elite), row(pop, elite) + n, row(next, 0));
    next_values[0] = pop_values[elite];
    for (int i = 1; i < size && ok; ++i) {
      const double* a = row(pop, tournament());
      const double* b = row(pop, tournament());
      double* child = row(next, i);
      if (random.Uniform() < o.crossover_rate) {
        for (int j = 0; j < n; ++j) {
          child[j] = random.Uniform() < 0.5 ? a[j] : b[j];
        }
      } else {
        std::copy(a, a + n, child);
      }
      mutate(child);
      ok = evaluate_new(child, &next_values[i]);
    }
    std::swap(pop, next);
    std::swap(pop_values, next_values);
  }
  *evaluations = evaluator.count() - before;
  return ok;
}

}  // namespace

const char* SimplexGaTerminationTypeName(SimplexGaTerminationType type) {
  switch (type) {
    case SimplexGaTerminationType::kConvergence:
      return "convergence";
    case SimplexGaTerminationType::kLimitReached:
      return "limit reached";
    case SimplexGaTerminationType::kBudgetExhausted:
      return "evaluation budget exhausted";
    case SimplexGaTerminationType::kFailure:
      return "failure";
  }
  return "unknown";
}

bool SimplexGaOptions::IsValid(std::string* error) const {
  auto fail = [error](const std::string& message) {
    if (error != nullptr) *error = message;
    return false;
  };
  auto finite_nonnegative = [](double value) {
    return std::isfinite(value) && value >= 0.0;
  };
  if (max_restarts < 0) return fail("max_restarts must be >= 0");
  if (max_mutations < 0) return fail("max_mutations must be >= 0");
  if (max_evaluations < 1) return fail("max_evaluations must be >= 1");
  if (max_evaluations_per_simplex < 2) {
    return fail("max_evaluations_per_simplex must be >= 2 (n + 1)");
  }
  if (!finite_nonnegative(simplex_tolerance)) {
    return fail("simplex_tolerance must be finite and >= 0");
  }
  if (!finite_nonnegative(function_tolerance)) {
    return fail("function_tolerance must be finite and >= 0");
  }
  if (!finite_nonnegative(absolute_function_tolerance)) {
    return fail("absolute_function_tolerance must be finite and >= 0");
  }
  if (!(reflection > 0.0) || !std::isfinite(reflection)) {
    return fail("reflection must be finite and > 0");
  }
  if (!(expansion > 1.0) || !(expansion > reflection) ||
      !std::isfinite(expansion)) {
    return fail("expansion must be finite and > max(1, reflection)");
  }
  if (!(contraction > 0.0 && contraction < 1.0)) {
    return fail("contraction must be in (0, 1)");
  }
  if (!(shrink > 0.0 && shrink < 1.0)) return fail("shrink must be in (0, 1)");
  if (population_size < 2) return fail("population_size must be >= 2");
  if (!(mutation_scale > 0.0) || !std::isfinite(mutation_scale)) {
    return fail("mutation_scale must be finite and > 0");
  }
  if (!(crossover_rate >= 0.0 && crossover_rate <= 1.0)) {
    return fail("crossover_rate must be in [0, 1]");
  }
  if (generations < 0) return fail("generations must be >= 0");
  return true;
}

bool SimplexGaSummary::IsSolutionUsable() const {
  return termination != SimplexGaTerminationType::kFailure &&
         std::isfinite(best_value);
}

std::string SimplexGaSummary::BriefReport() const {
  return Format(
      "simplex-GA: %s; best %.9g (start %.9g) after %d restarts, %d "
      "mutations, %d Nelder-Mead runs, %d evaluations",
      SimplexGaTerminationTypeName(termination), best_value, initial_value,
      restarts, mutations, nelder_mead_runs, evaluations);
}

std::string SimplexGaSummary::FullReport() const {
  std::string out = "Simplex / genetic minimiser (docs/method.md M7)\n";
  Append(&out, "  termination            %s\n",
         SimplexGaTerminationTypeName(termination));
  Append(&out, "  message                %s\n", message.c_str());
  Append(&out, "  initial value          %.17g\n", initial_value);
  Append(&out, "  best value             %.17g\n", best_value);
  Append(&out, "  restarts (n)           %d\n", restarts);
  Append(&out, "  mutations (m)          %d (%d improved X1)\n", mutations,
         improving_mutations);
  Append(&out, "  Nelder-Mead runs       %d (%d converged)\n", nelder_mead_runs,
         converged_nelder_mead_runs);
  Append(&out,
         "  evaluations            %d (start 1, Nelder-Mead %d, genetic %d)\n",
         evaluations, nelder_mead_evaluations, genetic_evaluations);
  Append(&out, "  time                   %.3f ms\n", seconds * 1e3);
  out += "  best value per restart";
  for (std::size_t i = 0; i < best_value_per_restart.size(); ++i) {
    out += (i % 6 == 0) ? "\n   " : "";
    Append(&out, " %.9g", best_value_per_restart[i]);
  }
  out += "\n";
  return out;
}

Status MinimizeSimplexGa(const std::function<double(const double* x)>& f, int n,
                         const double* step, const SimplexGaOptions& options,
                         double* x, SimplexGaSummary* summary) {
  const auto t0 = std::chrono::steady_clock::now();
  SimplexGaSummary local;
  SimplexGaSummary& s = summary != nullptr ? *summary : local;
  s = SimplexGaSummary();
  s.evaluations = s.nelder_mead_evaluations = s.genetic_evaluations = 0;
  s.restarts = s.mutations = s.improving_mutations = 0;
  s.nelder_mead_runs = s.converged_nelder_mead_runs = 0;
  auto elapsed = [&t0]() {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0)
        .count();
  };
  auto invalid = [&](const std::string& message) {
    s.termination = SimplexGaTerminationType::kFailure;
    s.message = "MinimizeSimplexGa: " + message;
    s.seconds = elapsed();
    return Status::InvalidArgument(s.message);
  };

  // Arguments.
  if (!f) return invalid("the objective is empty");
  if (n < 1) return invalid("n must be >= 1, got " + std::to_string(n));
  if (step == nullptr) return invalid("step is null");
  if (x == nullptr) return invalid("x is null");
  for (int j = 0; j < n; ++j) {
    if (!(step[j] > 0.0) || !std::isfinite(step[j])) {
      return invalid(
          Format("step[%d] = %g must be finite and > 0", j, step[j]));
    }
    if (!std::isfinite(x[j])) {
      return invalid(Format("start x[%d] = %g is not finite", j, x[j]));
    }
    if (!std::isfinite(x[j] + step[j])) {
      return invalid(Format("start x[%d] + step[%d] overflows", j, j));
    }
  }
  std::string error;
  if (!options.IsValid(&error)) return invalid("invalid options: " + error);
  if (options.max_evaluations_per_simplex < n + 1) {
    return invalid(Format(
        "max_evaluations_per_simplex = %d is below n + 1 = %d (one simplex)",
        options.max_evaluations_per_simplex, n + 1));
  }

  // f(X0), which must be finite: every comparison of M7 starts from it.
  std::vector<double> best_x(x, x + n);
  Evaluator evaluator(f, n, options.max_evaluations, best_x.data());
  double f0 = kInfinity;
  (void)evaluator.Evaluate(x, &f0);  // The budget is >= 1 (IsValid).
  s.evaluations = 1;
  if (!std::isfinite(f0)) {
    return invalid("f(X0) is not finite (an infeasible start)");
  }
  s.initial_value = f0;

  Workspace ws(n, options.population_size);
  Random random(options.seed);
  std::vector<double> x1(x, x + n), x2(n), start(n);
  double f1 = f0, f2 = kInfinity, f_start = f0;

  auto finish = [&](SimplexGaTerminationType type, const std::string& why) {
    s.termination = type;
    s.message = why;
    s.best_value = evaluator.best_value();
    s.evaluations = evaluator.count();
    s.seconds = elapsed();
    std::copy(best_x.begin(), best_x.end(), x);
    return Status::Ok();
  };
  auto budget_spent = [&]() {
    return finish(SimplexGaTerminationType::kBudgetExhausted,
                  Format("the budget of %d evaluations is spent",
                         options.max_evaluations));
  };
  // One Nelder-Mead run from `from`; false if the budget ran out.
  auto run = [&](const double* from, double f_from, double* out,
                 double* f_out) {
    int used = 0;
    const RunEnd end = NelderMead(evaluator, ws, n, step, options, from, f_from,
                                  out, f_out, &used);
    ++s.nelder_mead_runs;
    s.nelder_mead_evaluations += used;
    if (end == RunEnd::kConverged) ++s.converged_nelder_mead_runs;
    return end != RunEnd::kBudget;
  };

  // Step 2.
  if (!run(x, f0, x1.data(), &f1)) return budget_spent();
  start = x1;
  f_start = f1;
  bool from_proposal = false;
  for (;;) {
    // Step 3.
    const bool completed = run(start.data(), f_start, x2.data(), &f2);
    ++s.restarts;
    s.best_value_per_restart.push_back(evaluator.best_value());
    if (!completed) return budget_spent();
    if (s.restarts > options.max_restarts) {
      return finish(SimplexGaTerminationType::kLimitReached,
                    Format("restart limit: n = %d > n_max = %d", s.restarts,
                           options.max_restarts));
    }
    // Step 4.
    const bool improved = f2 < f1 - FunctionTolerance(options, f1);
    if (f2 <= f1) {
      std::copy(x2.begin(), x2.end(), x1.begin());
      f1 = f2;
    }
    if (improved) {
      if (from_proposal) ++s.improving_mutations;
      from_proposal = false;
      start = x1;
      f_start = f1;
      continue;
    }
    if (!options.use_mutation) {
      return finish(SimplexGaTerminationType::kConvergence,
                    "a restart from X1 did not improve it by more than the "
                    "function tolerance");
    }
    int used = 0;
    const bool mutated = Mutate(evaluator, random, ws, n, step, options,
                                x1.data(), f1, start.data(), &f_start, &used);
    s.genetic_evaluations += used;
    ++s.mutations;
    if (!mutated) return budget_spent();
    if (s.mutations > options.max_mutations) {
      return finish(SimplexGaTerminationType::kLimitReached,
                    Format("mutation limit: m = %d > m_max = %d", s.mutations,
                           options.max_mutations));
    }
    from_proposal = true;
  }
}

}  // namespace probecal
