// The Ceres driver: solve, jump down a valley, solve again (see
// ceres_solve.h).
#include "calibration/ceres_solve.h"

#include <algorithm>
#include <string>

#include "calibration/stopping_rules.h"

namespace probecal::internal {

void SolveWithCeres(const CalibrationOptions& options,
                    const SortedPoints& sorted, const StartValues& start,
                    Parameters* params, ceres::Problem* problem,
                    SolverSummary* summary) {
  ceres::Solver::Options solver_options;
  // The normal equations: one O(N p^2) product and a p x p Cholesky per
  // step, where QR's Householder sweep costs about twice that. Squaring the
  // condition number costs no accuracy here: the step only has to be
  // accurate enough for the iteration to contract, while the optimum is
  // where the gradient J^T e, evaluated in double, vanishes (the comparison
  // with DENSE_QR: docs/performance.md).
  solver_options.linear_solver_type = ceres::DENSE_NORMAL_CHOLESKY;
  const StoppingOptions& stopping = options.stopping;
  solver_options.function_tolerance = stopping.function_tolerance;
  solver_options.gradient_tolerance = stopping.gradient_tolerance;
  solver_options.parameter_tolerance = stopping.parameter_tolerance;
  solver_options.initial_trust_region_radius =
      stopping.initial_trust_region_radius;
  solver_options.num_threads = options.num_threads;
  solver_options.logging_type = ceres::SILENT;
  // Down a valley: solve, jump, solve again (ValleyExtrapolation), at most
  // kMaxJumps times; each restart costs one Jacobian evaluation.
  constexpr int kMaxJumps = 4;
  const int num_model = core::NumParameters(options.model);
  bool may_jump = stopping.extrapolate_valleys;
  int jumps = 0;
  summary->solver = SolverType::kCeres;
  summary->iterations = 0;
  summary->evaluations = 0;
  // An O(N) pass: only where the floor rule uses it.
  RoundingMagnitudes magnitudes =
      stopping.stop_at_rounding_floor
          ? MagnitudesAtStart(sorted, start, options.sphere_radius)
          : RoundingMagnitudes{};
  if (options.noise.given()) {
    // Weighted residuals e_i / sigma_i round as u m_i / sigma_i, sigma_i about
    // sqrt(scale^2 + probe^2) for a near-orthonormal A.
    const NoiseVariances noise = NoiseVariancesOf(options.noise);
    const double weight2 = 1.0 / (noise.scale + noise.probe);
    magnitudes.mean_m2 *= weight2;
    magnitudes.sum_m4 *= weight2 * weight2;
  }
  ceres::Solver::Summary ceres_summary;
  for (int solve = 0;; ++solve) {
    RoundingFloorCallback floor(magnitudes,
                                stopping.initial_trust_region_radius);
    // The restarts share one iteration budget.
    solver_options.max_num_iterations =
        std::max(stopping.max_iterations - summary->iterations, 0);
    ValleyExtrapolation valley(params, num_model);
    solver_options.callbacks.clear();
    if (stopping.stop_at_rounding_floor) {
      solver_options.callbacks.push_back(&floor);
    }
    may_jump = may_jump && jumps < kMaxJumps;
    if (may_jump) solver_options.callbacks.push_back(&valley);
    solver_options.update_state_every_iteration = may_jump;
    ceres::Solve(solver_options, problem, &ceres_summary);
    summary->iterations +=
        static_cast<int>(ceres_summary.iterations.size()) - 1;
    summary->evaluations += ceres_summary.num_residual_evaluations;
    if (solve == 0) summary->initial_cost = ceres_summary.initial_cost;
    summary->final_cost = ceres_summary.final_cost;
    summary->message =
        floor.reached() ? floor.Message() : ceres_summary.message;
    if (valley.jump().size() == 0) break;
    // The jump, if it lowers the cost; else on without jumps.
    const Eigen::VectorXd here = PackParameters(*params, num_model);
    UnpackParameters(here + valley.jump(), num_model, params);
    double cost = 0.0;
    if (problem->Evaluate(ceres::Problem::EvaluateOptions(), &cost, nullptr,
                          nullptr, nullptr) &&
        cost < ceres_summary.final_cost) {
      ++jumps;
    } else {
      UnpackParameters(here, num_model, params);
      may_jump = false;
    }
  }
  if (jumps > 0) {
    summary->message +=
        " (" + std::to_string(jumps) +
        (jumps == 1 ? " valley extrapolation)" : " valley extrapolations)");
  }
  summary->ceres_report = ceres_summary.FullReport();
  switch (ceres_summary.termination_type) {
    case ceres::CONVERGENCE:
    case ceres::USER_SUCCESS:
      summary->termination = TerminationType::kConvergence;
      break;
    case ceres::NO_CONVERGENCE:
      summary->termination = TerminationType::kNoConvergence;
      break;
    default:
      summary->termination = TerminationType::kFailure;
      break;
  }
}

}  // namespace probecal::internal
