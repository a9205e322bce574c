// The probe-noise bias of plain least squares (see probe_noise_bias.h).
#include "calibration/probe_noise_bias.h"

#include <ceres/ceres.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

#include "probecal/core/probe_model.h"

namespace probecal::internal {

double ProbeNoiseBiasSd(const CalibrationOptions& options,
                        const SortedPoints& sorted,
                        const Eigen::MatrixXd& covariance,
                        const CalibrationUncertainty& uncertainty,
                        Parameters* params) {
  const int num_orientations =
      static_cast<int>(sorted.begin_of_orientation.size()) - 1;
  const std::size_t n = sorted.begin_of_orientation.back();
  const int p = static_cast<int>(covariance.rows());
  if (n == 0 || p == 0) return 0.0;

  // G = 1/2 sum |A^T u_i|^2 and its gradient in the covariance's tangent
  // space and column order.
  ceres::Problem gain_problem;
  BuildNormalGainProblem(options, sorted, params, &gain_problem);
  ceres::Problem::EvaluateOptions evaluate;
  for (Parameters::Frame& frame : params->frames) {
    evaluate.parameter_blocks.push_back(frame.data());
  }
  evaluate.parameter_blocks.push_back(params->center);
  for (double& tip_radius : params->tip_radii) {
    evaluate.parameter_blocks.push_back(&tip_radius);
  }
  for (int k = 1; k < num_orientations; ++k) {
    evaluate.parameter_blocks.push_back(params->offsets[k].data());
  }
  evaluate.num_threads = options.num_threads;
  double gain_cost = 0.0;
  std::vector<double> gradient;
  if (!gain_problem.Evaluate(evaluate, &gain_cost, nullptr, &gradient,
                             nullptr) ||
      static_cast<int>(gradient.size()) != p || !(gain_cost > 0.0)) {
    return 0.0;
  }
  // delta = -(q^2 / sigma^2) covariance grad G, q^2 / sigma^2 = N / (2 G).
  const Eigen::VectorXd delta =
      -(static_cast<double>(n) / (2.0 * gain_cost)) * covariance *
      Eigen::Map<const Eigen::VectorXd>(gradient.data(), p);

  // Each matrix moved by delta's frame part: delta is far below the frame's
  // scale (tens of sds at most), so the difference is its first-order effect.
  const int num_model = core::NumParameters(options.model);
  const int num_frame = core::DegreesOfFreedom(options.model);
  const UnknownLayout layout = LayoutOf(*params, num_frame);
  double worst = 0.0;
  for (int f = 0; f < layout.num_frames; ++f) {
    const double* theta = params->frames[f].data();
    const double* step = delta.data() + layout.Frame(f);
    std::vector<double> moved(theta, theta + num_model);
    if (options.model == core::ModelType::kRigid) {
      ceres::QuaternionManifold().Plus(theta, step, moved.data());
    } else {
      for (int i = 0; i < num_frame; ++i) moved[i] += step[i];
    }
    Eigen::Matrix3d a, a_moved;
    if (core::MatrixFromParameters(options.model, theta, &a) !=
            core::CoreStatus::kOk ||
        core::MatrixFromParameters(options.model, moved.data(), &a_moved) !=
            core::CoreStatus::kOk) {
      return 0.0;
    }
    const FrameUncertainty& sd = uncertainty.frames[f];
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) {
        if (sd.matrix_sd(r, c) > 0.0) {
          worst = std::max(
              worst, std::abs(a_moved(r, c) - a(r, c)) / sd.matrix_sd(r, c));
        }
      }
    }
  }
  for (int t = 0; t < layout.num_tip_radii; ++t) {
    const double sd = uncertainty.frames[t].tip_radius_sd;
    if (sd > 0.0) {
      worst = std::max(worst, std::abs(delta(layout.TipRadius(t))) / sd);
    }
  }
  return std::isfinite(worst) ? worst : 0.0;
}

}  // namespace probecal::internal
