// The calibration's least-squares problem as Ceres sees it (docs/method.md
// M3, M4): the points sorted by head orientation, the parameter blocks of one
// solve and the residual blocks, loss and manifold built over them.
//
// Points are sorted so that each residual block (a batch of points,
// sphere_residual.h) has one orientation and so at most one offset block.
// The parameter blocks are, in the order the covariance counts them: the
// frames (the model's parameters: one shared, or one per orientation with
// OrientationModel kFrame and kTip), the sphere center, the tip radii (one
// shared, or one per orientation with kTip) and the offsets of orientations
// 1..K-1 (orientation 0 is the reference).
#ifndef PROBECAL_SRC_CALIBRATION_PROBLEM_H_
#define PROBECAL_SRC_CALIBRATION_PROBLEM_H_

#include <ceres/ceres.h>

#include <Eigen/Core>
#include <array>
#include <cstddef>
#include <string>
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

// How many frames and tip radii a problem has: 1 shared or one per
// orientation.
int NumFrames(OrientationModel orientations, int num_orientations);
int NumTipRadii(OrientationModel orientations, int num_orientations);

// Degrees of freedom: frames + center (3) + tip radii + offsets.
int NumUnknowns(core::ModelType model, OrientationModel orientations,
                int num_orientations);

// The columns of one problem's unknowns, in the order of the covariance and
// of PackParameters (`frame_size` per frame: the model's tangent size for
// the covariance, its parameter count for the packing).
struct UnknownLayout {
  int frame_size = 0;
  int num_frames = 1;
  int num_tip_radii = 1;
  int num_orientations = 1;
  int Frame(int f) const { return f * frame_size; }
  int Center() const { return num_frames * frame_size; }
  int TipRadius(int t) const { return Center() + 3 + t; }
  int Offset(int k) const {  // k >= 1
    return Center() + 3 + num_tip_radii + 3 * (k - 1);
  }
  int size() const { return Offset(num_orientations); }
};

// Parameter storage of one solve; block order is the covariance's order.
struct Parameters {
  using Frame = std::array<double, core::kMaxModelParameters>;
  std::vector<Frame> frames = std::vector<Frame>(1, Frame{});
  double center[3] = {};
  std::vector<double> tip_radii = std::vector<double>(1, 0.0);
  std::vector<std::array<double, 3>> offsets;  // [0] unused

  // Orientation k's blocks (the shared one when there is one).
  double* FrameOf(int k) {
    return frames[frames.size() == 1 ? 0 : static_cast<std::size_t>(k)]
        .data();
  }
  const double* FrameOf(int k) const {
    return frames[frames.size() == 1 ? 0 : static_cast<std::size_t>(k)]
        .data();
  }
  double* TipRadiusOf(int k) {
    return &tip_radii[tip_radii.size() == 1 ? 0 : static_cast<std::size_t>(k)];
  }
};

// The layout of `params` (frames of the model's `frame_size` columns).
UnknownLayout LayoutOf(const Parameters& params, int frame_size);

// Fills `params` from `at` (frames of the model's form: one shared or one
// per orientation, as `orientations` asks; the quadratic model's Q), its
// center, tip radii and the first `num_orientations` offsets. False, with
// `params` unspecified and `error` saying why, when a frame is not of the
// model's form or `at` has too few frames or offsets.
bool SetParameters(core::ModelType model, OrientationModel orientations,
                   const CalibrationParameters& at, int num_orientations,
                   Parameters* params, std::string* error = nullptr);

// The same for one shared frame A (Q = 0), the center, tip radius and the
// first `num_orientations` entries of `offsets`.
bool SetParameters(core::ModelType model,
                   const Eigen::Matrix3d& machine_from_probe,
                   const Eigen::Vector3d& sphere_center, double tip_radius,
                   const std::vector<Eigen::Vector3d>& offsets,
                   int num_orientations, Parameters* params);

// The parameter blocks as one vector, in UnknownLayout's order with the
// first `num_model` parameters of each frame.
Eigen::VectorXd PackParameters(const Parameters& params, int num_model);

// The inverse of PackParameters; `params` keeps its sizes.
void UnpackParameters(const Eigen::VectorXd& x, int num_model,
                      Parameters* params);

// The calibration `params` hold (frames, Q, radii, center, offsets) as
// CalibrationParameters of `model` and `orientations`; false when a frame's
// matrix or axes cannot be formed (a singular parameter set).
bool ToCalibrationParameters(core::ModelType model,
                             OrientationModel orientations,
                             double sphere_radius,
                             const Parameters& params,
                             CalibrationParameters* out);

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
// residual variance per unit probe variance (the quadratic model's Q m(p)
// is left out of the gain: it is second order in the deflection).
void BuildNormalGainProblem(const CalibrationOptions& options,
                            const SortedPoints& sorted, Parameters* params,
                            ceres::Problem* problem);

}  // namespace probecal::internal

#endif  // PROBECAL_SRC_CALIBRATION_PROBLEM_H_
