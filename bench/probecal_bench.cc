// The benchmark suite: one case for every row of the target table of
// docs/performance.md, plus the progressive driver against the full solve,
// the per-orientation and quadratic solves, and a measured lower bound. Built by the `bench` preset, never run by ctest:
//
//   cmake --preset bench && cmake --build --preset bench
//   build/bench/bench/probecal_bench            # everything
//   bench/run_benchmarks                        # build, run, print the table
//
// Every case generates its data once, seeded, outside the timed loop, and
// reports what it measured as counters: `points`, `ns_per_point` (wall time
// of the timed call over the points), and for a calibration the solver's
// `iterations` and `evaluations`. A calibration case times the whole
// probecal::Calibrate call: input checks, start values, building the Ceres
// problem, the solve, residual statistics and the covariance pass. Times are
// wall-clock (UseRealTime); medians of the repetitions are the figures that
// docs/performance.md quotes.
//
// Peak memory is measured in a fresh child process (this binary re-executed
// with --peak-memory-child N), so that no earlier case's heap is reused.
#include <benchmark/benchmark.h>
#include <fcntl.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "probecal/calibration/calibration.h"
#include "probecal/core/apply.h"
#include "probecal/io/csv.h"
#include "probecal/simulation/simulate.h"

extern char** environ;

namespace {

using probecal::CalibrationOptions;
using probecal::CalibrationResult;
using probecal::Dataset;
using probecal::ProgressiveOrder;
using probecal::SolverType;
namespace core = probecal::core;
namespace sim = probecal::sim;
using Clock = std::chrono::steady_clock;

constexpr double kSphereRadius = 25.0;

// --- Data sets (generated once per size, seeded) ---------------------------

// The paper's data set (docs/method.md M8): three great circles of 128 points,
// radial 0.05 mm deflection, positioning errors of experiment 3 (2 um path
// and 2 um touch: the data stay exactly consistent with the model).
const Dataset& PaperData() {
  static const Dataset data = [] {
    Dataset d;
    if (!sim::Simulate(sim::PaperTruth(), sim::PaperPlan(),
                       sim::PaperErrors(3, false, 2013), &d)
             .ok()) {
      std::abort();
    }
    return d;
  }();
  return data;
}

// 384 points the linear model can solve: the paper's truth and errors, three
// great circles of 64 points at two depths (0.05, 0.3 mm) with 20% friction.
// Radial single-depth data leave linear's gain along the deflection
// undetermined (docs/physics.md P1), so the paper's own plan is not solvable
// by it.
const Dataset& PaperLinearData() {
  static const Dataset data = [] {
    sim::ScanPlan plan = sim::PaperPlan();
    plan.points_per_circle = 64;
    plan.depths_mm = {0.05, 0.3};
    plan.friction_ratio = 0.2;
    Dataset d;
    if (!sim::Simulate(sim::PaperTruth(), plan,
                       sim::PaperErrors(3, false, 2013), &d)
             .ok()) {
      std::abort();
    }
    return d;
  }();
  return data;
}

// The realistic plan of the targets: 3 great + 2 latitude (30, 60 deg)
// circles, depths 0.05 and 0.3 mm, 20% friction, 0.5 um scale noise; the
// paper's frame with 1% gain, the sphere off the origin. 10 points per
// points_per_circle step, so `points` = 10 * round(n / 10) exactly (no stem
// blocking).
sim::Truth RealisticTruth() {
  sim::Truth truth = sim::PaperTruth();
  truth.machine_from_probe *= 1.01;
  truth.sphere_center = Eigen::Vector3d(250, -120, -380);
  return truth;
}

Dataset MakeRealisticData(long long n) {
  sim::ScanPlan plan = sim::ObservablePlan();
  plan.points_per_circle = static_cast<int>(std::max(1LL, n / 10));
  sim::ErrorModel errors;
  errors.seed = 11;
  errors.scale_noise_mm = 0.5e-3;
  Dataset d;
  if (!sim::Simulate(RealisticTruth(), plan, errors, &d).ok()) std::abort();
  return d;
}

const Dataset& RealisticData(long long n) {
  static std::map<long long, std::unique_ptr<Dataset>> cache;
  auto& slot = cache[n];
  if (!slot) slot = std::make_unique<Dataset>(MakeRealisticData(n));
  return *slot;
}

double AxisDifference(const CalibrationResult& a, const CalibrationResult& b) {
  return (a.parameters.frame().unit_axes - b.parameters.frame().unit_axes)
      .cwiseAbs()
      .maxCoeff();
}

// Times Calibrate per iteration; reports the per-call counters.
void RunCalibration(benchmark::State& state, const Dataset& data,
                    const CalibrationOptions& options,
                    CalibrationResult* last = nullptr) {
  CalibrationResult result;
  double seconds = 0.0;
  for (auto _ : state) {
    CalibrationResult r;
    const auto t0 = Clock::now();
    const probecal::Status status = probecal::Calibrate(data, options, &r);
    seconds += std::chrono::duration<double>(Clock::now() - t0).count();
    if (!status.ok()) {
      state.SkipWithError(("calibration failed: " + status.message()).c_str());
      return;
    }
    benchmark::DoNotOptimize(r.parameters.frame().machine_from_probe.data());
    result = std::move(r);
  }
  const double n = static_cast<double>(data.size());
  state.counters["points"] = n;
  state.counters["ns_per_point"] =
      seconds * 1e9 / (n * static_cast<double>(state.iterations()));
  state.counters["iterations"] = result.summary.iterations;
  state.counters["evaluations"] = result.summary.evaluations;
  state.counters["final_cost"] = result.summary.final_cost;
  state.counters["start_closed_form"] =
      result.summary.start == probecal::StartKind::kClosedForm ? 1 : 0;
  if (last != nullptr) *last = std::move(result);
}

CalibrationOptions Options(core::ModelType model) {
  CalibrationOptions options;
  options.model = model;
  options.sphere_radius = kSphereRadius;
  return options;
}

// --- Row 1: the paper's 384 points, paper5 and linear, Ceres ---------------

// paper5 on the paper's own data set, from the default start (the better of
// the identity and the closed form), as `probecal calibrate --model paper5`.
void BM_Paper384_Paper5(benchmark::State& state) {
  RunCalibration(state, PaperData(), Options(core::ModelType::kPaper5));
}
BENCHMARK(BM_Paper384_Paper5)->Unit(benchmark::kMillisecond)->UseRealTime()
    ->Repetitions(7)->DisplayAggregatesOnly();

// paper5 from the paper's start (identity, r = 5 mm), as docs/solvers.md.
void BM_Paper384_Paper5_PaperStart(benchmark::State& state) {
  CalibrationOptions options = Options(core::ModelType::kPaper5);
  options.tip_radius = 5.0;
  options.initial_matrix = Eigen::Matrix3d::Identity();
  RunCalibration(state, PaperData(), options);
}
BENCHMARK(BM_Paper384_Paper5_PaperStart)->Unit(benchmark::kMillisecond)
    ->UseRealTime()->Repetitions(7)->DisplayAggregatesOnly();

// linear on 384 points of the paper's truth at two depths with friction.
void BM_Paper384_Linear(benchmark::State& state) {
  RunCalibration(state, PaperLinearData(), Options(core::ModelType::kLinear));
}
BENCHMARK(BM_Paper384_Linear)->Unit(benchmark::kMillisecond)->UseRealTime()
    ->Repetitions(7)->DisplayAggregatesOnly();

// --- Rows 2-5: linear at 1k .. 1M points (also the flatness row) -----------

void BM_Linear(benchmark::State& state) {
  const Dataset& data = RealisticData(state.range(0));
  CalibrationOptions options = Options(core::ModelType::kLinear);
  options.num_threads = static_cast<int>(state.range(1));
  RunCalibration(state, data, options);
  state.counters["threads"] = options.num_threads;
}
// Small sizes: Google Benchmark picks the iteration count; large ones run
// once per repetition so that the suite takes minutes, not hours.
BENCHMARK(BM_Linear)->ArgNames({"n", "threads"})->Args({1000, 1})
    ->Args({10000, 1})->Unit(benchmark::kMillisecond)->UseRealTime()
    ->Repetitions(7)->DisplayAggregatesOnly();
BENCHMARK(BM_Linear)->ArgNames({"n", "threads"})->Args({100000, 1})
    ->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(1)
    ->Repetitions(5)->DisplayAggregatesOnly();
BENCHMARK(BM_Linear)->ArgNames({"n", "threads"})->Args({1000000, 1})
    ->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(1)
    ->Repetitions(3)->DisplayAggregatesOnly();
// Both cores (`probecal calibrate --threads 2`; the targets' reference set-up
// evaluates residuals on 2 threads): Ceres' residual and Jacobian evaluation
// and the covariance pass run in parallel.
BENCHMARK(BM_Linear)->ArgNames({"n", "threads"})->Args({10000, 2})
    ->Unit(benchmark::kMillisecond)->UseRealTime()->Repetitions(7)
    ->DisplayAggregatesOnly();
BENCHMARK(BM_Linear)->ArgNames({"n", "threads"})->Args({100000, 2})
    ->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(1)
    ->Repetitions(5)->DisplayAggregatesOnly();
BENCHMARK(BM_Linear)->ArgNames({"n", "threads"})->Args({1000000, 2})
    ->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(1)
    ->Repetitions(3)->DisplayAggregatesOnly();

// --- Row 4, memory: peak RSS of a 1M-point calibration, in a fresh process -

long ReadStatusKb(const char* key) {
  std::ifstream in("/proc/self/status");
  std::string line;
  const std::size_t len = std::strlen(key);
  while (std::getline(in, line)) {
    if (line.compare(0, len, key) == 0) return std::atol(line.c_str() + len);
  }
  return -1;
}

// Child mode: prints, in bytes, the RSS at start, the RSS with the data set
// made, the peak RSS while making it, the peak RSS during Calibrate, and the
// number of points. Peaks are the process' VmHWM, its own: ru_maxrss of a
// posix_spawn child also counts the parent's memory it shared before exec.
int PeakMemoryChild(long long n) {
  const long start_kb = ReadStatusKb("VmRSS:");
  const Dataset data = MakeRealisticData(n);
  const long data_kb = ReadStatusKb("VmRSS:");
  const long data_peak_kb = ReadStatusKb("VmHWM:");
  // Reset the high-water mark to the current RSS (Linux: "5" resets VmHWM),
  // so the peak below is the calibration's own.
  bool reset = false;
  {
    std::ofstream clear("/proc/self/clear_refs");
    clear << "5";
    clear.flush();
    reset = static_cast<bool>(clear);
  }
  if (!reset) return 4;
  CalibrationResult result;
  const probecal::Status status = probecal::Calibrate(
      data, Options(core::ModelType::kLinear), &result);
  if (!status.ok()) return 3;
  const long peak_kb = ReadStatusKb("VmHWM:");
  std::printf("%ld %ld %ld %ld %zu\n", start_kb * 1024, data_kb * 1024,
              data_peak_kb * 1024, peak_kb * 1024, data.size());
  return 0;
}

std::string SelfPath() {
  return std::filesystem::read_symlink("/proc/self/exe").string();
}

// Spawns argv with stdout to `out_fd` (or /dev/null if < 0), waits, and
// returns the exit status; `usage` receives the child's resource usage.
int SpawnAndWait(const std::vector<std::string>& args, int out_fd,
                 struct rusage* usage) {
  std::vector<char*> argv;
  for (const std::string& a : args) {
    argv.push_back(const_cast<char*>(a.c_str()));
  }
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  if (out_fd >= 0) {
    posix_spawn_file_actions_adddup2(&actions, out_fd, STDOUT_FILENO);
  } else {
    posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, "/dev/null",
                                     O_WRONLY, 0);
  }
  posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, "/dev/null",
                                   O_WRONLY, 0);
  pid_t pid = -1;
  const int rc =
      posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) return -1;
  int status = 0;
  if (wait4(pid, &status, 0, usage) != pid) return -1;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

void BM_PeakMemory_Linear(benchmark::State& state) {
  const long long n = state.range(0);
  double start = 0, data = 0, data_peak = 0, peak = 0, points = 0;
  for (auto _ : state) {
    char path[] = "/tmp/probecal_bench_memXXXXXX";
    const int fd = mkstemp(path);
    if (fd < 0) {
      state.SkipWithError("mkstemp failed");
      return;
    }
    struct rusage usage;
    const int code = SpawnAndWait(
        {SelfPath(), "--peak-memory-child", std::to_string(n)}, fd, &usage);
    close(fd);
    std::ifstream in(path);
    in >> start >> data >> data_peak >> peak >> points;
    std::remove(path);
    if (code != 0 || !in) {
      state.SkipWithError("peak-memory child failed");
      return;
    }
  }
  state.counters["points"] = points;
  // What Calibrate adds above the process with its data set loaded.
  state.counters["calibrate_bytes_per_point"] = (peak - data) / points;
  // The data set itself (simulated in memory; 56 bytes a point of Dataset).
  state.counters["dataset_bytes_per_point"] = (data - start) / points;
  // The whole process' peak RSS (binary, libraries, data set, calibration).
  const double whole = std::max(peak, data_peak);
  state.counters["process_peak_bytes_per_point"] = whole / points;
  state.counters["process_peak_MB"] = whole / 1e6;
}
BENCHMARK(BM_PeakMemory_Linear)->Arg(1000000)->Unit(benchmark::kMillisecond)
    ->UseRealTime()->Iterations(1);

// --- Row 5 flatness: BM_Linear at 1k, 10k, 100k, 1M (ns_per_point) ---------

// --- Row 6: the hybrid simplex/GA on the paper's 384 points ----------------

// Rigid model from the paper's start (identity, r = 5 mm); `axis_diff` is the
// largest difference of the unit axes from Ceres' optimum from the same start
// (the target is "to the Ceres optimum").
void BM_Paper384_HybridSimplexGa(benchmark::State& state) {
  CalibrationOptions options = Options(core::ModelType::kRigid);
  options.tip_radius = 5.0;
  options.initial_matrix = Eigen::Matrix3d::Identity();
  CalibrationResult ceres_result;
  if (!probecal::Calibrate(PaperData(), options, &ceres_result).ok()) {
    state.SkipWithError("the Ceres reference failed");
    return;
  }
  options.solver = SolverType::kSimplexGa;
  CalibrationResult hybrid;
  RunCalibration(state, PaperData(), options, &hybrid);
  state.counters["axis_diff_vs_ceres"] = AxisDifference(hybrid, ceres_result);
  state.counters["tip_radius_diff_vs_ceres_mm"] =
      std::abs(hybrid.parameters.frame().tip_radius -
               ceres_result.parameters.frame().tip_radius);
  state.counters["ceres_final_cost"] = ceres_result.summary.final_cost;
}
BENCHMARK(BM_Paper384_HybridSimplexGa)->Unit(benchmark::kMillisecond)
    ->UseRealTime()->Repetitions(5)->DisplayAggregatesOnly();

// --- Row 7: apply, tip center and surface point, float and double ----------

template <typename T>
struct ApplyData {
  core::ProbeCalibration<T> calibration;
  std::vector<core::Vector3<T>> scale, deflection, out;
};

// Readings of a realistic scan (deflections 0.05 to 0.3 mm) in orientation 1,
// so that the offset is added too (orientation 0 skips it).
template <typename T>
ApplyData<T>& MakeApplyData(std::size_t n) {
  static std::map<std::size_t, std::unique_ptr<ApplyData<T>>> cache;
  auto& slot = cache[n];
  if (slot) return *slot;
  slot = std::make_unique<ApplyData<T>>();
  ApplyData<T>& d = *slot;
  d.calibration.SetIdentity();
  d.calibration.SetSharedFrame(RealisticTruth().machine_from_probe.cast<T>(),
                               T(5));
  d.calibration.num_orientations = 2;
  d.calibration.offset_in_machine[1] = core::Vector3<T>(T(1.5), T(-20), T(3));
  sim::Random random(5);
  d.scale.resize(n);
  d.deflection.resize(n);
  d.out.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d dir = random.Normal3().normalized();
    const double depth = 0.05 + 0.25 * random.Uniform();
    d.scale[i] =
        (Eigen::Vector3d(250, -120, -380) + 30.0 * dir - depth * dir).cast<T>();
    d.deflection[i] = (depth * dir).cast<T>();
  }
  return d;
}

template <typename T, bool kSurface>
void BM_Apply(benchmark::State& state) {
  const std::size_t n = static_cast<std::size_t>(state.range(0));
  ApplyData<T>& d = MakeApplyData<T>(n);
  // A local copy, as a caller keeps it: the compiler then knows that the
  // output stores cannot change the matrix and keeps it in registers.
  const core::ProbeCalibration<T> calibration = d.calibration;
  const T min_deflection = T(core::kDefaultMinDeflection);
  long long failures = 0;
  double seconds = 0.0;
  for (auto _ : state) {
    const auto t0 = Clock::now();
    for (std::size_t i = 0; i < n; ++i) {
      core::CoreStatus status;
      if constexpr (kSurface) {
        status = calibration.SurfacePoint(d.scale[i], d.deflection[i], 1,
                                          min_deflection, &d.out[i]);
      } else {
        status =
            calibration.TipCenter(d.scale[i], d.deflection[i], 1, &d.out[i]);
      }
      failures += status != core::CoreStatus::kOk;
    }
    benchmark::DoNotOptimize(d.out.data());
    benchmark::ClobberMemory();
    seconds += std::chrono::duration<double>(Clock::now() - t0).count();
  }
  benchmark::DoNotOptimize(failures);
  if (failures != 0) state.SkipWithError("apply failed on some points");
  state.counters["points"] = static_cast<double>(n);
  state.counters["ns_per_point"] =
      seconds * 1e9 / (static_cast<double>(n) * state.iterations());
  state.counters["bytes_per_point"] = 3.0 * sizeof(core::Vector3<T>);
}
// 1M points stream through memory (the figure of the target row); 4096 points
// stay in L1/L2 (the arithmetic alone).
#define PROBECAL_APPLY_BENCH(T, S)                                         \
  BENCHMARK_TEMPLATE(BM_Apply, T, S)->ArgName("n")->Arg(1000000)->Arg(4096) \
      ->UseRealTime()->Repetitions(5)->DisplayAggregatesOnly()
PROBECAL_APPLY_BENCH(float, false);
PROBECAL_APPLY_BENCH(double, false);
PROBECAL_APPLY_BENCH(float, true);
PROBECAL_APPLY_BENCH(double, true);

// The batched core calls (TipCenters, SurfacePoints) over the same arrays:
// one orientation check and one status per call.
template <typename T, bool kSurface>
void BM_ApplyBatch(benchmark::State& state) {
  const std::size_t n = static_cast<std::size_t>(state.range(0));
  ApplyData<T>& d = MakeApplyData<T>(n);
  const core::ProbeCalibration<T> calibration = d.calibration;
  const T min_deflection = T(core::kDefaultMinDeflection);
  const int count = static_cast<int>(n);
  long long failures = 0;
  double seconds = 0.0;
  for (auto _ : state) {
    const auto t0 = Clock::now();
    core::CoreStatus status;
    if constexpr (kSurface) {
      status = calibration.SurfacePoints(d.scale[0].data(),
                                         d.deflection[0].data(), count, 1,
                                         min_deflection, d.out[0].data());
    } else {
      status = calibration.TipCenters(d.scale[0].data(),
                                      d.deflection[0].data(), count, 1,
                                      d.out[0].data());
    }
    failures += status != core::CoreStatus::kOk;
    benchmark::DoNotOptimize(d.out.data());
    benchmark::ClobberMemory();
    seconds += std::chrono::duration<double>(Clock::now() - t0).count();
  }
  if (failures != 0) state.SkipWithError("apply failed on some points");
  state.counters["points"] = static_cast<double>(n);
  state.counters["ns_per_point"] =
      seconds * 1e9 / (static_cast<double>(n) * state.iterations());
  state.counters["bytes_per_point"] = 3.0 * sizeof(core::Vector3<T>);
}
#define PROBECAL_APPLY_BATCH_BENCH(T, S)                                 \
  BENCHMARK_TEMPLATE(BM_ApplyBatch, T, S)->ArgName("n")->Arg(1000000)    \
      ->Arg(4096)->UseRealTime()->Repetitions(5)->DisplayAggregatesOnly()
PROBECAL_APPLY_BATCH_BENCH(float, false);
PROBECAL_APPLY_BATCH_BENCH(double, false);
PROBECAL_APPLY_BATCH_BENCH(float, true);
PROBECAL_APPLY_BATCH_BENCH(double, true);

// The analysis loops below: `per_reading(i)` over the n readings of the
// apply data set, timed pass by pass like BM_Apply, ns per reading.
template <typename T, typename PerReading>
void TimeReadingLoop(benchmark::State& state, ApplyData<T>& d,
                     PerReading per_reading) {
  const std::size_t n = d.scale.size();
  double seconds = 0.0;
  for (auto _ : state) {
    const auto t0 = Clock::now();
    for (std::size_t i = 0; i < n; ++i) per_reading(i);
    benchmark::DoNotOptimize(d.out.data());
    benchmark::ClobberMemory();
    seconds += std::chrono::duration<double>(Clock::now() - t0).count();
  }
  state.counters["points"] = static_cast<double>(n);
  state.counters["ns_per_point"] =
      seconds * 1e9 / (static_cast<double>(n) * state.iterations());
}

// Analysis: the memory floor of the apply loops, the same three streams
// (read scale and deflection, write the result) with one addition a
// coordinate, out = s + p.
template <typename T>
void BM_ApplyStreamFloor(benchmark::State& state) {
  ApplyData<T>& d = MakeApplyData<T>(static_cast<std::size_t>(state.range(0)));
  TimeReadingLoop(state, d, [&d](std::size_t i) {
    d.out[i] = d.scale[i] + d.deflection[i];
  });
}
BENCHMARK_TEMPLATE(BM_ApplyStreamFloor, float)->ArgName("n")->Arg(1000000)
    ->Arg(4096)->UseRealTime()->Repetitions(5)->DisplayAggregatesOnly();
BENCHMARK_TEMPLATE(BM_ApplyStreamFloor, double)->ArgName("n")->Arg(1000000)
    ->Arg(4096)->UseRealTime()->Repetitions(5)->DisplayAggregatesOnly();

// Analysis, not a target row: the same tip-center arithmetic (x = s + A p +
// offset) as a bare loop over the arrays, without the core's per-point
// orientation check, finiteness check and status: what the checks cost.
template <typename T>
void BM_ApplyBareLoop(benchmark::State& state) {
  ApplyData<T>& d = MakeApplyData<T>(static_cast<std::size_t>(state.range(0)));
  const core::Matrix3<T> a = d.calibration.machine_from_probe[0];
  const core::Vector3<T> offset = d.calibration.offset_in_machine[1];
  TimeReadingLoop(state, d, [&d, &a, &offset](std::size_t i) {
    d.out[i] = d.scale[i] + a * d.deflection[i] + offset;
  });
}
BENCHMARK_TEMPLATE(BM_ApplyBareLoop, float)->ArgName("n")->Arg(1000000)
    ->Arg(4096)->UseRealTime()->Repetitions(5)->DisplayAggregatesOnly();
BENCHMARK_TEMPLATE(BM_ApplyBareLoop, double)->ArgName("n")->Arg(1000000)
    ->Arg(4096)->UseRealTime()->Repetitions(5)->DisplayAggregatesOnly();

// Analysis, not a target row: the part of SurfacePoint that no arrangement of
// its other work removes, the correctly rounded square root of |A p|^2 and
// the division r / |A p| (both on the divider, one waiting for the other),
// with as little around them as a loop allows: out = (r / |p|) p.
template <typename T>
void BM_ApplyDivisionFloor(benchmark::State& state) {
  ApplyData<T>& d = MakeApplyData<T>(static_cast<std::size_t>(state.range(0)));
  const T tip_radius = d.calibration.tip_radius[0];
  TimeReadingLoop(state, d, [&d, tip_radius](std::size_t i) {
    d.out[i] = (tip_radius / d.deflection[i].norm()) * d.deflection[i];
  });
}
BENCHMARK_TEMPLATE(BM_ApplyDivisionFloor, float)->ArgName("n")->Arg(1000000)
    ->Arg(4096)->UseRealTime()->Repetitions(5)->DisplayAggregatesOnly();
BENCHMARK_TEMPLATE(BM_ApplyDivisionFloor, double)->ArgName("n")->Arg(1000000)
    ->Arg(4096)->UseRealTime()->Repetitions(5)->DisplayAggregatesOnly();

// --- Row 8: `probecal calibrate` on a 100k-point CSV, whole process --------

#ifndef PROBECAL_CLI_PATH
#define PROBECAL_CLI_PATH ""
#endif

// The realistic 100k data set written once as CSV (the format
// `probecal simulate -o` writes: FormatDatasetCsv).
const std::string& Csv100k() {
  static const std::string path = [] {
    const std::string p = (std::filesystem::temp_directory_path() /
                           ("probecal_bench_100k_" +
                            std::to_string(getpid()) + ".csv"))
                              .string();
    if (!probecal::WriteDatasetCsv(p, RealisticData(100000)).ok()) {
      std::abort();
    }
    std::atexit([] {
      std::error_code ec;
      std::filesystem::remove(Csv100k(), ec);
    });
    return p;
  }();
  return path;
}

void BM_CliCalibrate100k(benchmark::State& state) {
  const std::string cli = PROBECAL_CLI_PATH;
  if (cli.empty() || !std::filesystem::exists(cli)) {
    state.SkipWithError("the probecal binary was not built");
    return;
  }
  const std::string& csv = Csv100k();
  double seconds = 0.0;
  long max_rss_kb = 0;
  for (auto _ : state) {
    struct rusage usage;
    const auto t0 = Clock::now();
    const int code = SpawnAndWait(
        {cli, "calibrate", csv, "--sphere-radius", "25"}, -1, &usage);
    seconds += std::chrono::duration<double>(Clock::now() - t0).count();
    if (code != 0) {
      state.SkipWithError("probecal calibrate failed");
      return;
    }
  }
  // Peak RSS, untimed: through GNU time, whose fork()ed child shares no
  // memory with this process (a posix_spawn child's ru_maxrss would count
  // this process' pages too).
  if (std::filesystem::exists("/usr/bin/time")) {
    char path[] = "/tmp/probecal_bench_timeXXXXXX";
    const int fd = mkstemp(path);
    if (fd >= 0) {
      close(fd);
      struct rusage usage;
      if (SpawnAndWait({"/usr/bin/time", "-f", "%M", "-o", path, cli,
                        "calibrate", csv, "--sphere-radius", "25"},
                       -1, &usage) == 0) {
        std::ifstream in(path);
        in >> max_rss_kb;
      }
      std::remove(path);
    }
  }
  state.counters["points"] = 100000;
  state.counters["ns_per_point"] =
      seconds * 1e9 / (100000.0 * state.iterations());
  state.counters["csv_MB"] =
      static_cast<double>(std::filesystem::file_size(csv)) / 1e6;
  if (max_rss_kb > 0) {
    state.counters["process_peak_MB"] = max_rss_kb * 1024.0 / 1e6;
  }
}
BENCHMARK(BM_CliCalibrate100k)->Unit(benchmark::kMillisecond)->UseRealTime()
    ->Iterations(1)->Repetitions(5)->DisplayAggregatesOnly();

// Parts of the whole-process figure: reading the CSV in-process, and the
// process start-up alone (`probecal --version`).
void BM_ReadDatasetCsv100k(benchmark::State& state) {
  const std::string& csv = Csv100k();
  double seconds = 0.0;
  for (auto _ : state) {
    Dataset d;
    const auto t0 = Clock::now();
    const probecal::Status status = probecal::ReadDatasetCsv(csv, &d);
    seconds += std::chrono::duration<double>(Clock::now() - t0).count();
    if (!status.ok()) {
      state.SkipWithError(status.message().c_str());
      return;
    }
    benchmark::DoNotOptimize(d.scale_in_machine.data());
  }
  state.counters["points"] = 100000;
  state.counters["ns_per_point"] =
      seconds * 1e9 / (100000.0 * state.iterations());
}
BENCHMARK(BM_ReadDatasetCsv100k)->Unit(benchmark::kMillisecond)->UseRealTime()
    ->Repetitions(5)->DisplayAggregatesOnly();

void BM_CliStartup(benchmark::State& state) {
  const std::string cli = PROBECAL_CLI_PATH;
  if (cli.empty() || !std::filesystem::exists(cli)) {
    state.SkipWithError("the probecal binary was not built");
    return;
  }
  for (auto _ : state) {
    struct rusage usage;
    if (SpawnAndWait({cli, "--version"}, -1, &usage) != 0) {
      state.SkipWithError("probecal --version failed");
      return;
    }
  }
}
BENCHMARK(BM_CliStartup)->Unit(benchmark::kMillisecond)->UseRealTime()
    ->Repetitions(5)->DisplayAggregatesOnly();

// --- The progressive driver against the full solve, 10k points -------------

// Arg: 0 full solve, 1 progressive "paper" order, 2 "spread" order.
// `axis_diff_vs_full`: the largest unit-axis difference from the full solve.
void BM_Progressive10k(benchmark::State& state) {
  const Dataset& data = RealisticData(10000);
  CalibrationOptions options = Options(core::ModelType::kLinear);
  CalibrationResult full;
  if (!probecal::Calibrate(data, options, &full).ok()) {
    state.SkipWithError("the full solve failed");
    return;
  }
  const ProgressiveOrder orders[3] = {ProgressiveOrder::kNone,
                                      ProgressiveOrder::kPaper,
                                      ProgressiveOrder::kSpread};
  options.progressive = orders[state.range(0)];
  state.SetLabel(probecal::ProgressiveOrderName(options.progressive));
  CalibrationResult result;
  RunCalibration(state, data, options, &result);
  state.counters["stages"] =
      std::max<double>(1.0, static_cast<double>(result.summary.stages.size()));
  state.counters["axis_diff_vs_full"] = AxisDifference(result, full);
  state.counters["cost_rel_diff_vs_full"] =
      (result.summary.final_cost - full.summary.final_cost) /
      full.summary.final_cost;
}
BENCHMARK(BM_Progressive10k)->ArgName("order")->DenseRange(0, 2)
    ->Unit(benchmark::kMillisecond)->UseRealTime()->Repetitions(5)
    ->DisplayAggregatesOnly();

// --- Richer probe models: a frame per orientation, the quadratic probe -----

// Three head orientations, 3334 points each at points_per_circle = 333
// (~10k in all), the realistic plan and noise. mode 0: one frame turned by
// nothing, offset mode (the reference the other figures are ratios to);
// 1: the head turns the frame by 30 and 90 deg about Z, frame mode; 2: as 1
// with tip radii 4, 3, 2 mm, tip mode.
Dataset MakeOrientationData(int mode) {
  sim::Truth truth = RealisticTruth();
  truth.tip_radius = 4.0;
  truth.offset_in_machine = {Eigen::Vector3d::Zero(),
                             Eigen::Vector3d(-4.7, 17.5, 0.0),
                             Eigen::Vector3d(-35.0, 35.0, 0.0)};
  if (mode > 0) {
    const sim::TruthFrame home = truth.FrameOf(0);
    truth.frames = {home, sim::HeadFrame(home, 0.0, 30.0),
                    sim::HeadFrame(home, 0.0, 90.0)};
  }
  if (mode == 2) {
    truth.frames[1].tip_radius = 3.0;
    truth.frames[2].tip_radius = 2.0;
  }
  sim::ScanPlan plan = sim::ObservablePlan();
  plan.points_per_circle = 333;
  sim::ErrorModel errors;
  errors.seed = 11;
  errors.scale_noise_mm = 0.5e-3;
  Dataset d;
  if (!sim::Simulate(truth, plan, errors, &d).ok()) std::abort();
  return d;
}

void BM_Orientations10k(benchmark::State& state) {
  static std::map<int, std::unique_ptr<Dataset>> cache;
  const int mode = static_cast<int>(state.range(0));
  auto& slot = cache[mode];
  if (!slot) slot = std::make_unique<Dataset>(MakeOrientationData(mode));
  const probecal::OrientationModel models[3] = {
      probecal::OrientationModel::kOffset, probecal::OrientationModel::kFrame,
      probecal::OrientationModel::kTip};
  CalibrationOptions options = Options(core::ModelType::kLinear);
  options.orientations = models[mode];
  state.SetLabel(probecal::OrientationModelName(options.orientations));
  RunCalibration(state, *slot, options);
}
BENCHMARK(BM_Orientations10k)->ArgName("mode")->DenseRange(0, 2)
    ->Unit(benchmark::kMillisecond)->UseRealTime()->Repetitions(5)
    ->DisplayAggregatesOnly();

// The quadratic model on ~10k points of a non-linear probe (Q of 0.01 mm^-1
// on the squares: 2.5 um at 0.5 mm) scanned at 0.1, 0.3 and 0.5 mm, the
// realistic circles and noise; arg 0 fits it linear, 1 quadratic.
void BM_Quadratic10k(benchmark::State& state) {
  static const Dataset data = [] {
    sim::Truth truth = RealisticTruth();
    truth.quadratic(0, 0) = truth.quadratic(1, 1) = truth.quadratic(2, 2) =
        0.01;
    sim::ScanPlan plan = sim::ObservablePlan();
    plan.points_per_circle = 667;
    plan.depths_mm = {0.1, 0.3, 0.5};
    sim::ErrorModel errors;
    errors.seed = 11;
    errors.scale_noise_mm = 0.5e-3;
    Dataset d;
    if (!sim::Simulate(truth, plan, errors, &d).ok()) std::abort();
    return d;
  }();
  const core::ModelType model = state.range(0) == 0
                                    ? core::ModelType::kLinear
                                    : core::ModelType::kQuadratic;
  state.SetLabel(core::ModelName(model));
  RunCalibration(state, data, Options(model));
}
BENCHMARK(BM_Quadratic10k)->ArgName("quadratic")->DenseRange(0, 1)
    ->Unit(benchmark::kMillisecond)->UseRealTime()->Repetitions(5)
    ->DisplayAggregatesOnly();

// --- The lower bound of the targets, measured here -------------------------

// One Gauss-Newton iteration of the 13-parameter linear problem (residual,
// Jacobian, normal equations J^T J and J^T e, then the 13x13 solve) written
// as a blocked Eigen loop, single-threaded: the work a point needs at least.
// A calibration needs about 10 such iterations.
void BM_BoundGaussNewtonIteration(benchmark::State& state) {
  const Dataset& data = RealisticData(state.range(0));
  const std::size_t n = data.size();
  const Eigen::Matrix3d a = RealisticTruth().machine_from_probe;
  const Eigen::Vector3d c(250, -120, -380);
  const double rho = kSphereRadius + 5.0;
  constexpr int kBlock = 64;
  using Matrix13 = Eigen::Matrix<double, 13, 13>;
  using Vector13 = Eigen::Matrix<double, 13, 1>;
  Eigen::Matrix<double, 13, kBlock> jb;
  Eigen::Matrix<double, kBlock, 1> eb;
  double seconds = 0.0;
  for (auto _ : state) {
    const auto t0 = Clock::now();
    Matrix13 jtj = Matrix13::Zero();
    Vector13 jte = Vector13::Zero();
    for (std::size_t begin = 0; begin < n; begin += kBlock) {
      const int count =
          static_cast<int>(std::min<std::size_t>(kBlock, n - begin));
      for (int j = 0; j < count; ++j) {
        const Eigen::Vector3d& s = data.scale_in_machine[begin + j];
        const Eigen::Vector3d& p = data.deflection_in_probe[begin + j];
        const Eigen::Vector3d v = (s - c) + a * p;
        const double d = v.norm();
        const Eigen::Vector3d u = v / d;
        eb(j) = d - rho;
        // d e / d A (row-major), d e / d c, d e / d r.
        for (int r = 0; r < 3; ++r) jb.col(j).segment<3>(3 * r) = u(r) * p;
        jb.col(j).segment<3>(9) = -u;
        jb(12, j) = -1.0;
      }
      if (count < kBlock) {
        jb.rightCols(kBlock - count).setZero();
        eb.tail(kBlock - count).setZero();
      }
      jtj.noalias() += jb * jb.transpose();
      jte.noalias() += jb * eb;
    }
    const Vector13 step = jtj.ldlt().solve(-jte);
    benchmark::DoNotOptimize(step.data());
    seconds += std::chrono::duration<double>(Clock::now() - t0).count();
  }
  state.counters["points"] = static_cast<double>(n);
  state.counters["ns_per_point"] =
      seconds * 1e9 / (static_cast<double>(n) * state.iterations());
}
BENCHMARK(BM_BoundGaussNewtonIteration)->ArgName("n")->Arg(100000)
    ->Arg(1000000)->Unit(benchmark::kMillisecond)->UseRealTime()
    ->Repetitions(5)->DisplayAggregatesOnly();

}  // namespace

int main(int argc, char** argv) {
  if (argc == 3 && std::strcmp(argv[1], "--peak-memory-child") == 0) {
    return PeakMemoryChild(std::atoll(argv[2]));
  }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
