// One solve: start values, problem, solver, checks, residuals and
// uncertainty (see calibrate_once.h).
#include "calibration/calibrate_once.h"

#include <ceres/ceres.h>

#include <Eigen/Core>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <optional>
#include <string>
#include <utility>

#include "calibration/ceres_solve.h"
#include "calibration/covariance.h"
#include "calibration/format.h"
#include "calibration/initial_guess.h"
#include "calibration/probe_noise_bias.h"
#include "calibration/problem.h"
#include "calibration/simplex_ga_solver.h"
#include "probecal/calibration/evaluate.h"
#include "probecal/core/apply.h"
#include "probecal/core/probe_model.h"

namespace probecal::internal {

Status CalibrateOnce(const Dataset& dataset, const CalibrationOptions& options,
                     CalibrationResult* result,
                     const CalibrationParameters* seed) {
  Status status;
  const auto t0 = std::chrono::steady_clock::now();
  const int num_orientations = NumOrientations(dataset);
  const std::size_t n = dataset.size();

  const SortedPoints sorted = SortByOrientation(dataset, num_orientations);

  CalibrationParameters start_parameters;
  StartKind start_kind = StartKind::kUser;
  if (seed != nullptr) {
    start_parameters = *seed;
  } else {
    status = ComputeStartParameters(dataset, num_orientations, options,
                                    &start_parameters, &start_kind);
    if (!status.ok()) return status;
  }
  // What the rounding-floor rule needs of the start (stopping_rules.h).
  StartValues start;
  start.machine_from_probe = start_parameters.frame().machine_from_probe;
  start.sphere_center = start_parameters.sphere_center;
  start.tip_radius = start_parameters.frame().tip_radius;
  start.offsets = start_parameters.offsets;
  start.kind = start_kind;

  Parameters params;
  std::string error;
  if (!SetParameters(options.model, options.orientations, start_parameters,
                     num_orientations, &params, &error)) {
    return Status::InvalidArgument(
        "the " + std::string(core::ModelName(options.model)) +
        " model cannot represent the start matrix" +
        (start_parameters.frames.size() > 1 ? " (" + error + ")"
                                            : std::string()) +
        (options.model == core::ModelType::kPaper5
             ? ": paper5 is singular where the probe X axis is perpendicular "
               "to machine X (Xi = 0, docs/method.md M2); use --model rigid "
               "or linear"
             : ""));
  }

  ceres::Problem problem;
  BuildProblem(options, sorted, &params, &problem);

  CalibrationResult out;
  SolverSummary& summary = out.summary;
  summary.start = start.kind;
  if (options.solver == SolverType::kSimplexGa) {
    // The paper's hybrid (docs/method.md M7) over the frame parameters;
    // center, tip radius and offsets follow from sphere fits of each trial
    // frame. One shared frame (CalibrationOptions::IsValid).
    FrameSolution solution;
    solution.model_parameters.assign(
        params.frames[0].data(),
        params.frames[0].data() + core::NumParameters(options.model));
    solution.sphere_center = start.sphere_center;
    solution.tip_radius = start.tip_radius;
    solution.offsets = start.offsets;
    status = SolveSimplexGa(dataset, num_orientations, options, &solution,
                            &summary);
    if (!status.ok()) return status;
    std::copy(solution.model_parameters.begin(),
              solution.model_parameters.end(), params.frames[0].data());
    for (int j = 0; j < 3; ++j) params.center[j] = solution.sphere_center(j);
    params.tip_radii[0] = solution.tip_radius;
    for (int k = 1; k < num_orientations; ++k) {
      for (int j = 0; j < 3; ++j) params.offsets[k][j] = solution.offsets[k](j);
    }
    double cost = 0.0;
    problem.Evaluate(ceres::Problem::EvaluateOptions(), &cost, nullptr, nullptr,
                     nullptr);
    summary.final_cost = cost;
  } else {
    SolveWithCeres(options, sorted, start, &params, &problem, &summary);
  }

  // The solution, through the core.
  CalibrationParameters solved;
  const bool frames_ok =
      ToCalibrationParameters(options.model, options.orientations,
                              options.sphere_radius, params, &solved);
  if (!frames_ok || !std::isfinite(summary.final_cost)) {
    summary.termination = TerminationType::kFailure;
  }
  // A solve can also end in a non-physical optimum: every tip center
  // collapsed onto the center (R + r -> 0, huge gains) fits radial data with
  // a small residual. That is a failure, never a calibration.
  if (summary.IsSolutionUsable()) {
    for (std::size_t f = 0; f < solved.frames.size(); ++f) {
      const ProbeFrame& frame = solved.frames[f];
      const Eigen::Matrix3d& a = frame.machine_from_probe;
      if (frame.tip_radius > 0.0 && IsPlausibleProbeMatrix(a)) continue;
      summary.termination = TerminationType::kFailure;
      summary.message =
          "the solver reached a non-physical optimum (" +
          (solved.frames.size() > 1 ? "orientation " + std::to_string(f) + ": "
                                    : std::string()) +
          "tip radius " + Format("%.6g", frame.tip_radius) +
          " mm, probe gains " + Format("%.3g", a.col(0).norm()) + ", " +
          Format("%.3g", a.col(1).norm()) + ", " +
          Format("%.3g", a.col(2).norm()) +
          "); give --tip-radius and --initial-matrix start values, or scan "
          "with more than one deflection depth";
      break;
    }
  }
  if (!summary.IsSolutionUsable()) {
    summary.seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0)
            .count();
    Status failed =
        Status::NumericalError("the solver failed: " + summary.message);
    *result = std::move(out);  // `summary` refers into `out`: read it first.
    return failed;
  }
  out.parameters = std::move(solved);

  // Residuals, statistics and outliers in dataset order (evaluate.h: the
  // same code a saved calibration is re-evaluated with).
  status = EvaluateCalibration(dataset, options, &out);
  if (!status.ok()) return status;
  out.max_deflection = MaxDeflection(dataset);

  Eigen::MatrixXd covariance;
  const double fit_sigma =
      FillUncertainty(options, num_orientations, n, out.max_deflection, &params,
                      &problem, std::nullopt, &out.uncertainty, &covariance);
  summary.noise_weighted = options.noise.given();
  if (summary.noise_weighted) {
    // The weighted fit's sigma is sqrt(chi^2 / dof), dimensionless: the
    // residuals' sigma stays that of the plain e_i, mm.
    double sum_squares = 0.0;
    for (const double e : out.point_residuals) sum_squares += e * e;
    const double dof = std::max<double>(
        1.0, static_cast<double>(n) - out.uncertainty.num_unknowns);
    out.residuals.sigma = std::sqrt(sum_squares / dof);
    out.probe_noise_bias_sd = 0.0;
  } else {
    out.residuals.sigma = fit_sigma;
    out.probe_noise_bias_sd = ProbeNoiseBiasSd(
        options, sorted, covariance, out.uncertainty, &params);
  }

  summary.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0)
          .count();
  *result = std::move(out);
  return Status::Ok();
}

}  // namespace probecal::internal
