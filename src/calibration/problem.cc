// The calibration's Ceres problem: points sorted by orientation, parameter
// packing and the residual blocks (see problem.h).
#include "calibration/problem.h"

#include <algorithm>
#include <memory>
#include <numeric>

#include "calibration/sphere_residual.h"

namespace probecal::internal {
namespace {

// Adds the residual blocks of every point, batched per orientation; false
// when it added none (no points).
template <typename Model, ResidualKind kKind>
bool AddResidualBlocks(const Eigen::Vector3d* scale,
                       const Eigen::Vector3d* deflection,
                       const std::vector<std::size_t>& begin_of_orientation,
                       double sphere_radius, NoiseVariances noise,
                       ceres::LossFunction* loss, Parameters* params,
                       ceres::Problem* problem) {
  using Reference = SphereRadiusResidual<Model, false, kKind>;
  using Offset = SphereRadiusResidual<Model, true, kKind>;
  const int batch = loss == nullptr ? Reference::kMaxBatch : 1;
  const int num_orientations =
      static_cast<int>(begin_of_orientation.size()) - 1;
  bool added = false;
  for (int k = 0; k < num_orientations; ++k) {
    for (std::size_t i = begin_of_orientation[k];
         i < begin_of_orientation[k + 1]; i += batch) {
      const int count = static_cast<int>(
          std::min<std::size_t>(batch, begin_of_orientation[k + 1] - i));
      added = true;
      if (k == 0) {
        problem->AddResidualBlock(
            Reference::Create(&scale[i], &deflection[i], count, sphere_radius,
                              noise),
            loss, params->model, params->center, &params->tip_radius);
      } else {
        problem->AddResidualBlock(
            Offset::Create(&scale[i], &deflection[i], count, sphere_radius,
                           noise),
            loss, params->model, params->center, &params->tip_radius,
            params->offsets[k].data());
      }
    }
  }
  return added;
}

template <typename Model>
bool AddResidualBlocksOfKind(ResidualKind kind, const SortedPoints& sorted,
                             double sphere_radius, NoiseVariances noise,
                             ceres::LossFunction* loss, Parameters* params,
                             ceres::Problem* problem) {
  switch (kind) {
    case ResidualKind::kPlain:
      return AddResidualBlocks<Model, ResidualKind::kPlain>(
          sorted.scale, sorted.deflection, sorted.begin_of_orientation,
          sphere_radius, noise, loss, params, problem);
    case ResidualKind::kNoiseWeighted:
      return AddResidualBlocks<Model, ResidualKind::kNoiseWeighted>(
          sorted.scale, sorted.deflection, sorted.begin_of_orientation,
          sphere_radius, noise, loss, params, problem);
    case ResidualKind::kNormalGain:
      return AddResidualBlocks<Model, ResidualKind::kNormalGain>(
          sorted.scale, sorted.deflection, sorted.begin_of_orientation,
          sphere_radius, noise, loss, params, problem);
  }
  return false;
}

// The residual blocks of `kind` for the model, with the rigid model's
// quaternion manifold on the frame block; false when none were added.
bool AddModelResidualBlocks(core::ModelType model, ResidualKind kind,
                            const SortedPoints& sorted, double sphere_radius,
                            NoiseVariances noise, ceres::LossFunction* loss,
                            Parameters* params, ceres::Problem* problem) {
  switch (model) {
    case core::ModelType::kPaper5:
      return AddResidualBlocksOfKind<core::Paper5Model>(
          kind, sorted, sphere_radius, noise, loss, params, problem);
    case core::ModelType::kRigid: {
      const bool added = AddResidualBlocksOfKind<core::RigidModel>(
          kind, sorted, sphere_radius, noise, loss, params, problem);
      problem->SetManifold(params->model, new ceres::QuaternionManifold);
      return added;
    }
    case core::ModelType::kLinear:
      return AddResidualBlocksOfKind<core::LinearModel>(
          kind, sorted, sphere_radius, noise, loss, params, problem);
  }
  return false;
}

}  // namespace

NoiseVariances NoiseVariancesOf(const NoiseOptions& noise) {
  const double scale = noise.scale.value_or(0.0);
  const double probe = noise.probe.value_or(0.0);
  return NoiseVariances{scale * scale, probe * probe};
}

int NumOrientations(const Dataset& dataset) {
  int max_k = -1;
  for (int k : dataset.orientation) max_k = std::max(max_k, k);
  return max_k + 1;
}

double MaxDeflection(const Dataset& dataset) {
  double max_deflection = 0.0;
  for (const Eigen::Vector3d& p : dataset.deflection_in_probe) {
    max_deflection = std::max(max_deflection, p.norm());
  }
  return max_deflection;
}

int NumUnknowns(core::ModelType model, int num_orientations) {
  return core::DegreesOfFreedom(model) + 4 + 3 * (num_orientations - 1);
}

bool SetParameters(core::ModelType model,
                   const Eigen::Matrix3d& machine_from_probe,
                   const Eigen::Vector3d& sphere_center, double tip_radius,
                   const std::vector<Eigen::Vector3d>& offsets,
                   int num_orientations, Parameters* params) {
  if (core::ParametersFromMatrix(model, machine_from_probe, params->model) !=
      core::CoreStatus::kOk) {
    return false;
  }
  for (int j = 0; j < 3; ++j) params->center[j] = sphere_center(j);
  params->tip_radius = tip_radius;
  params->offsets.resize(num_orientations);
  for (int k = 0; k < num_orientations; ++k) {
    for (int j = 0; j < 3; ++j) params->offsets[k][j] = offsets[k](j);
  }
  return true;
}

Eigen::VectorXd PackParameters(const Parameters& params, int num_model) {
  const int num_offsets = static_cast<int>(params.offsets.size()) - 1;
  Eigen::VectorXd x(num_model + 4 + 3 * std::max(num_offsets, 0));
  int j = 0;
  for (int i = 0; i < num_model; ++i) x(j++) = params.model[i];
  for (const double c : params.center) x(j++) = c;
  x(j++) = params.tip_radius;
  for (int k = 1; k <= num_offsets; ++k) {
    for (const double o : params.offsets[k]) x(j++) = o;
  }
  return x;
}

void UnpackParameters(const Eigen::VectorXd& x, int num_model,
                      Parameters* params) {
  int j = 0;
  for (int i = 0; i < num_model; ++i) params->model[i] = x(j++);
  for (double& c : params->center) c = x(j++);
  params->tip_radius = x(j++);
  for (std::size_t k = 1; k < params->offsets.size(); ++k) {
    for (double& o : params->offsets[k]) o = x(j++);
  }
}

SortedPoints SortByOrientation(const Dataset& dataset, int num_orientations) {
  const std::size_t n = dataset.size();
  SortedPoints sorted;
  sorted.begin_of_orientation.assign(num_orientations + 1, 0);
  for (int k : dataset.orientation) ++sorted.begin_of_orientation[k + 1];
  std::partial_sum(sorted.begin_of_orientation.begin(),
                   sorted.begin_of_orientation.end(),
                   sorted.begin_of_orientation.begin());
  if (std::is_sorted(dataset.orientation.begin(), dataset.orientation.end())) {
    sorted.scale = dataset.scale_in_machine.data();
    sorted.deflection = dataset.deflection_in_probe.data();
    return sorted;
  }
  std::vector<std::size_t> next(sorted.begin_of_orientation.begin(),
                                sorted.begin_of_orientation.end() - 1);
  sorted.scale_copy.resize(n);
  sorted.deflection_copy.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t j = next[dataset.orientation[i]]++;
    sorted.scale_copy[j] = dataset.scale_in_machine[i];
    sorted.deflection_copy[j] = dataset.deflection_in_probe[i];
  }
  sorted.scale = sorted.scale_copy.data();
  sorted.deflection = sorted.deflection_copy.data();
  return sorted;
}

void BuildProblem(const CalibrationOptions& options, const SortedPoints& sorted,
                  Parameters* params, ceres::Problem* problem) {
  // One loss for every residual block: the problem owns it once a block
  // holds it. Its scale is set by now (robust_fit.h: from the data when the
  // options leave it unset).
  std::unique_ptr<ceres::LossFunction> loss;
  if (options.loss != LossType::kNone && options.loss_scale.has_value()) {
    const double scale = *options.loss_scale;
    if (options.loss == LossType::kHuber) {
      loss = std::make_unique<ceres::HuberLoss>(scale);
    } else {
      loss = std::make_unique<ceres::CauchyLoss>(scale);
    }
  }
  const ResidualKind kind = options.noise.given() ? ResidualKind::kNoiseWeighted
                                                  : ResidualKind::kPlain;
  const bool added =
      AddModelResidualBlocks(options.model, kind, sorted, options.sphere_radius,
                             NoiseVariancesOf(options.noise), loss.get(),
                             params, problem);
  if (added) static_cast<void>(loss.release());
}

void BuildNormalGainProblem(const CalibrationOptions& options,
                            const SortedPoints& sorted, Parameters* params,
                            ceres::Problem* problem) {
  AddModelResidualBlocks(options.model, ResidualKind::kNormalGain, sorted,
                         options.sphere_radius, NoiseVariances{}, nullptr,
                         params, problem);
}

}  // namespace probecal::internal
