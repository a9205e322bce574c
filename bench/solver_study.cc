// Measures the paper's two claims (the hybrid solver and the progressive
// driver): the progressive driver makes calibration much faster with no loss
// of accuracy (docs/method.md M6), and the hybrid solver is robust to poor start
// values (docs/method.md M7). Prints markdown tables for docs/solvers.md.
//
//   cmake --preset bench && cmake --build --preset bench
//   build/bench/bench/solver_study [--quick]
//
// Every figure is measured here, on this machine, when it runs: times are
// medians of repeated runs, accuracy is against the simulated truth.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "probecal/calibration/calibration.h"
#include "probecal/simulation/simulate.h"

namespace {

using probecal::CalibrationOptions;
using probecal::CalibrationResult;
using probecal::Dataset;
using probecal::ProgressiveOrder;
using probecal::SolverType;
namespace core = probecal::core;
namespace sim = probecal::sim;

struct Config {
  const char* name;
  SolverType solver;
  ProgressiveOrder order;
};
const Config kConfigs[] = {
    {"ceres full", SolverType::kCeres, ProgressiveOrder::kNone},
    {"ceres progressive paper", SolverType::kCeres, ProgressiveOrder::kPaper},
    {"ceres progressive spread", SolverType::kCeres, ProgressiveOrder::kSpread},
    {"simplex-ga full", SolverType::kSimplexGa, ProgressiveOrder::kNone},
    {"simplex-ga progressive paper", SolverType::kSimplexGa,
     ProgressiveOrder::kPaper},
    {"simplex-ga progressive spread", SolverType::kSimplexGa,
     ProgressiveOrder::kSpread},
};

double AxisError(const CalibrationResult& r, const Eigen::Matrix3d& truth) {
  Eigen::Matrix3d axes;
  core::UnitAxes<double>(truth, &axes);
  return (r.parameters.frame().unit_axes - axes).cwiseAbs().maxCoeff();
}

struct Run {
  bool ok = false;
  double seconds = 0;
  int evaluations = 0;
  double axis_error = 0;
  double tip_error = 0;
  double cost = 0;
};

Run Calibrate(const Dataset& data, const sim::Truth& truth,
              CalibrationOptions options, int repeats) {
  std::vector<double> times;
  Run run;
  for (int i = 0; i < repeats; ++i) {
    CalibrationResult result;
    const auto t0 = std::chrono::steady_clock::now();
    const probecal::Status status = probecal::Calibrate(data, options, &result);
    times.push_back(
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0)
            .count());
    run.ok = status.ok();
    if (!run.ok) return run;
    run.evaluations = result.summary.evaluations;
    run.axis_error = AxisError(result, truth.machine_from_probe);
    run.tip_error =
        std::abs(result.parameters.frame().tip_radius - truth.tip_radius);
    run.cost = result.summary.final_cost;
  }
  std::nth_element(times.begin(), times.begin() + times.size() / 2,
                   times.end());
  run.seconds = times[times.size() / 2];
  return run;
}

void SpeedTable(const char* title, const Dataset& data, const sim::Truth& truth,
                core::ModelType model, bool paper_start, int repeats) {
  std::printf("\n### %s (%zu points, model %s)\n\n", title, data.size(),
              core::ModelName(model));
  std::printf(
      "| solver / driver | median time (ms) | evaluations | axis error | tip "
      "radius error (mm) | final cost (mm^2) |\n|---|---|---|---|---|---|\n");
  for (const Config& c : kConfigs) {
    CalibrationOptions options;
    options.model = model;
    options.sphere_radius = truth.sphere_radius;
    options.solver = c.solver;
    options.progressive = c.order;
    if (paper_start) {
      options.tip_radius = 5.0;
      options.initial_matrix = Eigen::Matrix3d::Identity();
    }
    // The hybrid takes seconds on large sets: one timed run is enough there.
    const int runs =
        c.solver == SolverType::kSimplexGa && data.size() > 1000 ? 1 : repeats;
    const Run run = Calibrate(data, truth, options, runs);
    if (!run.ok) {
      std::printf("| %s | failed | | | | |\n", c.name);
      continue;
    }
    std::printf("| %s | %.2f | %d | %.1e | %.1e | %.2e |\n", c.name,
                run.seconds * 1e3, run.evaluations, run.axis_error,
                run.tip_error, run.cost);
  }
}

Eigen::Matrix3d Rotation(const Eigen::Vector3d& axis, double angle) {
  const Eigen::Vector3d u = axis.normalized();
  const double h = 0.5 * angle;
  const double q[4] = {std::cos(h), std::sin(h) * u(0), std::sin(h) * u(1),
                       std::sin(h) * u(2)};
  Eigen::Matrix3d r;
  core::RigidModel::MatrixFromParameters(q, &r);
  return r;
}

void StartTable(int seeds, bool paper_plan) {
  std::printf(
      "\n### Start far from the truth, %s: runs reaching the global optimum "
      "(axis error < 1e-6) out of %d seeds\n\n",
      paper_plan ? "the paper's plan" : "a plan with depths and friction",
      seeds);
  std::printf(
      "Truth: a random rotation (rigid model); %s; positioning error only "
      "(exact data); start: the truth turned by the angle about a random "
      "axis.\n\n",
      paper_plan ? "the paper's plan (three great circles of 128 points, "
                   "radial 0.05 mm deflection)"
                 : "plan with two depths (0.05, 0.3 mm), 20% friction and "
                   "latitude circles, 32 points per circle");
  std::printf(
      "| solver / driver | 30 deg | 90 deg | 180 deg |\n|---|---|---|---|\n");
  const double angles[3] = {30, 90, 180};
  for (const Config& c : kConfigs) {
    int success[3] = {0, 0, 0};
    for (int a = 0; a < 3; ++a) {
      std::mt19937_64 rng(1000 + a);
      std::normal_distribution<double> normal;
      for (int s = 0; s < seeds; ++s) {
        sim::Truth truth;
        truth.sphere_center = Eigen::Vector3d(100, -50, -300);
        truth.machine_from_probe =
            Rotation(Eigen::Vector3d(normal(rng), normal(rng), normal(rng)),
                     std::abs(normal(rng)) * 2.0);
        sim::ScanPlan plan =
            paper_plan ? sim::PaperPlan() : sim::ObservablePlan();
        if (!paper_plan) {
          plan.points_per_circle = 32;
          plan.stem_half_angle_deg = 30.0;
        }
        sim::ErrorModel errors;
        errors.seed = 7 + s;
        errors.path_sigma_mm = 0.002;
        errors.touch_sigma_mm = 0.002;
        Dataset data;
        if (!sim::Simulate(truth, plan, errors, &data).ok()) continue;
        CalibrationOptions options;
        options.model = core::ModelType::kRigid;
        options.sphere_radius = truth.sphere_radius;
        options.solver = c.solver;
        options.progressive = c.order;
        options.simplex_ga.seed = 1 + s;
        const Eigen::Vector3d axis(normal(rng), normal(rng), normal(rng));
        options.initial_matrix =
            truth.machine_from_probe * Rotation(axis, angles[a] * M_PI / 180);
        const Run run = Calibrate(data, truth, options, 1);
        if (run.ok && run.axis_error < 1e-6) ++success[a];
      }
    }
    std::printf("| %s | %d | %d | %d |\n", c.name, success[0], success[1],
                success[2]);
  }
}

}  // namespace

int main(int argc, char** argv) {
  std::setvbuf(stdout, nullptr, _IOLBF, 0);  // Tables appear as measured.
  const bool quick = argc > 1 && std::strcmp(argv[1], "--quick") == 0;
  const int repeats = quick ? 3 : 7;
  std::printf("## Solver and driver study (probecal bench/solver_study%s)\n",
              quick ? " --quick" : "");

  // The paper's data set: experiment 3, positioning reading (exact data).
  {
    const sim::Truth truth = sim::PaperTruth();
    Dataset data;
    if (!sim::Simulate(truth, sim::PaperPlan(),
                       sim::PaperErrors(3, false, 2013), &data)
             .ok()) {
      return 1;
    }
    SpeedTable(
        "The paper's data set: experiment 3, positioning reading, "
        "from the paper's start",
        data, truth, core::ModelType::kRigid, true, repeats);
  }
  // A realistic data set: five circles, two depths, friction, 0.5 um noise.
  for (int points_per_circle : {120, 500}) {
    sim::Truth truth = sim::PaperTruth();
    truth.machine_from_probe *= 1.01;
    truth.sphere_center = Eigen::Vector3d(250, -120, -380);
    sim::ScanPlan plan = sim::ObservablePlan();
    plan.points_per_circle = points_per_circle;
    plan.stem_half_angle_deg = 30.0;
    sim::ErrorModel errors;
    errors.seed = 11;
    errors.scale_noise_mm = 0.5e-3;
    errors.probe_noise_mm = 0.2e-3;
    Dataset data;
    if (!sim::Simulate(truth, plan, errors, &data).ok()) return 1;
    SpeedTable(
        "A realistic data set: 3 great + 2 latitude circles, depths "
        "0.05/0.3 mm, 20% friction, 0.5 um scale + 0.2 um probe noise",
        data, truth, core::ModelType::kLinear, false, repeats);
  }
  StartTable(quick ? 5 : 20, false);
  StartTable(quick ? 5 : 20, true);
  return 0;
}
