// Covariance, standard deviations and identifiability at the parameters
// (see covariance.h).
#include "calibration/covariance.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "calibration/format.h"
#include "calibration/normal_matrix.h"
#include "probecal/core/apply.h"
#include "probecal/core/probe_model.h"

namespace probecal::internal {
namespace {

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
    case core::ModelType::kQuadratic:
      return ModelGradients<core::QuadraticModel>(theta, d_matrix, d_axes);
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

}  // namespace

double RobustCovariance(const RobustSums& robust,
                        const Eigen::VectorXd& inv_scale,
                        const Eigen::MatrixXd& basis,
                        const Eigen::VectorXd& information,
                        double rank_tolerance, Eigen::MatrixXd* scaled_cov) {
  const double n = static_cast<double>(robust.count);
  const double p = static_cast<double>(inv_scale.size());
  const double dof = std::max(1.0, n - p);
  // Huber's form: m, K and the variance it scales (J^T J)^-1 by.
  double m = robust.sum_rho_prime / n;
  double k = 1.0;
  if (robust.sum_psi_prime > 0.0) {
    m = robust.sum_psi_prime / n;
    const double var_psi_prime =
        std::max(0.0, robust.sum_psi_prime_squared / n - m * m);
    k = 1.0 + (p / n) * var_psi_prime / (m * m);
  }
  const double sigma2 = k * k * (robust.sum_psi_squared / dof) / (m * m);
  // The bread relative to the plain information along each direction:
  // W = D^-1 V^T B V D^-1 with D^2 = information (Huber: the inliers' share).
  const Eigen::VectorXd inv_d = information.cwiseSqrt().cwiseInverse();
  const Eigen::MatrixXd bread =
      inv_d.asDiagonal() * basis.transpose() * inv_scale.asDiagonal() *
      robust.bread * inv_scale.asDiagonal() * basis * inv_d.asDiagonal();
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> w(bread);
  if (w.eigenvalues().size() > 0 &&
      w.eigenvalues().minCoeff() > rank_tolerance * rank_tolerance) {
    // B^-1 = V D^-1 W^-1 D^-1 V^T over the basis.
    const Eigen::MatrixXd half =
        basis * inv_d.asDiagonal() * w.eigenvectors() *
        w.eigenvalues().cwiseInverse().asDiagonal() *
        w.eigenvectors().transpose() * inv_d.asDiagonal() * basis.transpose();
    const Eigen::MatrixXd meat =
        inv_scale.asDiagonal() * robust.meat * inv_scale.asDiagonal();
    *scaled_cov = (n / dof) * half * meat * half;
  } else {
    *scaled_cov = sigma2 * basis * information.cwiseInverse().asDiagonal() *
                  basis.transpose();
  }
  return sigma2;
}

double FillUncertainty(const CalibrationOptions& options, int num_orientations,
                       std::size_t n, double max_deflection, Parameters* params,
                       ceres::Problem* problem,
                       std::optional<double> known_sigma,
                       CalibrationUncertainty* out,
                       Eigen::MatrixXd* covariance) {
  // --- Covariance at the solution (docs/physics.md P2) -------------------
  // Jacobian in the tangent space of each block (the quaternion's is 3-D),
  // columns in problem.h's order: frames, center, tip radii, offsets 1..K-1.
  const int num_frame = core::DegreesOfFreedom(options.model);
  const int num_model = core::NumParameters(options.model);
  const UnknownLayout layout = LayoutOf(*params, num_frame);
  const int num_frames = layout.num_frames;
  const int num_tips = layout.num_tip_radii;
  out->num_unknowns = layout.size();
  const int p = out->num_unknowns;
  const bool rigid = options.model == core::ModelType::kRigid;
  // The quaternions' tangent bases at the solution (Ceres' manifold).
  std::vector<Eigen::Matrix<double, 4, 3, Eigen::RowMajor>> plus_jacobians(
      num_frames, Eigen::Matrix<double, 4, 3, Eigen::RowMajor>::Zero());
  std::vector<BlockColumns> columns;
  for (int f = 0; f < num_frames; ++f) {
    if (rigid) {
      ceres::QuaternionManifold().PlusJacobian(params->frames[f].data(),
                                               plus_jacobians[f].data());
    }
    columns.push_back({params->frames[f].data(), layout.Frame(f), num_model,
                       num_frame, rigid ? plus_jacobians[f].data() : nullptr});
  }
  columns.push_back({params->center, layout.Center(), 3, 3});
  for (int t = 0; t < num_tips; ++t) {
    columns.push_back({&params->tip_radii[t], layout.TipRadius(t), 1, 1});
  }
  for (int k = 1; k < num_orientations; ++k) {
    columns.push_back({params->offsets[k].data(), layout.Offset(k), 3, 3});
  }
  // A robust loss' covariance is the M-estimator's (RobustCovariance); the
  // Cramer-Rao bound (a known sigma) is least squares'.
  const bool robust = options.loss != LossType::kNone && !known_sigma;
  double cost = 0.0;
  Eigen::MatrixXd jtj;
  RobustSums robust_sums;
  AccumulateNormalMatrix(*problem, columns, plus_jacobians[0], p,
                         options.num_threads, &jtj, &cost,
                         robust ? &robust_sums : nullptr);
  // Column scale: a frame parameter's unit moves a point by up to max |p|,
  // a second-order term's by max |p|^2; center, radius and offsets are in
  // mm already (docs/physics.md P4 "effect on a measured point").
  constexpr int kQ = core::QuadraticModel::kQuadraticOffset;
  const bool quadratic = core::HasQuadratic(options.model);
  Eigen::VectorXd column_scale = Eigen::VectorXd::Ones(p);
  for (int f = 0; f < num_frames; ++f) {
    column_scale.segment(layout.Frame(f), num_frame)
        .setConstant(max_deflection);
    if (quadratic) {
      column_scale.segment(layout.Frame(f) + kQ, num_frame - kQ)
          .setConstant(max_deflection * max_deflection);
    }
  }
  // Scaled normal matrix S^-1 J^T J S^-1 with S = diag(column_scale): its
  // eigenvalues are the squared singular values of the scaled Jacobian.
  const Eigen::VectorXd inv_scale = column_scale.cwiseInverse();
  const Eigen::MatrixXd scaled =
      inv_scale.asDiagonal() * jtj * inv_scale.asDiagonal();
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(scaled);
  const Eigen::VectorXd sv = eig.eigenvalues().cwiseMax(0.0).cwiseSqrt();
  const double sv_max = sv.maxCoeff();
  Eigen::MatrixXd scaled_cov = Eigen::MatrixXd::Zero(p, p);
  std::vector<int> null_directions, rank_directions;
  out->rank = 0;
  for (int j = 0; j < p; ++j) {
    if (sv(j) > options.identifiability.rank_tolerance * sv_max) {
      ++out->rank;
      rank_directions.push_back(j);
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
  // noise the caller knows (the Cramer-Rao bound, docs/physics.md P2).
  double sigma2 = known_sigma ? *known_sigma * *known_sigma : 2.0 * cost / dof;
  if (robust) {
    Eigen::MatrixXd basis(p, out->rank);
    Eigen::VectorXd information(out->rank);
    for (int i = 0; i < out->rank; ++i) {
      basis.col(i) = eig.eigenvectors().col(rank_directions[i]);
      information(i) = sv(rank_directions[i]) * sv(rank_directions[i]);
    }
    Eigen::MatrixXd robust_cov;
    sigma2 = RobustCovariance(robust_sums, inv_scale, basis, information,
                              options.identifiability.rank_tolerance,
                              &robust_cov);
    scaled_cov =
        sigma2 > 0.0 ? Eigen::MatrixXd(robust_cov / sigma2) : robust_cov;
  }
  // Parameter covariance (tangent space, physical units).
  const Eigen::MatrixXd cov =
      sigma2 * inv_scale.asDiagonal() * scaled_cov * inv_scale.asDiagonal();
  if (covariance != nullptr) *covariance = cov;

  struct Quantity {
    std::string name;
    Eigen::VectorXd gradient;  // d quantity / d tangent parameters
    double effect_scale;       // sd -> effect on a measured point (mm)
    double* sd_out;
    int orientation;  // -1: shared
  };
  std::vector<Quantity> quantities;
  out->frames.assign(num_frames, FrameUncertainty());
  out->offsets_sd.assign(num_orientations, Eigen::Vector3d::Zero());
  // Per-orientation quantities are named "orientations[k]." + the name.
  auto prefix = [](int k) {
    return k < 0 ? std::string()
                 : "orientations[" + std::to_string(k) + "].";
  };
  for (int f = 0; f < num_frames; ++f) {
    // Gradients of the reported quantities with respect to the tangent
    // parameters, to propagate the covariance and test the null directions.
    Eigen::Matrix<double, 9, Eigen::Dynamic> d_matrix, d_axes;
    ModelGradients(options.model, params->frames[f].data(), &d_matrix,
                   &d_axes);
    if (rigid) {
      d_matrix = (d_matrix * plus_jacobians[f]).eval();
      d_axes = (d_axes * plus_jacobians[f]).eval();
    }
    const int owner = num_frames > 1 ? f : -1;
    FrameUncertainty& frame_sd = out->frames[f];
    const int first = layout.Frame(f);
    for (int e = 0; e < 9; ++e) {
      Eigen::VectorXd g = Eigen::VectorXd::Zero(p);
      g.segment(first, num_frame) = d_matrix.row(e).transpose();
      quantities.push_back({prefix(owner) + kMatrixNames[e], g,
                            max_deflection, &frame_sd.matrix_sd(e / 3, e % 3),
                            owner});
    }
    for (int e = 0; e < 9; ++e) {
      Eigen::VectorXd g = Eigen::VectorXd::Zero(p);
      g.segment(first, num_frame) = d_axes.row(e).transpose();
      const char* axis = e % 3 == 0 ? "x" : (e % 3 == 1 ? "y" : "z");
      quantities.push_back({prefix(owner) + "axes." + axis + "[" +
                                std::to_string(e / 3) + "]",
                            g, max_deflection,
                            &frame_sd.unit_axes_sd(e / 3, e % 3), owner});
    }
    if (quadratic) {
      for (int e = 0; e < 18; ++e) {
        Eigen::VectorXd g = Eigen::VectorXd::Zero(p);
        g(first + kQ + e) = 1.0;
        quantities.push_back(
            {prefix(owner) + "quadratic[" + std::to_string(e / 6) + "][" +
                 std::to_string(e % 6) + "]",
             g, max_deflection * max_deflection,
             &frame_sd.quadratic_sd(e / 6, e % 6), owner});
      }
    }
  }
  for (int j = 0; j < 3; ++j) {
    Eigen::VectorXd g = Eigen::VectorXd::Zero(p);
    g(layout.Center() + j) = 1.0;
    quantities.push_back({"sphere_center[" + std::to_string(j) + "]", g, 1.0,
                          &out->sphere_center_sd(j), -1});
  }
  for (int t = 0; t < num_tips; ++t) {
    Eigen::VectorXd g = Eigen::VectorXd::Zero(p);
    g(layout.TipRadius(t)) = 1.0;
    const int owner = num_tips > 1 ? t : -1;
    quantities.push_back({prefix(owner) + "tip_radius", g, 1.0,
                          &out->frames[num_tips > 1 ? t : 0].tip_radius_sd,
                          owner});
  }
  for (int k = 1; k < num_orientations; ++k) {
    for (int j = 0; j < 3; ++j) {
      Eigen::VectorXd g = Eigen::VectorXd::Zero(p);
      g(layout.Offset(k) + j) = 1.0;
      quantities.push_back(
          {"offsets[" + std::to_string(k) + "][" + std::to_string(j) + "]", g,
           1.0, &out->offsets_sd[k](j), k});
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
           "(the data do not constrain it)",
           q.orientation});
    } else if (!(sd_effect <= options.identifiability.undetermined_threshold)) {
      out->undetermined.push_back(
          {q.name,
           "sd " + Format("%.3g", sd_effect * 1e3) +
               " um as an effect on a point exceeds the threshold " +
               Format("%.3g",
                      options.identifiability.undetermined_threshold * 1e3) +
               " um",
           q.orientation});
    }
  }
  // kFrame: every frame carries the shared tip radius' sd.
  if (num_tips == 1) {
    for (FrameUncertainty& frame_sd : out->frames) {
      frame_sd.tip_radius_sd = out->frames[0].tip_radius_sd;
    }
  }
  out->determined = out->undetermined.empty();
  return std::sqrt(sigma2);
}

}  // namespace probecal::internal
