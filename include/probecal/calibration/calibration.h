// The calibration engine: the paper's least-squares problem (docs/method.md
// M1-M4) solved with Ceres, with a standard deviation for every reported
// quantity and the quantities the data do not determine named
// (docs/physics.md P1-P4).
//
// Unknowns: the model's frame parameters (paper5, rigid, linear), the sphere
// center c, the tip radius r, one offset per head orientation k >= 1
// (orientation 0 is the reference, docs/method.md M4). Known: the certified
// sphere radius R. Residual per point (docs/method.md M3):
//
//   e_i = | s_i + A p_i + offset[k_i] - c | - (R + r)
//
// This header is Ceres-free: Ceres stays inside src/calibration/.
#ifndef PROBECAL_CALIBRATION_CALIBRATION_H_
#define PROBECAL_CALIBRATION_CALIBRATION_H_

#include <Eigen/Core>
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "probecal/core/probe_model.h"
#include "probecal/dataset.h"
#include "probecal/optimizers/simplex_ga.h"
#include "probecal/status.h"

namespace probecal {

enum class LossType { kNone, kHuber, kCauchy };

// Parses "none" | "huber" | "cauchy"; false on anything else.
bool ParseLossType(const std::string& name, LossType* loss);
const char* LossTypeName(LossType loss);
// Parses "paper5" | "rigid" | "linear" | "quadratic"; false on anything else.
bool ParseModelType(const std::string& name, core::ModelType* model);

// What differs between head orientations (or stylus tips). In every mode one
// sphere center is shared and orientation 0 is the reference (offset 0).
enum class OrientationModel {
  kOffset,  // one frame and tip radius, a translation per orientation
            // (docs/method.md M4)
  kFrame,   // each orientation its own frame and offset, one tip radius
            // (an articulating head's angles with one stylus)
  kTip,     // each orientation its own frame, tip radius and offset (star
            // styli, stylus changes)
};
// Parses "offset" | "frame" | "tip"; false on anything else.
bool ParseOrientationModel(const std::string& name, OrientationModel* model);
const char* OrientationModelName(OrientationModel model);
// Whether each orientation has a frame (matrix) of its own / a tip radius.
inline bool HasFramePerOrientation(OrientationModel model) {
  return model != OrientationModel::kOffset;
}
inline bool HasTipPerOrientation(OrientationModel model) {
  return model == OrientationModel::kTip;
}

// Which minimiser solves the problem.
enum class SolverType {
  kCeres,      // Levenberg-Marquardt on all unknowns, autodiff Jacobians.
  kSimplexGa,  // The paper's hybrid Nelder-Mead / GA over the frame
               // parameters (docs/method.md M7); center, tip radius and offsets
               // from sphere fits of each trial frame.
};
bool ParseSolverType(const std::string& name, SolverType* solver);
const char* SolverTypeName(SolverType solver);

// The progressive-subset driver (docs/method.md M6): stage j uses 2^j points of
// each group, seeded by the previous stage; the last stage uses all points.
enum class ProgressiveOrder {
  kNone,    // One solve on all points.
  kPaper,   // The first 2^j points of each group, literally as M6.
  kSpread,  // Each stage spread evenly over its group (bit-reversed order).
};
bool ParseProgressiveOrder(const std::string& name, ProgressiveOrder* order);
const char* ProgressiveOrderName(ProgressiveOrder order);

// Where the solve starts from (reported in the summary).
enum class StartKind {
  kIdentity,    // The paper's default X = (1,0,0), Y = (0,1,0)
                // (docs/method.md M8).
  kUser,        // A matrix the user gave.
  kClosedForm,  // The linearised sphere equation solved for A (see
                // src/calibration/initial_guess.h).
};
const char* StartKindName(StartKind start);

// When Levenberg-Marquardt stops. The frame enters the residual at second
// order on radial data (docs/physics.md P1, P3), so the cost is quartic in
// the orientation error near the optimum and the gradient vanishes as its
// cube: gradient and function tolerances must be far below Ceres' defaults or
// the solve stops early.
struct StoppingOptions {
  int max_iterations = 1000;
  double function_tolerance = 1e-20;
  double gradient_tolerance = 1e-40;
  double parameter_tolerance = 1e-15;
  // Levenberg-Marquardt's first trust region (Ceres'
  // initial_trust_region_radius): its damping is 1/radius of the
  // column-scaled J^T J's unit diagonal. The start values are already close
  // (closed form, src/calibration/initial_guess.h), so the first steps should
  // be Gauss-Newton in every direction the data see: 1e8 damps only scaled
  // singular values below 1e-4, below what any usable scan plan gives (10-1000
  // condition, see IdentifiabilityOptions::rank_tolerance). Ceres' default 1e4
  // assumes a poor start and spends its first iterations growing the region.
  double initial_trust_region_radius = 1e8;
  // End the solve at the cost's rounding floor: once an undamped step's
  // predicted and actual change of the cost are both below the rounding
  // noise of the cost itself, Levenberg-Marquardt accepts or rejects steps by
  // rounding, and the tolerances above would wait until its trust region
  // collapses under parameter_tolerance, at the accuracy the double-precision
  // cost already had (docs/solvers.md, "The rounding floor";
  // src/calibration/stopping_rules.h). false: Ceres' rules alone.
  bool stop_at_rounding_floor = true;
  // Where Gauss-Newton converges linearly down a valley (each step half the
  // last, docs/physics.md P3's second-order frame), jump to the limit of that
  // geometric series and restart Ceres from there if the cost is lower
  // (src/calibration/stopping_rules.h, ValleyExtrapolation). Where the solve
  // converges is still decided by the tolerances. false: one plain solve.
  bool extrapolate_valleys = true;
};

// What counts as determined by the data (docs/physics.md P4).
struct IdentifiabilityOptions {
  // A quantity is undetermined when its standard deviation, as its effect on
  // a measured point (a matrix entry's sd times the largest |p|; the tip
  // radius', center's and offsets' as they are), exceeds this, mm.
  double undetermined_threshold = 1e-3;
  // Directions of the problem whose singular value, relative to the largest
  // of the column-scaled Jacobian, is below this are rank deficient. Good
  // scan plans give condition numbers of 10-1000; a frame direction seen 1e6
  // times more weakly than the tip radius is one that enters only at second
  // order (docs/physics.md P1), where the linearised covariance means nothing.
  double rank_tolerance = 1e-6;
};

// A point is an outlier when |e_i - median| exceeds `sigmas` robust standard
// deviations (1.4826 MAD) and also `min_residual` (mm; keeps rounding-level
// scatter of exact data from flagging points).
struct OutlierOptions {
  double sigmas = 5.0;
  double min_residual = 1e-4;
  // Refit without the flagged points: the estimates and their sds then come
  // from the inliers alone (every point keeps its residual).
  bool exclude = false;
};

// The measurement noise the user expects: 1 sigma per axis, mm, as machine
// and probe makers specify it. Given, each residual is weighted by its
// predicted standard deviation sqrt(scale^2 + probe^2 |A^T u_i|^2) (u_i the
// unit normal at the point; errors in variables) and the residuals are tested
// against it (docs/adequacy.md). The sds then come from the weighted problem,
// scaled by its chi^2 / dof: the noise's scale-to-probe ratio sets the
// weights, the data their level. Ceres solver only, without a robust loss;
// with the progressive driver every stage is weighted.
struct NoiseOptions {
  std::optional<double> scale;  // of the machine's scale readings s
  std::optional<double> probe;  // of the probe's deflection readings p
  bool given() const { return scale.has_value() || probe.has_value(); }
};

// The tests of whether the model fits the data (docs/adequacy.md).
struct AdequacyOptions {
  // Family-wise false-alarm probability on data that fit the model: each
  // check fails when its p-value is below alpha / (the number of checks run).
  double alpha = 1e-3;
};

struct CalibrationOptions {
  // The frame model (docs/method.md M2 for paper5).
  core::ModelType model = core::ModelType::kLinear;
  // What each head orientation has of its own.
  OrientationModel orientations = OrientationModel::kOffset;
  SolverType solver = SolverType::kCeres;
  ProgressiveOrder progressive = ProgressiveOrder::kNone;
  // The hybrid solver's own options (its step L is set per model by the
  // calibration: see src/calibration/simplex_ga_solver.h).
  SimplexGaOptions simplex_ga;
  // Certified radius R of the reference sphere, mm. Required (> 0).
  double sphere_radius = 0.0;
  // Start value of the tip radius, mm; unset: from a sphere fit of the data.
  std::optional<double> tip_radius;
  // Start matrix A (probe -> machine); unset: the better of the identity and
  // the closed-form estimate.
  std::optional<Eigen::Matrix3d> initial_matrix;
  // Robust loss on each point's residual, with its scale in mm; scale unset:
  // from the robust sigma (1.4826 MAD) of a first plain fit, 1.345 sigma for
  // Huber and 2.385 sigma for Cauchy (95% efficiency on Gaussian noise).
  LossType loss = LossType::kNone;
  std::optional<double> loss_scale;
  // Threads for Ceres' residual evaluation and for the covariance's normal
  // matrix.
  int num_threads = 1;
  StoppingOptions stopping;
  IdentifiabilityOptions identifiability;
  OutlierOptions outliers;
  NoiseOptions noise;
  AdequacyOptions adequacy;

  // Checks every option, the groups' included.
  bool IsValid(std::string* error) const;
};

struct ResidualStatistics {
  std::size_t count = 0;
  double rms = 0.0;      // mm
  double max_abs = 0.0;  // mm
  double form = 0.0;     // max - min, mm
  // sqrt(sum e^2 / (N - dof)) of the fit the covariance is scaled by, mm
  // (over the points the fit used: the inliers with OutlierOptions::exclude).
  // Noise-weighted, the covariance is scaled by the weighted residuals'
  // chi^2 / (N - dof) instead, and this stays the plain e_i's, mm. Under a
  // robust loss: Huber's equivalent K sqrt(sum psi^2 / (N - dof)) / mean psi'
  // (the covariance is the M-estimator's sandwich, docs/adequacy.md).
  double sigma = 0.0;
  // rms of the points not flagged as outliers, mm (= rms without outliers).
  double rms_inliers = 0.0;
};

enum class TerminationType { kConvergence, kNoConvergence, kFailure };
const char* TerminationTypeName(TerminationType type);

// One stage of the progressive driver.
struct StageSummary {
  std::size_t points = 0;
  int iterations = -1;   // Ceres iterations, or hybrid restarts
  int evaluations = -1;  // residual / objective evaluations
  double seconds = -1.0;
  double cost = -1.0;  // final 1/2 sum e_i^2 of the stage, mm^2
};

struct SolverSummary {
  SolverType solver = SolverType::kCeres;
  ProgressiveOrder progressive = ProgressiveOrder::kNone;
  std::vector<StageSummary> stages;  // empty without the progressive driver
  StartKind start = StartKind::kIdentity;
  TerminationType termination = TerminationType::kFailure;
  std::string message;
  int iterations = -1;
  int evaluations = -1;  // residual evaluations
  double seconds = -1.0;
  // 1/2 sum e_i^2, mm^2; noise-weighted: 1/2 sum (e_i / sigma_i)^2, no unit.
  double initial_cost = -1.0;
  double final_cost = -1.0;
  std::string ceres_report;  // Ceres' own FullReport, when Ceres ran
  // The robust loss as used: its scale, mm (0 without a loss), and whether
  // the scale came from the data (a first plain fit) rather than the options.
  LossType loss = LossType::kNone;
  double loss_scale = 0.0;
  bool loss_scale_from_data = false;
  // Points left out of the final fit (OutlierOptions::exclude).
  std::size_t excluded_points = 0;
  // Residuals weighted by their predicted sd (NoiseOptions given).
  bool noise_weighted = false;
  // The noise as given (CalibrationOptions::noise), for the record.
  NoiseOptions noise;

  // Convergence, or an iteration limit reached at a finite cost.
  bool IsSolutionUsable() const;
  std::string BriefReport() const;
  std::string FullReport() const;
};

// One quantity the data do not determine, and why.
struct Undetermined {
  // e.g. "matrix[0][1]", "quadratic[2][5]", "tip_radius", "frame"; with a
  // frame per orientation, orientation k's frame quantities are prefixed
  // "orientations[k]." (and the tip radius too in kTip mode).
  std::string quantity;
  std::string reason;
  int orientation = -1;  // the orientation it belongs to, -1: shared
};

// One probe frame and stylus tip: what maps a deflection into the machine
// frame (tip_in_machine = scale + machine_from_probe * deflection + offset).
// With the quadratic model the deflection's effect is A p + Q m(p)
// (core::QuadraticTermsOf); Q is zero for the other models.
struct ProbeFrame {
  Eigen::Matrix3d machine_from_probe = Eigen::Matrix3d::Identity();
  Eigen::Matrix3d unit_axes = Eigen::Matrix3d::Identity();  // columns
  Eigen::Matrix<double, 3, 6> quadratic =
      Eigen::Matrix<double, 3, 6>::Zero();  // mm^-1
  std::vector<double> model_parameters;
  double tip_radius = 0.0;  // mm
};

// What was estimated (or, for the Cramer-Rao bound and the simulator, the
// truth).
struct CalibrationParameters {
  core::ModelType model = core::ModelType::kLinear;
  // kOffset: `frames` has one entry, shared; else one per orientation.
  OrientationModel orientation_model = OrientationModel::kOffset;
  double sphere_radius = 0.0;  // certified R, mm (given)
  Eigen::Vector3d sphere_center = Eigen::Vector3d::Zero();
  // One frame shared by every head orientation (size 1, kOffset), or one per
  // orientation (kFrame: the tip radii all equal; kTip); FrameOf() hides
  // which.
  std::vector<ProbeFrame> frames = std::vector<ProbeFrame>(1);
  std::vector<Eigen::Vector3d> offsets;  // index = orientation, [0] = 0

  // The frame of `orientation`: frames[0] when shared.
  const ProbeFrame& FrameOf(int orientation) const {
    return frames.size() == 1 ? frames[0]
                              : frames[static_cast<std::size_t>(orientation)];
  }
  // Orientation 0's frame (the reference).
  ProbeFrame& frame() { return frames[0]; }
  const ProbeFrame& frame() const { return frames[0]; }
};

// The standard deviations of one ProbeFrame.
struct FrameUncertainty {
  Eigen::Matrix3d matrix_sd = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d unit_axes_sd = Eigen::Matrix3d::Zero();
  Eigen::Matrix<double, 3, 6> quadratic_sd =
      Eigen::Matrix<double, 3, 6>::Zero();  // quadratic model only
  double tip_radius_sd = 0.0;  // mm (kFrame: the shared radius' in each)
};

// How well the parameters are known: 1 sigma standard deviations (from the
// covariance at the parameters) and identifiability.
struct CalibrationUncertainty {
  std::vector<FrameUncertainty> frames =
      std::vector<FrameUncertainty>(1);  // as CalibrationParameters::frames
  Eigen::Vector3d sphere_center_sd = Eigen::Vector3d::Zero();
  std::vector<Eigen::Vector3d> offsets_sd;  // index = orientation
  int num_unknowns = 0;  // degrees of freedom of the problem
  int rank = 0;
  double condition_number = 0.0;  // of the column-scaled Jacobian
  bool determined = false;
  std::vector<Undetermined> undetermined;

  // Orientation 0's frame (the reference).
  FrameUncertainty& frame() { return frames[0]; }
  const FrameUncertainty& frame() const { return frames[0]; }
};

// The residuals of one part of the data: one orientation, one group or one
// band of deflection depths.
struct ResidualBreakdown {
  int id = 0;              // orientation or group id; depth: the band's index
  double depth_min = 0.0;  // |p| range of the points, mm
  double depth_max = 0.0;
  std::size_t count = 0;
  double mean = 0.0;  // mm
  double rms = 0.0;   // mm
  double se = 0.0;    // standard error of the mean, mm
};

// One test of the model against the data.
struct AdequacyCheck {
  std::string check;   // e.g. "depth_means", "serial_correlation"
  std::string detail;  // what was tested; on failure the likely cause and
                       // the remedy
  double statistic = 0.0;
  double p_value = 1.0;
  bool failed = false;
};

// Whether the model fits the data (docs/adequacy.md): the residuals broken
// down by orientation, depth and group, and the checks on them.
struct ModelAdequacy {
  bool adequate = true;                     // no check failed
  double p_threshold = 0.0;                 // alpha / checks run
  std::vector<AdequacyCheck> checks;        // every check run
  std::vector<AdequacyCheck> inadequacies;  // the failed ones
  std::vector<ResidualBreakdown> by_orientation;
  std::vector<ResidualBreakdown> by_depth;
  std::vector<ResidualBreakdown> by_group;
};

// `--model auto`: the candidates fitted and the one chosen (model_selection.h).
struct ModelCandidate {
  core::ModelType model = core::ModelType::kLinear;
  OrientationModel orientations = OrientationModel::kOffset;
  int unknowns = 0;
  double sigma = 0.0;      // residual sigma of its fit, mm
  double criterion = 0.0;  // the selection criterion's value (see below)
  bool adequate = false;   // every adequacy check passed
  bool determined = false;
  bool solved = false;     // the fit succeeded (else `message` says why)
  std::string message;
};

struct ModelSelection {
  bool used = false;      // --model auto was asked for
  std::string criterion;  // how the choice was made, in words
  std::vector<ModelCandidate> candidates;
  int chosen = -1;  // index into candidates
};

struct CalibrationResult {
  CalibrationParameters parameters;
  CalibrationUncertainty uncertainty;
  ResidualStatistics residuals;
  std::vector<double> point_residuals;  // e_i, mm, dataset order
  std::vector<std::size_t> outliers;    // point indices
  double max_deflection = 0.0;          // max |p| in the data, mm
  ModelAdequacy adequacy;
  // Without NoiseOptions: the largest bias of a frame quantity that
  // probe-reading noise would cause, in its sds, were all the residual noise
  // the probe's (plain least squares shrinks the matrix; docs/adequacy.md).
  // Above about 1 the noise should be given. 0 when the noise is given.
  // The largest over the matrix entries and the tip radius of |bias| / sd,
  // bias = the first-order shift -(J^T J)^+ grad(1/2 q^2 sum |A^T u_i|^2)
  // with q^2 = sigma^2 N / sum |A^T u_i|^2; it grows as q sqrt(N).
  double probe_noise_bias_sd = 0.0;
  ModelSelection model_selection;
  SolverSummary summary;
};

// Checks the dataset against the options before any solving: enough points
// for the unknowns, every orientation populated, deflections not all zero,
// points not coincident or coplanar, all values finite, and data a probe can
// give: deflections within a probe's range, scale readings on a sphere of
// radius R + r (docs/plausibility.md; the message names the likely cause:
// micrometres, inches, swapped columns).
Status ValidateCalibrationInput(const Dataset& dataset,
                                const CalibrationOptions& options);

// Calibrates. On a non-OK status `result` holds no calibration to use (the
// summary says what happened where a solve ran). A solution that cannot be a
// probe's (gains far from 1, a tip radius above R, an offset beyond any
// head's reach: docs/plausibility.md) is refused with kNumericalError.
Status Calibrate(const Dataset& dataset, const CalibrationOptions& options,
                 CalibrationResult* result);

// The Cramer-Rao bound (docs/physics.md P2): for the dataset's points, the
// options' model and sphere radius, the parameters `at` (a calibration or the
// simulation truth: the frame's machine_from_probe, which must be of the
// model's form, and tip_radius, sphere_center, offsets) and independent
// Gaussian residual noise `sigma` (mm), fills `bound` with the standard
// deviations of sigma^2 (J^T J)^-1 at `at`, its rank, condition number and
// the quantities in rank-deficient directions (or above the undetermined
// threshold). With options.noise given the bound is the weighted problem's,
// sigma^2 (J^T W J)^-1, W = diag(1 / sigma_i^2) with each residual's sd
// sigma_i from the noise at `at` (NoiseOptions): `sigma` is then a factor on
// those sds, 1 for the noise as given.
Status CramerRaoBound(const Dataset& dataset, const CalibrationOptions& options,
                      const CalibrationParameters& at, double sigma,
                      CalibrationUncertainty* bound);

}  // namespace probecal

#endif  // PROBECAL_CALIBRATION_CALIBRATION_H_
