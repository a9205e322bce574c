// The public entry points of the calibration engine (calibration.h): the
// options and the input checked before any solving, Calibrate running the
// fit through robust_fit.h (one solve or the progressive driver, the loss
// scale from the data, the refit without the outliers), and
// the Cramer-Rao bound (docs/physics.md P2) at given parameters, through the
// covariance of the solve (covariance.h); the solver summary's reports.
#include <ceres/ceres.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "calibration/covariance.h"
#include "calibration/format.h"
#include "calibration/plausibility.h"
#include "calibration/problem.h"
#include "calibration/robust_fit.h"
#include "probecal/calibration/adequacy.h"
#include "probecal/calibration/calibration.h"
#include "probecal/core/apply.h"
#include "probecal/core/probe_model.h"

namespace probecal {

using internal::Format;
using internal::NumOrientations;
using internal::NumUnknowns;

bool CalibrationOptions::IsValid(std::string* error) const {
  auto fail = [error](const std::string& message) {
    if (error != nullptr) *error = message;
    return false;
  };
  if (core::ModelName(model) == nullptr) return fail("unknown model");
  if (!(sphere_radius > 0.0) || !std::isfinite(sphere_radius)) {
    return fail("sphere radius must be given and positive (mm)");
  }
  if (tip_radius && (!(*tip_radius > 0.0) || !std::isfinite(*tip_radius))) {
    return fail("tip radius must be positive (mm)");
  }
  if (initial_matrix && !initial_matrix->allFinite()) {
    return fail("initial matrix has a non-finite entry");
  }
  if (initial_matrix && !(std::abs(initial_matrix->determinant()) > 0.0)) {
    return fail("initial matrix is singular");
  }
  if (loss_scale && (!(*loss_scale > 0.0) || !std::isfinite(*loss_scale))) {
    return fail("loss scale must be positive (mm)");
  }
  for (const std::optional<double>& sd : {noise.scale, noise.probe}) {
    if (sd && (!(*sd >= 0.0) || !std::isfinite(*sd))) {
      return fail("noise sds must be non-negative (mm)");
    }
  }
  if (noise.given() &&
      !(noise.scale.value_or(0.0) > 0.0 || noise.probe.value_or(0.0) > 0.0)) {
    return fail("the scale and probe noise cannot both be zero");
  }
  if (!(adequacy.alpha > 0.0 && adequacy.alpha < 1.0)) {
    return fail("adequacy alpha must be in (0, 1)");
  }
  if (stopping.max_iterations < 1) return fail("max_iterations must be >= 1");
  if (!(stopping.function_tolerance >= 0.0) ||
      !(stopping.gradient_tolerance >= 0.0) ||
      !(stopping.parameter_tolerance >= 0.0)) {
    return fail("tolerances must be non-negative");
  }
  // Ceres' max_trust_region_radius is 1e16.
  if (!(stopping.initial_trust_region_radius > 0.0 &&
        stopping.initial_trust_region_radius <= 1e16)) {
    return fail("initial trust region radius must be in (0, 1e16]");
  }
  if (num_threads < 1) return fail("num_threads must be >= 1");
  if (solver == SolverType::kSimplexGa &&
      (HasFramePerOrientation(orientations) ||
       core::HasQuadratic(model))) {
    return fail(
        "the simplex-ga solver fits one shared paper5, rigid or linear frame; "
        "use the ceres solver for a frame per orientation or the quadratic "
        "model");
  }
  if (solver == SolverType::kSimplexGa && loss != LossType::kNone) {
    return fail("a robust loss is available with the ceres solver only");
  }
  if (noise.given() && solver == SolverType::kSimplexGa) {
    return fail(
        "noise-weighted residuals are available with the ceres solver only");
  }
  if (noise.given() && loss != LossType::kNone) {
    return fail("noise-weighted residuals take no robust loss");
  }
  std::string simplex_error;
  if (solver == SolverType::kSimplexGa && !simplex_ga.IsValid(&simplex_error)) {
    return fail("simplex-ga options: " + simplex_error);
  }
  if (!(identifiability.undetermined_threshold > 0.0)) {
    return fail("undetermined threshold must be positive (mm)");
  }
  if (!(identifiability.rank_tolerance > 0.0 &&
        identifiability.rank_tolerance < 1.0)) {
    return fail("rank tolerance must be in (0, 1)");
  }
  if (!(outliers.sigmas > 0.0) || !(outliers.min_residual >= 0.0)) {
    return fail("outlier thresholds must be positive");
  }
  return true;
}

bool SolverSummary::IsSolutionUsable() const {
  return (termination == TerminationType::kConvergence ||
          termination == TerminationType::kNoConvergence) &&
         std::isfinite(final_cost);
}

std::string SolverSummary::BriefReport() const {
  char buffer[256];
  std::snprintf(buffer, sizeof buffer,
                "%s (start %s): %s after %d iterations, %d evaluations, "
                "%.3f ms; cost %.6g -> %.6g %s",
                SolverTypeName(solver), StartKindName(start),
                TerminationTypeName(termination), iterations, evaluations,
                seconds * 1e3, initial_cost, final_cost,
                // Residuals divided by their predicted sds: half a chi-square.
                noise_weighted ? "(half chi-square)" : "mm^2");
  return buffer;
}

std::string SolverSummary::FullReport() const {
  std::string report = BriefReport() + "\n" + message + "\n";
  if (!ceres_report.empty()) report += ceres_report;
  return report;
}

Status ValidateCalibrationInput(const Dataset& dataset,
                                const CalibrationOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) return Status::InvalidArgument(error);
  const std::size_t n = dataset.size();
  if (dataset.deflection_in_probe.size() != n || dataset.group.size() != n ||
      dataset.orientation.size() != n) {
    return Status::InvalidArgument("dataset columns have different lengths");
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (!dataset.scale_in_machine[i].allFinite() ||
        !dataset.deflection_in_probe[i].allFinite()) {
      return Status::InvalidArgument("point " + std::to_string(i) +
                                     " has a non-finite value");
    }
    if (dataset.orientation[i] < 0 || dataset.group[i] < 0) {
      return Status::InvalidArgument("point " + std::to_string(i) +
                                     " has a negative group or orientation");
    }
  }
  const int num_orientations = NumOrientations(dataset);
  const int unknowns = NumUnknowns(options.model, options.orientations,
                                   std::max(num_orientations, 1));
  if (n < static_cast<std::size_t>(unknowns) + 1) {
    return Status::InvalidArgument(
        std::to_string(n) + " points cannot determine the " +
        std::to_string(unknowns) + " unknowns of the " +
        core::ModelName(options.model) + " model with " +
        std::to_string(std::max(num_orientations, 1)) + " orientation(s)" +
        (options.orientations == OrientationModel::kOffset
             ? std::string()
             : std::string(" (--orientations ") +
                   OrientationModelName(options.orientations) + ")") +
        ": at least " + std::to_string(unknowns + 1) + " points needed");
  }
  std::vector<std::size_t> per_orientation(num_orientations, 0);
  for (int k : dataset.orientation) ++per_orientation[k];
  // Each orientation needs a sphere of its own for its offset: 4 points;
  // with a frame of its own (and a tip radius) as many more as those have
  // unknowns, plus one.
  const std::size_t per_orientation_minimum =
      HasFramePerOrientation(options.orientations) && num_orientations > 1
          ? static_cast<std::size_t>(
                NumUnknowns(options.model, OrientationModel::kOffset, 1) + 1)
          : 4;
  for (int k = 0; k < num_orientations; ++k) {
    if (per_orientation[k] < per_orientation_minimum) {
      return Status::InvalidArgument(
          "orientation " + std::to_string(k) + " has " +
          std::to_string(per_orientation[k]) +
          " points; every orientation from 0 to " +
          std::to_string(num_orientations - 1) + " needs at least " +
          std::to_string(per_orientation_minimum) +
          (per_orientation_minimum > 4
               ? std::string(" (a ") + core::ModelName(options.model) +
                     " frame of its own, --orientations " +
                     OrientationModelName(options.orientations) + ")"
               : std::string()));
    }
  }
  const double max_deflection = internal::MaxDeflection(dataset);
  // Below 0.1 um a probe reading carries no direction a calibration can use.
  constexpr double kMinUsefulDeflection = 1e-4;  // mm
  if (max_deflection < kMinUsefulDeflection) {
    return Status::InvalidArgument(
        "all deflections are below 0.1 um (largest |p| = " +
        Format("%.3g", max_deflection) +
        " mm): the probe was not deflected, nothing to calibrate");
  }
  // Coincident or coplanar scale readings cannot determine a sphere: the
  // smallest spread of the points about their mean, relative to the largest,
  // must exceed what a planar scan with sub-mm deflections could give.
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& s : dataset.scale_in_machine) mean += s;
  mean /= static_cast<double>(n);
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (const Eigen::Vector3d& s : dataset.scale_in_machine) {
    scatter += (s - mean) * (s - mean).transpose();
  }
  scatter /= static_cast<double>(n);
  const Eigen::Vector3d spread =
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(scatter)
          .eigenvalues()
          .cwiseMax(0.0)
          .cwiseSqrt();
  if (!(spread(2) > 1e-6)) {
    return Status::InvalidArgument("all points coincide (spread " +
                                   Format("%.3g", spread(2)) +
                                   " mm): they cannot determine a sphere");
  }
  constexpr double kMinRelativeSpread = 1e-3;
  if (spread(0) < kMinRelativeSpread * spread(2)) {
    return Status::InvalidArgument(
        "the points are coplanar (out-of-plane spread " +
        Format("%.3g", spread(0)) + " mm of " + Format("%.3g", spread(2)) +
        " mm): a single circle cannot determine the sphere; scan at least "
        "two circles");
  }
  return internal::CheckInputPlausibility(dataset, options);
}

Status Calibrate(const Dataset& dataset, const CalibrationOptions& options,
                 CalibrationResult* result) {
  const Status status = ValidateCalibrationInput(dataset, options);
  if (!status.ok()) return status;
  const Status solved = internal::CalibrateRobust(dataset, options, result);
  result->summary.noise = options.noise;
  if (!solved.ok()) return solved;
  // A solution that cannot be a probe's is refused (plausibility.h).
  const Status plausible = internal::CheckResultPlausibility(*result);
  if (!plausible.ok()) return plausible;
  // Whether the model fits the data it was fitted to (adequacy.h).
  return AssessAdequacy(dataset, options, *result, &result->adequacy);
}

Status CramerRaoBound(const Dataset& dataset, const CalibrationOptions& options,
                      const CalibrationParameters& at, double sigma,
                      CalibrationUncertainty* bound) {
  Status status = ValidateCalibrationInput(dataset, options);
  if (!status.ok()) return status;
  if (!(sigma > 0.0) || !std::isfinite(sigma)) {
    return Status::InvalidArgument("the noise sigma must be positive (mm)");
  }
  const int num_orientations = NumOrientations(dataset);
  internal::Parameters params;
  std::string error;
  if (!internal::SetParameters(options.model, options.orientations, at,
                               num_orientations, &params, &error)) {
    return Status::InvalidArgument(error);
  }
  CalibrationOptions plain = options;
  plain.loss = LossType::kNone;  // The bound is for the least-squares model.
  const internal::SortedPoints sorted =
      internal::SortByOrientation(dataset, num_orientations);
  ceres::Problem problem;
  internal::BuildProblem(plain, sorted, &params, &problem);
  CalibrationUncertainty out;
  internal::FillUncertainty(plain, num_orientations, dataset.size(),
                            internal::MaxDeflection(dataset), &params, &problem,
                            sigma, &out);
  *bound = std::move(out);
  return Status::Ok();
}

}  // namespace probecal
