// The scan-design study: how well a scan plan can determine the probe frame
// and the tip radius, before anyone scans (docs/physics.md P1, P2, P4).
//
// For a truth and a plan, the study simulates the noise-free scan and takes
// the Cramer-Rao bound sigma^2 (J^T J)^-1 at the truth (CramerRaoBound in
// calibration.h): the best standard deviations any unbiased calibration of
// those points can reach with independent Gaussian residual noise sigma along
// the normal. A sweep over depths, tangential (friction) ratio, point count
// and latitude circles shows what it takes to determine the frame: more than
// one depth and a tangential deflection (P1), points off the great circles
// for the linear model (P1), and the sigma / (d_tangential sqrt(N)) scaling
// of the bound (P2).
//
// The study sits in the simulation folder but calls the calibration engine's
// bound (same library), so that the numbers are those a calibration of the
// simulated data would report.
#ifndef PROBECAL_SIMULATION_DESIGN_STUDY_H_
#define PROBECAL_SIMULATION_DESIGN_STUDY_H_

#include <cstddef>
#include <string>
#include <vector>

#include "probecal/calibration/calibration.h"
#include "probecal/core/probe_model.h"
#include "probecal/simulation/simulate.h"
#include "probecal/status.h"

namespace probecal {
namespace sim {

// Residual noise along the sphere normal, mm, from Gaussian noise of
// `scale_noise_mm` per machine axis on s and `probe_noise_mm` per probe axis
// on p. The residual moves by n . (ds + A dp) to first order, so its variance
// is sigma_s^2 + sigma_p^2 |A^T n|^2; for an orthonormal A (a rigid probe
// frame, or gains near 1) that is sigma_s^2 + sigma_p^2 at every point. The
// tangential components enter at second order, |dt|^2 / (2 (R + r)): 0.3 nm
// for the paper's 2 um + 2 um, far below the first-order 2.8 um. The paper's
// errors (docs/method.md M8, 2 um scale + 2 um probe): sqrt(2) * 2 um = 2.83 um.
double NoiseAlongNormal(double scale_noise_mm, double probe_noise_mm);

// A truth frame as `model`'s frame (its unit axes and model parameters; the
// parameters left empty where the matrix and Q are not of the model's form).
ProbeFrame ProbeFrameAtTruth(const TruthFrame& truth, core::ModelType model);

// The truth as `model`'s parameters with `orientations` (kOffset: the shared
// frame, orientation 0's; else one frame per orientation): the point a
// Cramer-Rao bound of simulated data is taken at (CramerRaoBound's `at`).
// The model parameters are left empty where the matrix (and Q) is not of the
// model's form (CramerRaoBound then refuses it).
CalibrationParameters ParametersAtTruth(
    const Truth& truth, core::ModelType model,
    OrientationModel orientations = OrientationModel::kOffset);

// Is an undetermined quantity a frame quantity ("matrix[..]" or "axes.*")?
bool IsFrameQuantity(const std::string& quantity);

// How well a plan determines a group of quantities.
enum class Determination {
  kDetermined,      // every sd below the threshold (CalibrationOptions)
  kAboveThreshold,  // observable, but some sd is above the threshold
  kRankDeficient,   // some quantity lies in a direction J does not see
};
const char* DeterminationName(Determination determination);

// The bound of one plan.
struct DesignBound {
  ScanPlan plan;
  core::ModelType model = core::ModelType::kRigid;
  OrientationModel orientations = OrientationModel::kOffset;
  double sigma_mm = 0.0;  // residual noise along the normal
  std::size_t num_points = 0;
  int num_unknowns = 0;
  int rank = 0;
  double condition_number = 0.0;  // of the column-scaled Jacobian
  // Largest bound sd of a unit-axis component (dimensionless: a small
  // rotation w moves unit axis e_j by w x e_j, so this is the sd of a rotation
  // angle about an axis perpendicular to e_j), and of a matrix entry.
  double unit_axes_sd = 0.0;
  double matrix_sd = 0.0;
  double quadratic_sd = 0.0;  // largest of a Q entry, mm^-1 (quadratic model)
  // Largest over the three axes of sqrt(sum_i sd(i, j)^2): the RMS angle by
  // which the direction of probe axis j is uncertain, rad.
  double axis_angle_sd = 0.0;
  double tip_radius_sd = 0.0;  // mm (the largest over the orientations)
  // Meaningful only where not rank deficient: in a rank-deficient direction
  // the bound is infinite and the sd above is that of the observable part.
  Determination frame = Determination::kDetermined;
  Determination tip_radius = Determination::kDetermined;
  std::vector<Undetermined> undetermined;  // as CramerRaoBound lists them
  CalibrationUncertainty bound;            // the full bound
};

// The bound of `plan` for `truth` (noise-free simulated points at the truth),
// `model` and residual noise `sigma_mm`. Quantities whose bound sd, as an
// effect on a point, exceeds `undetermined_threshold` mm are above threshold
// (IdentifiabilityOptions::undetermined_threshold, docs/physics.md P4).
Status EvaluateDesign(const Truth& truth, const ScanPlan& plan,
                      core::ModelType model, double sigma_mm,
                      double undetermined_threshold, DesignBound* out);
// The same with a frame per orientation (`orientations`, the truth's
// frames): the frame columns are then the worst over the orientations.
Status EvaluateDesign(const Truth& truth, const ScanPlan& plan,
                      core::ModelType model, OrientationModel orientations,
                      double sigma_mm, double undetermined_threshold,
                      DesignBound* out);

// A sweep: every combination of the lists (depth set, latitude set, friction
// ratio, points per circle), each plan otherwise `base` (great circles on or
// off, stem as given).
struct DesignSweep {
  core::ModelType model = core::ModelType::kRigid;
  OrientationModel orientations = OrientationModel::kOffset;
  // Residual noise along the normal, mm (default: the paper's 2 um scale +
  // 2 um probe noise, NoiseAlongNormal).
  double sigma_mm = NoiseAlongNormal(0.002, 0.002);
  std::vector<std::vector<double>> depth_sets = {{0.05}, {0.05, 0.3}};
  // Each entry a set of latitude elevations (degrees); {} = none.
  std::vector<std::vector<double>> latitude_sets = {{}, {30.0, 60.0}};
  std::vector<double> friction_ratios = {0.0, 0.1, 0.2, 0.4};
  std::vector<int> points_per_circle = {32, 128, 512};
  ScanPlan base = PaperPlan();
  double undetermined_threshold =
      IdentifiabilityOptions().undetermined_threshold;

  bool IsValid(std::string* error) const;
};

// Evaluates every plan of the sweep at `truth`, in the order depth set,
// latitude set, friction, points (innermost).
Status RunDesignSweep(const Truth& truth, const DesignSweep& sweep,
                      std::vector<DesignBound>* out);

// A markdown table of the bounds: one row per plan; sds in um and rad, with
// "undetermined" where the bound is infinite (rank deficient).
std::string FormatDesignTable(const std::vector<DesignBound>& bounds);

// Parses a comma-separated list of numbers ("0.05,0.3"); an empty string or
// "none" is the empty list. False on anything else.
bool ParseNumberList(const std::string& text, std::vector<double>* values);

}  // namespace sim
}  // namespace probecal

#endif  // PROBECAL_SIMULATION_DESIGN_STUDY_H_
