// The Ceres solve, covariance and identifiability (physics.md P2, P4).
#include <ceres/ceres.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iterator>
#include <limits>
#include <memory>
#include <numeric>
#include <optional>
#include <string>
#include <thread>
#include <unordered_map>

#include "calibration/initial_guess.h"
#include "calibration/progressive.h"
#include "calibration/simplex_ga_solver.h"
#include "calibration/sphere_residual.h"
#include "probecal/calibration/calibration.h"
#include "probecal/calibration/evaluate.h"
#include "probecal/core/apply.h"
#include "probecal/core/probe_model.h"

namespace probecal {
namespace {

int NumOrientations(const Dataset& dataset) {
  int max_k = -1;
  for (int k : dataset.orientation) max_k = std::max(max_k, k);
  return max_k + 1;
}

// Degrees of freedom: frame + centre (3) + tip radius (1) + offsets.
int NumUnknowns(core::ModelType model, int num_orientations) {
  return core::DegreesOfFreedom(model) + 4 + 3 * (num_orientations - 1);
}

std::string Format(const char* fmt, double value) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, fmt, value);
  return buffer;
}

// Parameter storage of one solve; block order is the covariance's order.
struct Parameters {
  double model[core::kMaxModelParameters] = {};
  double center[3] = {};
  double tip_radius = 0.0;
  std::vector<std::array<double, 3>> offsets;  // [0] unused
};

// Adds the residual blocks of every point, batched per orientation.
template <typename Model>
void AddResidualBlocks(const Eigen::Vector3d* scale,
                       const Eigen::Vector3d* deflection,
                       const std::vector<std::size_t>& begin_of_orientation,
                       double sphere_radius, ceres::LossFunction* loss,
                       Parameters* params, ceres::Problem* problem) {
  const int batch =
      loss == nullptr ? internal::SphereRadiusResidual<Model, false>::kMaxBatch
                      : 1;
  const int num_orientations =
      static_cast<int>(begin_of_orientation.size()) - 1;
  for (int k = 0; k < num_orientations; ++k) {
    for (std::size_t i = begin_of_orientation[k];
         i < begin_of_orientation[k + 1]; i += batch) {
      const int count = static_cast<int>(
          std::min<std::size_t>(batch, begin_of_orientation[k + 1] - i));
      if (k == 0) {
        problem->AddResidualBlock(
            internal::SphereRadiusResidual<Model, false>::Create(
                &scale[i], &deflection[i], count, sphere_radius),
            loss, params->model, params->center, &params->tip_radius);
      } else {
        problem->AddResidualBlock(
            internal::SphereRadiusResidual<Model, true>::Create(
                &scale[i], &deflection[i], count, sphere_radius),
            loss, params->model, params->center, &params->tip_radius,
            params->offsets[k].data());
      }
    }
  }
}

// d A_rc / d(model parameters) and d unit_axes / d(model parameters) through
// the core's templates with Jets (no second implementation of the model).
template <typename Model>
void ModelGradients(const double* theta,
                    Eigen::Matrix<double, 9, Eigen::Dynamic>* d_matrix,
                    Eigen::Matrix<double, 9, Eigen::Dynamic>* d_axes) {
  constexpr int kN = Model::kNumParameters;
  using Jet = ceres::Jet<double, kN>;
  Jet jets[kN];
  for (int i = 0; i < kN; ++i) jets[i] = Jet(theta[i], i);
  core::Matrix3<Jet> a, axes;
  Model::MatrixFromParameters(jets, &a);
  core::UnitAxes(a, &axes);
  d_matrix->setZero(9, kN);
  d_axes->setZero(9, kN);
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) {
      for (int i = 0; i < kN; ++i) {
        (*d_matrix)(3 * r + c, i) = a(r, c).v[i];
        (*d_axes)(3 * r + c, i) = axes(r, c).v[i];
      }
    }
  }
}

void ModelGradients(core::ModelType model, const double* theta,
                    Eigen::Matrix<double, 9, Eigen::Dynamic>* d_matrix,
                    Eigen::Matrix<double, 9, Eigen::Dynamic>* d_axes) {
  switch (model) {
    case core::ModelType::kPaper5:
      return ModelGradients<core::Paper5Model>(theta, d_matrix, d_axes);
    case core::ModelType::kRigid:
      return ModelGradients<core::RigidModel>(theta, d_matrix, d_axes);
    case core::ModelType::kLinear:
      return ModelGradients<core::LinearModel>(theta, d_matrix, d_axes);
  }
}

// A quantity lies in a rank-deficient direction when a step along it that
// moves the points by 1 mm (scaled units) moves the quantity's effect on a
// point by more than this (mm): far above the eigenvector rounding (~1e-12)
// and far below any physical effect.
constexpr double kNullDirectionTolerance = 1e-6;

const char* kMatrixNames[9] = {"matrix[0][0]", "matrix[0][1]", "matrix[0][2]",
                               "matrix[1][0]", "matrix[1][1]", "matrix[1][2]",
                               "matrix[2][0]", "matrix[2][1]", "matrix[2][2]"};

// Points sorted by orientation (stable), so each batch has one offset. Data
// already in that order (one orientation, or scanned orientation by
// orientation) are used in place: at 10^6 points the copy is 48 MB.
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

// The residual blocks, loss and manifold of the problem (method.md M3).
void BuildProblem(const CalibrationOptions& options, const SortedPoints& sorted,
                  Parameters* params, ceres::Problem* problem) {
  ceres::LossFunction* loss = nullptr;
  if (options.loss == LossType::kHuber) {
    loss = new ceres::HuberLoss(options.loss_scale);
  } else if (options.loss == LossType::kCauchy) {
    loss = new ceres::CauchyLoss(options.loss_scale);
  }
  switch (options.model) {
    case core::ModelType::kPaper5:
      AddResidualBlocks<core::Paper5Model>(
          sorted.scale, sorted.deflection, sorted.begin_of_orientation,
          options.sphere_radius, loss, params, problem);
      break;
    case core::ModelType::kRigid:
      AddResidualBlocks<core::RigidModel>(
          sorted.scale, sorted.deflection, sorted.begin_of_orientation,
          options.sphere_radius, loss, params, problem);
      problem->SetManifold(params->model, new ceres::QuaternionManifold);
      break;
    case core::ModelType::kLinear:
      AddResidualBlocks<core::LinearModel>(
          sorted.scale, sorted.deflection, sorted.begin_of_orientation,
          options.sphere_radius, loss, params, problem);
      break;
  }
}

// Ends the solve where the cost can no longer tell a step from rounding
// (docs/solvers.md, "The rounding floor"). Computing e_i = |s + A p + o - c|
// - (R + r) in double rounds it by about u m_i, u = 2^-53, m_i = |s + o| +
// 2 (R + r): the tip coordinates, then the operations on |v|. (At the
// paper's exact data the residuals left at the floor are 36 u, m_i is 90 u.)
// These errors are independent from point to point, so the computed cost
// 1/2 sum e_i^2 carries a rounding noise of about
//   noise(C) = u sqrt(2 C mean(m^2)) + u^2 sqrt(sum m_i^4).
// A step whose predicted decrease and actual change are both below that,
// sized by at least the first trust region (an undamped step, not one
// Levenberg-Marquardt shrank after rejections), is accepted or rejected by
// rounding: what the solver does after it, the cost cannot verify. Ceres'
// own rules go on until the trust region collapses under the parameter
// tolerance, 10 to 20 iterations later at the same accuracy (measured:
// docs/performance.md).
// The magnitudes m_i of the points at the start values: mean(m^2) and
// sum m_i^4.
struct RoundingMagnitudes {
  double mean_m2 = 0.0;
  double sum_m4 = 0.0;

  double Noise(double cost) const {
    constexpr double kU = 0.5 * std::numeric_limits<double>::epsilon();
    return kU * std::sqrt(2.0 * std::max(cost, 0.0) * mean_m2) +
           kU * kU * std::sqrt(sum_m4);
  }
};

class RoundingFloorCallback : public ceres::IterationCallback {
 public:
  RoundingFloorCallback(const RoundingMagnitudes& magnitudes,
                        double initial_radius)
      : magnitudes_(magnitudes),
        radius_(initial_radius),
        min_radius_(initial_radius) {}

  ceres::CallbackReturnType operator()(
      const ceres::IterationSummary& summary) override {
    const double step_radius = radius_;  // the radius this step was sized by
    radius_ = summary.trust_region_radius;
    if (summary.iteration == 0 || !summary.step_is_valid ||
        summary.relative_decrease == 0.0) {
      return ceres::SOLVER_CONTINUE;
    }
    const double noise = magnitudes_.Noise(summary.cost);
    const double predicted = summary.cost_change / summary.relative_decrease;
    if (step_radius >= min_radius_ && std::abs(summary.cost_change) <= noise &&
        std::abs(predicted) <= noise) {
      message_ = "Converged at the cost's rounding floor: the last step " +
                 Format("changed the cost by %.2e", summary.cost_change) +
                 Format(" mm^2 (predicted %.2e)", predicted) +
                 Format(", within its rounding noise %.2e.", noise);
      return ceres::SOLVER_TERMINATE_SUCCESSFULLY;
    }
    return ceres::SOLVER_CONTINUE;
  }

  bool reached() const { return !message_.empty(); }
  const std::string& Message() const { return message_; }

 private:
  RoundingMagnitudes magnitudes_;
  double radius_;
  double min_radius_;
  std::string message_;  // set when the floor ended the solve
};

// RoundingMagnitudes of the points at the start values.
RoundingMagnitudes MagnitudesAtStart(const SortedPoints& sorted,
                                     const internal::StartValues& start,
                                     double sphere_radius) {
  const double radius = 2.0 * (sphere_radius + std::abs(start.tip_radius));
  double sum_m2 = 0.0, sum_m4 = 0.0;
  const std::size_t n = sorted.begin_of_orientation.back();
  for (std::size_t k = 0; k + 1 < sorted.begin_of_orientation.size(); ++k) {
    const Eigen::Vector3d offset =
        k == 0 ? Eigen::Vector3d::Zero() : start.offsets[k];
    for (std::size_t i = sorted.begin_of_orientation[k];
         i < sorted.begin_of_orientation[k + 1]; ++i) {
      const double m = (sorted.scale[i] + offset).norm() + radius;
      const double m2 = m * m;
      sum_m2 += m2;
      sum_m4 += m2 * m2;
    }
  }
  return RoundingMagnitudes{sum_m2 / static_cast<double>(n), sum_m4};
}

// The parameter blocks as one vector: model, centre, tip radius, offsets of
// orientations 1..K-1.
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

// Down a valley, Gauss-Newton converges linearly: where the frame enters
// the residual only at second order (physics.md P3), the Jacobian of exact
// data is singular at the optimum and each step covers half the remaining
// distance, x_{k+1} - x* = (x_k - x*) / 2 + O(|x_k - x*|^2) (17 iterations
// from the closed-form start on the paper's data, docs/solvers.md). When
// three successive accepted steps are parallel and shrink by the same ratio
// rho, the rest of that geometric series, s rho / (1 - rho), is taken in one
// jump (Aitken's delta-squared, as extrapolated Newton methods do at
// singular roots). The solve stops there; CalibrateOnce restarts it from the
// jump if that lowers the cost, so Ceres' rules, unchanged, decide where it
// converges.
class ValleyExtrapolation : public ceres::IterationCallback {
 public:
  // Steps within 2.6 degrees of each other, ratios within 2%.
  static constexpr double kMinCosine = 0.999;
  static constexpr double kRatioAgreement = 0.02;
  // How far the jump may land from the iterates' limit: 1e-7 in the raw
  // parameters (axis components and gains, mm for lengths), a tenth of the
  // 1e-6 the paper's exact data must reach. A jump taken earlier, while the
  // ratio still drifts, lands elsewhere on a valley the cost cannot see
  // (paper5's, docs/results.md: 2e-5 off, measured) and stays there.
  static constexpr double kMaxJumpUncertainty = 1e-7;

  ValleyExtrapolation(const Parameters* params, int num_model)
      : params_(params), num_model_(num_model) {}

  ceres::CallbackReturnType operator()(
      const ceres::IterationSummary& summary) override {
    if (summary.iteration > 0 && !summary.step_is_successful) {
      return ceres::SOLVER_CONTINUE;
    }
    // Solver::Options::update_state_every_iteration: params_ holds x_k.
    for (int i = 0; i < 3; ++i) iterates_[i].swap(iterates_[i + 1]);
    iterates_[3] = PackParameters(*params_, num_model_);
    if (++count_ < 4) return ceres::SOLVER_CONTINUE;
    const Eigen::VectorXd s1 = iterates_[1] - iterates_[0];
    const Eigen::VectorXd s2 = iterates_[2] - iterates_[1];
    const Eigen::VectorXd s3 = iterates_[3] - iterates_[2];
    const double n1 = s1.norm(), n2 = s2.norm(), n3 = s3.norm();
    if (!(n1 > 0.0 && n2 > 0.0 && n3 > 0.0)) return ceres::SOLVER_CONTINUE;
    const double rho1 = n2 / n1, rho = n3 / n2;
    // The jump s rho / (1 - rho) moves by s d(rho) / (1 - rho)^2 when rho
    // changes by d(rho): with d(rho) = |rho - rho1|, that is how far the jump
    // may land from where the iterates converge.
    const double uncertainty =
        n3 * std::abs(rho - rho1) / ((1.0 - rho) * (1.0 - rho));
    if (s1.dot(s2) > kMinCosine * n1 * n2 &&
        s2.dot(s3) > kMinCosine * n2 * n3 && rho > 0.1 && rho < 0.9 &&
        std::abs(rho - rho1) <= kRatioAgreement * rho &&
        uncertainty <= kMaxJumpUncertainty) {
      jump_ = s3 * (rho / (1.0 - rho));
      return ceres::SOLVER_TERMINATE_SUCCESSFULLY;
    }
    return ceres::SOLVER_CONTINUE;
  }

  // The extrapolation, empty unless the solve stopped for it.
  const Eigen::VectorXd& jump() const { return jump_; }

 private:
  const Parameters* params_;
  int num_model_;
  Eigen::VectorXd iterates_[4];
  int count_ = 0;
  Eigen::VectorXd jump_;
};

// Levenberg-Marquardt from the start in `params` (method.md M3), with the
// rounding-floor stop and the valley extrapolation; fills the solver fields
// of `summary`.
void SolveWithCeres(const CalibrationOptions& options,
                    const SortedPoints& sorted,
                    const internal::StartValues& start, Parameters* params,
                    ceres::Problem* problem, SolverSummary* summary) {
  ceres::Solver::Options solver_options;
  // The normal equations: one O(N p^2) product and a p x p Cholesky per
  // step, where QR's Householder sweep costs twice that (0.87 of 1.25 s at
  // 100,000 points). Squaring the condition number costs no accuracy here:
  // the step only has to be accurate enough for the iteration to contract,
  // while the optimum is where the gradient J^T e, evaluated in double,
  // vanishes. Measured on the paper's exact data (cond up to 2e7, where the
  // frame enters at second order, physics.md P3): the same axis errors as
  // with DENSE_QR (rigid 1.2e-7 to 2.0e-7, paper5 1.9e-3 to 5e-5, the
  // fourth-order valley of docs/results.md) and the same iteration counts.
  solver_options.linear_solver_type = ceres::DENSE_NORMAL_CHOLESKY;
  solver_options.function_tolerance = options.function_tolerance;
  solver_options.gradient_tolerance = options.gradient_tolerance;
  solver_options.parameter_tolerance = options.parameter_tolerance;
  solver_options.initial_trust_region_radius =
      options.initial_trust_region_radius;
  solver_options.num_threads = options.num_threads;
  solver_options.logging_type = ceres::SILENT;
  // Down a valley: solve, jump, solve again (ValleyExtrapolation), at most
  // kMaxJumps times; each restart costs one Jacobian evaluation.
  constexpr int kMaxJumps = 4;
  const int num_model = core::NumParameters(options.model);
  bool may_jump = options.extrapolate_valleys;
  int jumps = 0;
  summary->solver = "ceres";
  summary->iterations = 0;
  summary->evaluations = 0;
  // An O(N) pass: only where the floor rule uses it.
  const RoundingMagnitudes magnitudes =
      options.stop_at_rounding_floor
          ? MagnitudesAtStart(sorted, start, options.sphere_radius)
          : RoundingMagnitudes{};
  ceres::Solver::Summary ceres_summary;
  for (int solve = 0;; ++solve) {
    RoundingFloorCallback floor(magnitudes,
                                options.initial_trust_region_radius);
    // The restarts share one iteration budget.
    solver_options.max_num_iterations =
        std::max(options.max_iterations - summary->iterations, 0);
    ValleyExtrapolation valley(params, num_model);
    solver_options.callbacks.clear();
    if (options.stop_at_rounding_floor) {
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

// Where a parameter block's columns sit in the tangent-space Jacobian.
struct BlockColumns {
  const double* block;
  int first_column;
  int ambient_size;  // as Ceres stores it (the quaternion: 4)
  int tangent_size;  // as the covariance counts it (the quaternion: 3)
};

// The covariance pass evaluates the residual blocks itself: no Jacobian of
// the whole problem is ever stored (at 10^6 points that copy was 312 B a
// point, docs/performance.md). A robust loss enters as Ceres' solver sees
// it: with rho'' <= 0 (Huber, Cauchy) the corrected Jacobian is
// sqrt(rho') J (Triggs et al., "Bundle adjustment - a modern synthesis",
// section 4.3; the loss blocks hold one residual, sphere_residual.h).
using ColumnMap = std::unordered_map<const double*, const BlockColumns*>;

// The residual blocks [begin, end) of `residual_blocks` into `jtj` (its lower
// and upper triangles partly filled: the caller folds them) and `cost`.
void AccumulateResidualBlocks(
    const ceres::Problem& problem,
    const std::vector<ceres::ResidualBlockId>& residual_blocks,
    std::size_t begin, std::size_t end, const ColumnMap& column_of,
    const Eigen::Matrix<double, 4, 3, Eigen::RowMajor>& plus_jacobian, int p,
    Eigen::MatrixXd* jtj, double* cost) {
  using RowMajorMatrix =
      Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  jtj->setZero(p, p);
  *cost = 0.0;
  std::vector<double*> parameter_blocks;
  std::vector<const BlockColumns*> where;
  std::vector<int> local_column;
  std::vector<RowMajorMatrix> block_jacobians;
  std::vector<double*> jacobian_pointers;
  Eigen::VectorXd residuals;
  Eigen::MatrixXd local;  // the block's tangent Jacobian, blocks side by side
  Eigen::MatrixXd local_jtj;
  for (std::size_t r = begin; r < end; ++r) {
    const ceres::ResidualBlockId id = residual_blocks[r];
    const ceres::CostFunction* cost_function =
        problem.GetCostFunctionForResidualBlock(id);
    problem.GetParameterBlocksForResidualBlock(id, &parameter_blocks);
    const int m = cost_function->num_residuals();
    const int num_blocks = static_cast<int>(parameter_blocks.size());
    where.resize(num_blocks);
    local_column.resize(num_blocks);
    block_jacobians.resize(num_blocks);
    jacobian_pointers.resize(num_blocks);
    int local_columns = 0;
    for (int b = 0; b < num_blocks; ++b) {
      where[b] = column_of.at(parameter_blocks[b]);  // every block is listed
      block_jacobians[b].resize(m, where[b]->ambient_size);
      jacobian_pointers[b] = block_jacobians[b].data();
      local_column[b] = local_columns;
      local_columns += where[b]->tangent_size;
    }
    residuals.resize(m);
    cost_function->Evaluate(parameter_blocks.data(), residuals.data(),
                            jacobian_pointers.data());
    local.resize(m, local_columns);
    for (int b = 0; b < num_blocks; ++b) {
      if (where[b]->ambient_size != where[b]->tangent_size) {
        local.middleCols(local_column[b], 3) =
            block_jacobians[b] * plus_jacobian;  // the quaternion
      } else {
        local.middleCols(local_column[b], where[b]->tangent_size) =
            block_jacobians[b];
      }
    }
    const double squared_norm = residuals.squaredNorm();
    const ceres::LossFunction* loss =
        problem.GetLossFunctionForResidualBlock(id);
    if (loss == nullptr) {
      *cost += 0.5 * squared_norm;
    } else {
      double rho[3];
      loss->Evaluate(squared_norm, rho);
      *cost += 0.5 * rho[0];
      const double sqrt_rho1 = std::sqrt(rho[1]);
      if (squared_norm == 0.0 || rho[2] <= 0.0) {
        local *= sqrt_rho1;
      } else {
        const double alpha =
            1.0 - std::sqrt(1.0 + 2.0 * squared_norm * rho[2] / rho[1]);
        local = sqrt_rho1 * (local - (alpha / squared_norm) * residuals *
                                         (residuals.transpose() * local));
      }
    }
    local_jtj.setZero(local_columns, local_columns);
    local_jtj.selfadjointView<Eigen::Lower>().rankUpdate(local.transpose());
    // Each entry of the local lower triangle lands at one global position,
    // above or below the diagonal; AccumulateNormalMatrix folds them.
    for (int b = 0; b < num_blocks; ++b) {
      for (int d = 0; d <= b; ++d) {
        for (int i = 0; i < where[b]->tangent_size; ++i) {
          for (int j = 0; j < where[d]->tangent_size; ++j) {
            const int li = local_column[b] + i;
            const int lj = local_column[d] + j;
            if (lj > li) continue;
            (*jtj)(where[b]->first_column + i, where[d]->first_column + j) +=
                local_jtj(li, lj);
          }
        }
      }
    }
  }
}

// J^T J (tangent space, `p` columns) and the cost 1/2 sum rho(e^2) at the
// problem's current parameters, one residual block at a time, on
// `num_threads` threads whose sums are added in a fixed order (the result
// does not depend on the scheduling).
void AccumulateNormalMatrix(
    const ceres::Problem& problem, const std::vector<BlockColumns>& columns,
    const Eigen::Matrix<double, 4, 3, Eigen::RowMajor>& plus_jacobian, int p,
    int num_threads, Eigen::MatrixXd* jtj, double* cost) {
  ColumnMap column_of;
  for (const BlockColumns& c : columns) column_of[c.block] = &c;
  std::vector<ceres::ResidualBlockId> residual_blocks;
  problem.GetResidualBlocks(&residual_blocks);
  const std::size_t num_blocks = residual_blocks.size();
  const int parts = static_cast<int>(std::max<std::size_t>(
      1, std::min<std::size_t>(num_threads, num_blocks / 64)));
  std::vector<Eigen::MatrixXd> part_jtj(parts);
  std::vector<double> part_cost(parts, 0.0);
  auto run = [&](int t) {
    AccumulateResidualBlocks(problem, residual_blocks, num_blocks * t / parts,
                             num_blocks * (t + 1) / parts, column_of,
                             plus_jacobian, p, &part_jtj[t], &part_cost[t]);
  };
  std::vector<std::thread> threads;
  for (int t = 1; t < parts; ++t) threads.emplace_back(run, t);
  run(0);
  for (std::thread& thread : threads) thread.join();
  *jtj = part_jtj[0];
  *cost = part_cost[0];
  for (int t = 1; t < parts; ++t) {
    *jtj += part_jtj[t];
    *cost += part_cost[t];
  }
  // Fold: each local lower-triangle entry landed above or below the
  // diagonal.
  for (int i = 0; i < p; ++i) {
    for (int j = 0; j < i; ++j) {
      const double sum = (*jtj)(i, j) + (*jtj)(j, i);
      (*jtj)(i, j) = sum;
      (*jtj)(j, i) = sum;
    }
  }
}

// Covariance at `params` (physics.md P2), standard deviations of every
// reported quantity, rank, conditioning and the undetermined list (P4).
// Needs out->max_deflection. `known_sigma` unset: scale by the residual
// variance; set: the Cramer-Rao bound for that noise.
void FillUncertainty(const CalibrationOptions& options, int num_orientations,
                     std::size_t n, Parameters* params, ceres::Problem* problem,
                     std::optional<double> known_sigma,
                     CalibrationResult* out) {
  // --- Covariance at the solution (physics.md P2) -------------------------
  // Jacobian in the tangent space of each block (the quaternion's is 3-D),
  // columns in the order: frame, centre, tip radius, offsets 1..K-1.
  const int num_frame = core::DegreesOfFreedom(options.model);
  out->num_unknowns = NumUnknowns(options.model, num_orientations);
  const int p = out->num_unknowns;
  std::vector<BlockColumns> columns = {
      {params->model, 0, core::NumParameters(options.model), num_frame},
      {params->center, num_frame, 3, 3},
      {&params->tip_radius, num_frame + 3, 1, 1}};
  for (int k = 1; k < num_orientations; ++k) {
    columns.push_back(
        {params->offsets[k].data(), num_frame + 4 + 3 * (k - 1), 3, 3});
  }
  Eigen::Matrix<double, 4, 3, Eigen::RowMajor> plus_jacobian =
      Eigen::Matrix<double, 4, 3, Eigen::RowMajor>::Zero();
  if (options.model == core::ModelType::kRigid) {
    ceres::QuaternionManifold().PlusJacobian(params->model,
                                             plus_jacobian.data());
  }
  double cost = 0.0;
  Eigen::MatrixXd jtj;
  AccumulateNormalMatrix(*problem, columns, plus_jacobian, p,
                         options.num_threads, &jtj, &cost);
  // Column scale: a frame parameter's unit moves a point by up to max |p|;
  // centre, radius and offsets are in mm already (physics.md P4 "effect on a
  // measured point").
  Eigen::VectorXd column_scale = Eigen::VectorXd::Ones(p);
  column_scale.head(num_frame).setConstant(out->max_deflection);
  // Scaled normal matrix S^-1 J^T J S^-1 with S = diag(column_scale): its
  // eigenvalues are the squared singular values of the scaled Jacobian.
  const Eigen::VectorXd inv_scale = column_scale.cwiseInverse();
  const Eigen::MatrixXd scaled =
      inv_scale.asDiagonal() * jtj * inv_scale.asDiagonal();
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(scaled);
  const Eigen::VectorXd sv = eig.eigenvalues().cwiseMax(0.0).cwiseSqrt();
  const double sv_max = sv.maxCoeff();
  Eigen::MatrixXd scaled_cov = Eigen::MatrixXd::Zero(p, p);
  std::vector<int> null_directions;
  out->rank = 0;
  for (int j = 0; j < p; ++j) {
    if (sv(j) > options.rank_tolerance * sv_max) {
      ++out->rank;
      const Eigen::VectorXd v = eig.eigenvectors().col(j);
      scaled_cov += v * v.transpose() / (sv(j) * sv(j));
    } else {
      null_directions.push_back(j);
    }
  }
  out->condition_number = sv.minCoeff() > 0.0
                              ? sv_max / sv.minCoeff()
                              : std::numeric_limits<double>::infinity();
  const int dof = std::max<int>(1, static_cast<int>(n) - out->num_unknowns);
  // The residual variance from the fit (cost = 1/2 sum rho(e^2)), or the
  // noise the caller knows (the Cramer-Rao bound, physics.md P2).
  const double sigma2 =
      known_sigma ? *known_sigma * *known_sigma : 2.0 * cost / dof;
  out->residual_sigma = std::sqrt(sigma2);
  // Parameter covariance (tangent space, physical units).
  const Eigen::MatrixXd cov =
      sigma2 * inv_scale.asDiagonal() * scaled_cov * inv_scale.asDiagonal();

  // Gradients of the reported quantities with respect to the tangent
  // parameters, to propagate the covariance and test the null directions.
  Eigen::Matrix<double, 9, Eigen::Dynamic> d_matrix, d_axes;
  ModelGradients(options.model, params->model, &d_matrix, &d_axes);
  if (options.model == core::ModelType::kRigid) {
    // Tangent basis of the quaternion at the solution (Ceres' manifold).
    d_matrix = (d_matrix * plus_jacobian).eval();
    d_axes = (d_axes * plus_jacobian).eval();
  }

  struct Quantity {
    std::string name;
    Eigen::VectorXd gradient;  // d quantity / d tangent parameters
    double effect_scale;       // sd -> effect on a measured point (mm)
    double* sd_out;
  };
  std::vector<Quantity> quantities;
  out->offsets_sd.assign(num_orientations, Eigen::Vector3d::Zero());
  for (int e = 0; e < 9; ++e) {
    Eigen::VectorXd g = Eigen::VectorXd::Zero(p);
    g.head(num_frame) = d_matrix.row(e).transpose();
    quantities.push_back({kMatrixNames[e], g, out->max_deflection,
                          &out->matrix_sd(e / 3, e % 3)});
  }
  for (int e = 0; e < 9; ++e) {
    Eigen::VectorXd g = Eigen::VectorXd::Zero(p);
    g.head(num_frame) = d_axes.row(e).transpose();
    const char* axis = e % 3 == 0 ? "x" : (e % 3 == 1 ? "y" : "z");
    quantities.push_back(
        {std::string("axes.") + axis + "[" + std::to_string(e / 3) + "]", g,
         out->max_deflection, &out->unit_axes_sd(e / 3, e % 3)});
  }
  for (int j = 0; j < 3; ++j) {
    Eigen::VectorXd g = Eigen::VectorXd::Zero(p);
    g(num_frame + j) = 1.0;
    quantities.push_back({"sphere_center[" + std::to_string(j) + "]", g, 1.0,
                          &out->sphere_center_sd(j)});
  }
  {
    Eigen::VectorXd g = Eigen::VectorXd::Zero(p);
    g(num_frame + 3) = 1.0;
    quantities.push_back({"tip_radius", g, 1.0, &out->tip_radius_sd});
  }
  for (int k = 1; k < num_orientations; ++k) {
    for (int j = 0; j < 3; ++j) {
      Eigen::VectorXd g = Eigen::VectorXd::Zero(p);
      g(num_frame + 4 + 3 * (k - 1) + j) = 1.0;
      quantities.push_back(
          {"offsets[" + std::to_string(k) + "][" + std::to_string(j) + "]", g,
           1.0, &out->offsets_sd[k](j)});
    }
  }

  // Null directions in the original (unscaled) tangent coordinates.
  std::vector<Eigen::VectorXd> nulls;
  nulls.reserve(null_directions.size());
  for (int j : null_directions) {
    nulls.emplace_back(inv_scale.asDiagonal() * eig.eigenvectors().col(j));
  }
  for (Quantity& q : quantities) {
    const double variance = q.gradient.dot(cov * q.gradient);
    *q.sd_out = std::sqrt(std::max(variance, 0.0));
    // In a rank-deficient direction: the quantity changes along it by more
    // than the threshold per unit scaled step (a 1 mm effect on the points).
    double null_effect = 0.0;
    for (const Eigen::VectorXd& v : nulls) {
      null_effect = std::max(null_effect, std::abs(q.gradient.dot(v)));
    }
    const double sd_effect = *q.sd_out * q.effect_scale;
    if (null_effect * q.effect_scale > kNullDirectionTolerance) {
      out->undetermined.push_back(
          {q.name,
           "lies in a rank-deficient direction of the problem "
           "(the data do not constrain it)"});
    } else if (!(sd_effect <= options.undetermined_threshold)) {
      out->undetermined.push_back(
          {q.name, "sd " + Format("%.3g", sd_effect * 1e3) +
                       " um as an effect on a point exceeds the threshold " +
                       Format("%.3g", options.undetermined_threshold * 1e3) +
                       " um"});
    }
  }
  out->determined = out->undetermined.empty();
}

}  // namespace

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
  if (!(loss_scale > 0.0) || !std::isfinite(loss_scale)) {
    return fail("loss scale must be positive (mm)");
  }
  if (max_iterations < 1) return fail("max_iterations must be >= 1");
  if (!(function_tolerance >= 0.0) || !(gradient_tolerance >= 0.0) ||
      !(parameter_tolerance >= 0.0)) {
    return fail("tolerances must be non-negative");
  }
  // Ceres' max_trust_region_radius is 1e16.
  if (!(initial_trust_region_radius > 0.0 &&
        initial_trust_region_radius <= 1e16)) {
    return fail("initial trust region radius must be in (0, 1e16]");
  }
  if (num_threads < 1) return fail("num_threads must be >= 1");
  if (solver == SolverType::kSimplexGa && loss != LossType::kNone) {
    return fail("a robust loss is available with the ceres solver only");
  }
  std::string simplex_error;
  if (solver == SolverType::kSimplexGa && !simplex_ga.IsValid(&simplex_error)) {
    return fail("simplex-ga options: " + simplex_error);
  }
  if (!(undetermined_threshold > 0.0)) {
    return fail("undetermined threshold must be positive (mm)");
  }
  if (!(rank_tolerance > 0.0 && rank_tolerance < 1.0)) {
    return fail("rank tolerance must be in (0, 1)");
  }
  if (!(outlier_sigmas > 0.0) || !(outlier_min_residual >= 0.0)) {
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
                "%.3f ms; cost %.6g -> %.6g mm^2",
                solver.c_str(), StartKindName(start),
                TerminationTypeName(termination), iterations, evaluations,
                seconds * 1e3, initial_cost, final_cost);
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
  const int unknowns =
      NumUnknowns(options.model, std::max(num_orientations, 1));
  if (n < static_cast<std::size_t>(unknowns) + 1) {
    return Status::InvalidArgument(
        std::to_string(n) + " points cannot determine the " +
        std::to_string(unknowns) + " unknowns of the " +
        core::ModelName(options.model) + " model with " +
        std::to_string(std::max(num_orientations, 1)) +
        " orientation(s): at least " + std::to_string(unknowns + 1) +
        " points needed");
  }
  std::vector<std::size_t> per_orientation(num_orientations, 0);
  for (int k : dataset.orientation) ++per_orientation[k];
  for (int k = 0; k < num_orientations; ++k) {
    // Each orientation needs a sphere of its own for its offset: 4 points.
    if (per_orientation[k] < 4) {
      return Status::InvalidArgument(
          "orientation " + std::to_string(k) + " has " +
          std::to_string(per_orientation[k]) +
          " points; every orientation from 0 to " +
          std::to_string(num_orientations - 1) + " needs at least 4");
    }
  }
  double max_deflection = 0.0;
  for (const Eigen::Vector3d& p : dataset.deflection_in_probe) {
    max_deflection = std::max(max_deflection, p.norm());
  }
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
  return Status::Ok();
}

Status Calibrate(const Dataset& dataset, const CalibrationOptions& options,
                 CalibrationResult* result) {
  const Status status = ValidateCalibrationInput(dataset, options);
  if (!status.ok()) return status;
  if (options.progressive != ProgressiveOrder::kNone) {
    return internal::CalibrateProgressive(dataset, options, result);
  }
  return internal::CalibrateOnce(dataset, options, result);
}

Status CramerRaoBound(const Dataset& dataset, const CalibrationOptions& options,
                      const CalibrationResult& at, double sigma,
                      CalibrationResult* bound) {
  Status status = ValidateCalibrationInput(dataset, options);
  if (!status.ok()) return status;
  if (!(sigma > 0.0) || !std::isfinite(sigma)) {
    return Status::InvalidArgument("the noise sigma must be positive (mm)");
  }
  const int num_orientations = NumOrientations(dataset);
  if (static_cast<int>(at.offsets.size()) < num_orientations) {
    return Status::InvalidArgument(
        "the parameters need one offset per "
        "orientation of the dataset");
  }
  Parameters params;
  if (core::ParametersFromMatrix(options.model, at.machine_from_probe,
                                 params.model) != core::CoreStatus::kOk) {
    return Status::InvalidArgument(std::string("the matrix is not of the ") +
                                   core::ModelName(options.model) +
                                   " model's form");
  }
  for (int j = 0; j < 3; ++j) params.center[j] = at.sphere_center(j);
  params.tip_radius = at.tip_radius;
  params.offsets.resize(num_orientations);
  for (int k = 0; k < num_orientations; ++k) {
    for (int j = 0; j < 3; ++j) params.offsets[k][j] = at.offsets[k](j);
  }
  CalibrationOptions plain = options;
  plain.loss = LossType::kNone;  // The bound is for the least-squares model.
  const SortedPoints sorted = SortByOrientation(dataset, num_orientations);
  ceres::Problem problem;
  BuildProblem(plain, sorted, &params, &problem);
  CalibrationResult out;
  out.model = options.model;
  out.sphere_radius = options.sphere_radius;
  out.machine_from_probe = at.machine_from_probe;
  core::UnitAxes<double>(at.machine_from_probe, &out.unit_axes);
  out.tip_radius = at.tip_radius;
  out.sphere_center = at.sphere_center;
  out.offsets.assign(at.offsets.begin(), at.offsets.begin() + num_orientations);
  for (const Eigen::Vector3d& p : dataset.deflection_in_probe) {
    out.max_deflection = std::max(out.max_deflection, p.norm());
  }
  FillUncertainty(plain, num_orientations, dataset.size(), &params, &problem,
                  sigma, &out);
  out.summary.solver = "cramer-rao";
  *bound = std::move(out);
  return Status::Ok();
}

namespace internal {

Status CalibrateOnce(const Dataset& dataset, const CalibrationOptions& options,
                     CalibrationResult* result) {
  Status status;
  const auto t0 = std::chrono::steady_clock::now();
  const int num_orientations = NumOrientations(dataset);
  const std::size_t n = dataset.size();

  const SortedPoints sorted = SortByOrientation(dataset, num_orientations);

  StartValues start;
  status =
      internal::ComputeStartValues(dataset, num_orientations, options, &start);
  if (!status.ok()) return status;

  Parameters params;
  if (core::ParametersFromMatrix(options.model, start.machine_from_probe,
                                 params.model) != core::CoreStatus::kOk) {
    return Status::InvalidArgument(
        std::string("the ") + core::ModelName(options.model) +
        " model cannot represent the start matrix" +
        (options.model == core::ModelType::kPaper5
             ? ": paper5 is singular where the probe X axis is perpendicular "
               "to machine X (Xi = 0, method.md M2); use --model rigid or "
               "linear"
             : ""));
  }
  params.center[0] = start.sphere_center(0);
  params.center[1] = start.sphere_center(1);
  params.center[2] = start.sphere_center(2);
  params.tip_radius = start.tip_radius;
  params.offsets.resize(num_orientations);
  for (int k = 0; k < num_orientations; ++k) {
    for (int j = 0; j < 3; ++j) params.offsets[k][j] = start.offsets[k](j);
  }

  ceres::Problem problem;
  BuildProblem(options, sorted, &params, &problem);

  CalibrationResult out;
  SolverSummary& summary = out.summary;
  summary.start = start.kind;
  if (options.solver == SolverType::kSimplexGa) {
    // The paper's hybrid (method.md M7) over the frame parameters; centre,
    // tip radius and offsets follow from sphere fits of each trial frame.
    internal::FrameSolution solution;
    solution.model_parameters.assign(
        params.model, params.model + core::NumParameters(options.model));
    solution.sphere_center = start.sphere_center;
    solution.tip_radius = start.tip_radius;
    solution.offsets = start.offsets;
    status = internal::SolveSimplexGa(dataset, num_orientations, options,
                                      &solution, &summary);
    if (!status.ok()) return status;
    std::copy(solution.model_parameters.begin(),
              solution.model_parameters.end(), params.model);
    for (int j = 0; j < 3; ++j) params.center[j] = solution.sphere_center(j);
    params.tip_radius = solution.tip_radius;
    for (int k = 1; k < num_orientations; ++k) {
      for (int j = 0; j < 3; ++j) params.offsets[k][j] = solution.offsets[k](j);
    }
    double cost = 0.0;
    problem.Evaluate(ceres::Problem::EvaluateOptions(), &cost, nullptr, nullptr,
                     nullptr);
    summary.final_cost = cost;
  } else {
    SolveWithCeres(options, sorted, start, &params, &problem, &summary);
  }

  // The solution, through the core.
  out.model = options.model;
  out.sphere_radius = options.sphere_radius;
  out.model_parameters.assign(
      params.model, params.model + core::NumParameters(options.model));
  Eigen::Matrix3d a;
  const bool frame_ok =
      core::MatrixFromParameters(options.model, params.model, &a) ==
          core::CoreStatus::kOk &&
      core::UnitAxes(a, &out.unit_axes) == core::CoreStatus::kOk;
  if (!frame_ok || !std::isfinite(summary.final_cost) ||
      !std::isfinite(params.tip_radius)) {
    summary.termination = TerminationType::kFailure;
  }
  // A solve can also end in a non-physical optimum: every tip centre
  // collapsed onto the centre (R + r -> 0, huge gains) fits radial data with
  // a small residual. That is a failure, never a calibration.
  if (summary.IsSolutionUsable() &&
      (!(params.tip_radius > 0.0) || !internal::IsPlausibleProbeMatrix(a))) {
    summary.termination = TerminationType::kFailure;
    summary.message =
        "the solver reached a non-physical optimum (tip radius " +
        Format("%.6g", params.tip_radius) + " mm, probe gains " +
        Format("%.3g", a.col(0).norm()) + ", " +
        Format("%.3g", a.col(1).norm()) + ", " +
        Format("%.3g", a.col(2).norm()) +
        "); give --tip-radius and --initial-matrix start values, or scan "
        "with more than one deflection depth";
  }
  if (!summary.IsSolutionUsable()) {
    summary.seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0)
            .count();
    Status failed =
        Status::NumericalError("the solver failed: " + summary.message);
    *result = std::move(out);  // `summary` refers into `out`: read it first.
    return failed;
  }
  out.machine_from_probe = a;
  out.tip_radius = params.tip_radius;
  out.sphere_center =
      Eigen::Vector3d(params.center[0], params.center[1], params.center[2]);
  out.offsets.assign(num_orientations, Eigen::Vector3d::Zero());
  for (int k = 1; k < num_orientations; ++k) {
    out.offsets[k] = Eigen::Vector3d(params.offsets[k][0], params.offsets[k][1],
                                     params.offsets[k][2]);
  }

  // Residuals, statistics and outliers in dataset order (evaluate.h: the
  // same code a saved calibration is re-evaluated with).
  status = EvaluateCalibration(dataset, options, &out);
  if (!status.ok()) return status;
  for (const Eigen::Vector3d& p : dataset.deflection_in_probe) {
    out.max_deflection = std::max(out.max_deflection, p.norm());
  }

  FillUncertainty(options, num_orientations, n, &params, &problem, std::nullopt,
                  &out);

  summary.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0)
          .count();
  *result = std::move(out);
  return Status::Ok();
}

}  // namespace internal
}  // namespace probecal
