// The calibration's least-squares problem as Ceres sees it (docs/method.md
// M3, M4): the points sorted by head orientation, the parameter blocks of one
// solve and the residual blocks, loss and manifold built over them.
//
// Points are sorted so that each residual block (a batch of points,
// sphere_residual.h) has one orientation and so at most one offset block.
// The parameter blocks are, in the order the covariance counts them: the
// model's frame parameters, the sphere center, the tip radius and the offsets
// of orientations 1..K-1 (orientation 0 is the reference).
#ifndef PROBECAL_SRC_CALIBRATION_PROBLEM_H_
#define PROBECAL_SRC_CALIBRATION_PROBLEM_H_

#include <ceres/ceres.h>

#include <Eigen/Core>
#include <array>
#include <cstddef>
#include <vector>

#include "calibration/sphere_residual.h"
#include "probecal/calibration/calibration.h"
#include "probecal/core/probe_model.h"
#include "probecal/dataset.h"

namespace probecal::internal {

// The number of head orientations: the largest orientation index + 1.
int NumOrientations(const Dataset& dataset);

// The largest deflection |p| of the dataset, mm.
double MaxDeflection(const Dataset& dataset);

// Degrees of freedom: frame + center (3) + tip radius (1) + offsets.
int NumUnknowns(core::ModelType model, int num_orientations);

// Parameter storage of one solve; block order is the covariance's order.
struct Parameters {
  double model[core::kMaxModelParameters] = {};
  double center[3] = {};
  double tip_radius = 0.0;
  std::vector<std::array<double, 3>> offsets;  // [0] unused
};

// Fills `params` from a matrix of the model's form, the center, tip radius
// and the first `num_orientations` entries of `offsets`. False, with `params`
// unspecified, when the matrix is not of the model's form.
bool SetParameters(core::ModelType model,
                   const Eigen::Matrix3d& machine_from_probe,
                   const Eigen::Vector3d& sphere_center, double tip_radius,
                   const std::vector<Eigen::Vector3d>& offsets,
                   int num_orientations, Parameters* params);

// The parameter blocks as one vector: the first `num_model` model
// parameters, center, tip radius, offsets of orientations 1..K-1.
Eigen::VectorXd PackParameters(const Parameters& params, int num_model);

// The inverse of PackParameters; `params->offsets` keeps its size.
void UnpackParameters(const Eigen::VectorXd& x, int num_model,
                      Parameters* params);

// Points sorted by orientation (stable), so each batch has one offset. Data
// already in that order (one orientation, or scanned orientation by
// orientation) are used in place, not copied: at 10^6 points a copy is 48 MB.
struct SortedPoints {
  SortedPoints() = default;
  SortedPoints(const SortedPoints&) = delete;  // `scale` may point into it
  SortedPoints& operator=(const SortedPoints&) = delete;
  SortedPoints(SortedPoints&&) = default;
  SortedPoints& operator=(SortedPoints&&) = default;
  ~SortedPoints() = default;
  const Eigen::Vector3d* scale = nullptr;
  const Eigen::Vector3d* deflection = nullptr;
  std::vector<std::size_t> begin_of_orientation;  // size K + 1
  std::vector<Eigen::Vector3d> scale_copy, deflection_copy;
};

// `dataset`'s points sorted by orientation; the result may point into
// `dataset`, which must outlive it.
SortedPoints SortByOrientation(const Dataset& dataset, int num_orientations);

// The weights' variances of `noise` (an sd not given counts as 0), mm^2.
NoiseVariances NoiseVariancesOf(const NoiseOptions& noise);

// Adds the residual blocks of every point of `sorted` over the blocks of
// `params` to `problem`, with `options`' loss (one point a block then, as
// Ceres applies the loss per block; a loss needs its loss_scale set, without
// one the problem is plain least squares) and, for the rigid model, the
// quaternion manifold on the frame block. With options.noise given the
// residuals are weighted by their predicted sds (sphere_residual.h), so the
// cost is 1/2 chi^2, dimensionless. `sorted` and `params` must outlive
// `problem`.
void BuildProblem(const CalibrationOptions& options, const SortedPoints& sorted,
                  Parameters* params, ceres::Problem* problem);

// The same blocks returning |A^T u_i| (sphere_residual.h, kNormalGain), no
// loss: the cost is 1/2 sum |A^T u_i|^2, the probe noise's share of the
// residual variance per unit probe variance.
void BuildNormalGainProblem(const CalibrationOptions& options,
                            const SortedPoints& sorted, Parameters* params,
                            ceres::Problem* problem);

}  // namespace probecal::internal

#endif  // PROBECAL_SRC_CALIBRATION_PROBLEM_H_
