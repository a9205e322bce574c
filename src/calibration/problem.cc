// The calibration's Ceres problem: points sorted by orientation, parameter
// packing and the residual blocks (see problem.h).
#include "calibration/problem.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <numeric>
#include <string>
#include <utility>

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
            loss, params->FrameOf(k), params->center, params->TipRadiusOf(k));
      } else {
        problem->AddResidualBlock(
            Offset::Create(&scale[i], &deflection[i], count, sphere_radius,
                           noise),
            loss, params->FrameOf(k), params->center, params->TipRadiusOf(k),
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
      for (Parameters::Frame& frame : params->frames) {
        if (problem->HasParameterBlock(frame.data())) {
          problem->SetManifold(frame.data(), new ceres::QuaternionManifold);
        }
      }
      return added;
    }
    case core::ModelType::kLinear:
      return AddResidualBlocksOfKind<core::LinearModel>(
          kind, sorted, sphere_radius, noise, loss, params, problem);
    case core::ModelType::kQuadratic:
      return AddResidualBlocksOfKind<core::QuadraticModel>(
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

int NumFrames(OrientationModel orientations, int num_orientations) {
  return HasFramePerOrientation(orientations) ? num_orientations : 1;
}

int NumTipRadii(OrientationModel orientations, int num_orientations) {
  return HasTipPerOrientation(orientations) ? num_orientations : 1;
}

int NumUnknowns(core::ModelType model, OrientationModel orientations,
                int num_orientations) {
  return core::DegreesOfFreedom(model) *
             NumFrames(orientations, num_orientations) +
         3 + NumTipRadii(orientations, num_orientations) +
         3 * (num_orientations - 1);
}

UnknownLayout LayoutOf(const Parameters& params, int frame_size) {
  UnknownLayout layout;
  layout.frame_size = frame_size;
  layout.num_frames = static_cast<int>(params.frames.size());
  layout.num_tip_radii = static_cast<int>(params.tip_radii.size());
  layout.num_orientations =
      std::max(1, static_cast<int>(params.offsets.size()));
  return layout;
}

bool SetParameters(core::ModelType model, OrientationModel orientations,
                   const CalibrationParameters& at, int num_orientations,
                   Parameters* params, std::string* error) {
  auto fail = [error](const std::string& message) {
    if (error != nullptr) *error = message;
    return false;
  };
  const int num_frames = NumFrames(orientations, num_orientations);
  const int num_tips = NumTipRadii(orientations, num_orientations);
  if (static_cast<int>(at.offsets.size()) < num_orientations) {
    return fail("the parameters need one offset per orientation of the "
                "dataset");
  }
  // One frame in `at` stands for every orientation's.
  if (at.frames.size() != 1 &&
      static_cast<int>(at.frames.size()) < num_frames) {
    return fail("the parameters need one frame per orientation of the "
                "dataset");
  }
  params->frames.assign(num_frames, Parameters::Frame{});
  params->tip_radii.assign(num_tips, 0.0);
  for (int f = 0; f < num_frames; ++f) {
    const ProbeFrame& frame = at.FrameOf(f);
    if (core::ParametersFromFrame<double>(model, frame.machine_from_probe,
                                          frame.quadratic,
                                          params->frames[f].data()) !=
        core::CoreStatus::kOk) {
      return fail(std::string("the matrix") +
                  (num_frames > 1 ? " of orientation " + std::to_string(f)
                                  : std::string()) +
                  " is not of the " + core::ModelName(model) +
                  " model's form");
    }
  }
  for (int t = 0; t < num_tips; ++t) {
    params->tip_radii[t] = at.FrameOf(t).tip_radius;
  }
  for (int j = 0; j < 3; ++j) params->center[j] = at.sphere_center(j);
  params->offsets.resize(num_orientations);
  for (int k = 0; k < num_orientations; ++k) {
    for (int j = 0; j < 3; ++j) params->offsets[k][j] = at.offsets[k](j);
  }
  return true;
}

bool SetParameters(core::ModelType model,
                   const Eigen::Matrix3d& machine_from_probe,
                   const Eigen::Vector3d& sphere_center, double tip_radius,
                   const std::vector<Eigen::Vector3d>& offsets,
                   int num_orientations, Parameters* params) {
  CalibrationParameters at;
  at.frame().machine_from_probe = machine_from_probe;
  at.frame().tip_radius = tip_radius;
  at.sphere_center = sphere_center;
  at.offsets = offsets;
  return SetParameters(model, OrientationModel::kOffset, at, num_orientations,
                       params);
}

Eigen::VectorXd PackParameters(const Parameters& params, int num_model) {
  const UnknownLayout layout = LayoutOf(params, num_model);
  Eigen::VectorXd x(layout.size());
  int j = 0;
  for (const Parameters::Frame& frame : params.frames) {
    for (int i = 0; i < num_model; ++i) x(j++) = frame[i];
  }
  for (const double c : params.center) x(j++) = c;
  for (const double r : params.tip_radii) x(j++) = r;
  for (std::size_t k = 1; k < params.offsets.size(); ++k) {
    for (const double o : params.offsets[k]) x(j++) = o;
  }
  return x;
}

void UnpackParameters(const Eigen::VectorXd& x, int num_model,
                      Parameters* params) {
  int j = 0;
  for (Parameters::Frame& frame : params->frames) {
    for (int i = 0; i < num_model; ++i) frame[i] = x(j++);
  }
  for (double& c : params->center) c = x(j++);
  for (double& r : params->tip_radii) r = x(j++);
  for (std::size_t k = 1; k < params->offsets.size(); ++k) {
    for (double& o : params->offsets[k]) o = x(j++);
  }
}

bool ToCalibrationParameters(core::ModelType model,
                             OrientationModel orientations,
                             double sphere_radius,
                             const Parameters& params,
                             CalibrationParameters* out) {
  CalibrationParameters solved;
  solved.model = model;
  solved.orientation_model = orientations;
  solved.sphere_radius = sphere_radius;
  const int num_orientations =
      std::max(1, static_cast<int>(params.offsets.size()));
  solved.frames.assign(params.frames.size(), ProbeFrame());
  bool ok = true;
  for (std::size_t f = 0; f < params.frames.size(); ++f) {
    ProbeFrame& frame = solved.frames[f];
    const double* theta = params.frames[f].data();
    frame.model_parameters.assign(theta, theta + core::NumParameters(model));
    ok = ok &&
         core::MatrixFromParameters(model, theta, &frame.machine_from_probe) ==
             core::CoreStatus::kOk &&
         core::QuadraticFromParameters(model, theta, &frame.quadratic) ==
             core::CoreStatus::kOk &&
         core::UnitAxes(frame.machine_from_probe, &frame.unit_axes) ==
             core::CoreStatus::kOk;
    frame.tip_radius =
        params.tip_radii[params.tip_radii.size() == 1 ? 0 : f];
    ok = ok && std::isfinite(frame.tip_radius);
  }
  solved.sphere_center =
      Eigen::Vector3d(params.center[0], params.center[1], params.center[2]);
  solved.offsets.assign(num_orientations, Eigen::Vector3d::Zero());
  for (int k = 1; k < num_orientations; ++k) {
    solved.offsets[k] = Eigen::Vector3d(
        params.offsets[k][0], params.offsets[k][1], params.offsets[k][2]);
  }
  *out = std::move(solved);
  return ok;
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
