// Start values for the calibration (docs/method.md M8).
//
// Two candidate starts are built and the one with the smaller sum of squared
// residuals is used, so that a probe mounted in any orientation calibrates
// without a user-given matrix:
//  - identity: the paper's default X = (1,0,0), Y = (0,1,0);
//  - closed form: with the centre c fixed, the sphere equation
//      |s - c + A p|^2 = (R + r)^2
//    is linear in A and k = (R + r)^2 once |A p|^2 is taken from the
//    previous estimate:
//      (s - c)^T A p - k / 2 = (-|s - c|^2 - |A_prev p|^2) / 2.
//    Solved for the change from the previous A in the directions the data
//    determine (rotation is invisible on radial data, docs/physics.md P1, and
//    stays at its previous value), then c and r are refit from the
//    transformed points; eight rounds.
// Centre, tip radius and head offsets of either start come from geometric
// sphere fits of the transformed points s + A p.
#ifndef PROBECAL_SRC_CALIBRATION_INITIAL_GUESS_H_
#define PROBECAL_SRC_CALIBRATION_INITIAL_GUESS_H_

#include <Eigen/Core>
#include <optional>
#include <vector>

#include "probecal/calibration/calibration.h"
#include "probecal/dataset.h"
#include "probecal/status.h"

namespace probecal::internal {

struct StartValues {
  Eigen::Matrix3d machine_from_probe = Eigen::Matrix3d::Identity();
  Eigen::Vector3d sphere_center = Eigen::Vector3d::Zero();
  double tip_radius = 0.0;
  std::vector<Eigen::Vector3d> offsets;  // index = orientation, [0] = 0
  double sum_squared_residuals = 0.0;
  StartKind kind = StartKind::kIdentity;
};

// Centre, tip radius (unless given) and offsets for a fixed matrix A. With
// `near` (start values of the same data at a nearby A, whose sphere fits
// succeeded), the free-radius fits start from its spheres (RefineSphere).
Status FitCenterRadiusOffsets(const Dataset& dataset, int num_orientations,
                              const Eigen::Matrix3d& machine_from_probe,
                              double sphere_radius,
                              const std::optional<double>& tip_radius,
                              StartValues* start,
                              const StartValues* near = nullptr);

// The start the calibration uses (see the file comment).
Status ComputeStartValues(const Dataset& dataset, int num_orientations,
                          const CalibrationOptions& options,
                          StartValues* start);

// The start of any orientation model as calibration parameters (frames as
// `options.orientations` asks: with a frame per orientation, each
// orientation's start from its points alone, the center orientation 0's and
// the offsets those that put every orientation's sphere on it; the
// quadratic model starts with Q = 0); `kind` says how orientation 0's frame
// was found.
Status ComputeStartParameters(const Dataset& dataset, int num_orientations,
                              const CalibrationOptions& options,
                              CalibrationParameters* start, StartKind* kind);

// Probe readings are in mm (dataset.h), so each probe axis' gain |A e_j| is
// near 1; a matrix whose gains lie outside [1/5, 5] is a numerical artefact
// (e.g. the collapse of all tip centres onto the sphere centre), not a probe.
inline constexpr double kMinPlausibleGain = 0.2;
inline constexpr double kMaxPlausibleGain = 5.0;
bool IsPlausibleProbeMatrix(const Eigen::Matrix3d& machine_from_probe);

// Nearest matrix of the model's form (rigid: nearest rotation; paper5: X and Y
// from the first two columns, Y made orthogonal to X, Z = X x Y).
Eigen::Matrix3d ProjectToModel(core::ModelType model,
                               const Eigen::Matrix3d& matrix);

}  // namespace probecal::internal

#endif  // PROBECAL_SRC_CALIBRATION_INITIAL_GUESS_H_
