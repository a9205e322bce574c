#include "calibration/simplex_ga_solver.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "probecal/core/probe_model.h"
#include "probecal/optimizers/simplex_ga.h"
#include "probecal/sphere_fit.h"

namespace probecal::internal {
namespace {

constexpr double kFrameStep = 0.01;  // L: ~0.6 degree, 1% gain
// Joint sphere refinement: Gauss-Newton iterations and the step (mm) below
// which it has converged (far below any residual of interest).
constexpr int kJointIterations = 20;
constexpr double kJointStepTolerance = 1e-15;

// Quaternion (w, x, y, z) product a * b.
void QuaternionProduct(const double* a, const double* b, double* out) {
  out[0] = a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3];
  out[1] = a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2];
  out[2] = a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1];
  out[3] = a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0];
}

// Model parameters from the search variables.
void ModelFromSearch(core::ModelType model, const double* start,
                     const double* v, double* params) {
  if (model == core::ModelType::kRigid) {
    const double angle = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    double dq[4] = {1.0, 0.5 * v[0], 0.5 * v[1], 0.5 * v[2]};
    if (angle > 0.0) {
      const double s = std::sin(0.5 * angle) / angle;
      dq[0] = std::cos(0.5 * angle);
      dq[1] = s * v[0];
      dq[2] = s * v[1];
      dq[3] = s * v[2];
    }
    QuaternionProduct(start, dq, params);
    return;
  }
  for (int i = 0; i < core::NumParameters(model); ++i) params[i] = v[i];
}

// x = s + A p, each row summed as Eigen's A * p sums it, for n points in
// coordinate arrays: one loop for the three rows, so that p is loaded once;
// unaliased (restrict) arrays, so that the compiler vectorises it.
void TipCenters(const Eigen::Matrix3d& a, std::size_t n,
                const double* __restrict sx, const double* __restrict sy,
                const double* __restrict sz, const double* __restrict px,
                const double* __restrict py, const double* __restrict pz,
                double* __restrict x, double* __restrict y,
                double* __restrict z) {
  const double a00 = a(0, 0), a01 = a(0, 1), a02 = a(0, 2);
  const double a10 = a(1, 0), a11 = a(1, 1), a12 = a(1, 2);
  const double a20 = a(2, 0), a21 = a(2, 1), a22 = a(2, 2);
  for (std::size_t i = 0; i < n; ++i) {
    x[i] = sx[i] + ((a00 * px[i] + a01 * py[i]) + a02 * pz[i]);
    y[i] = sy[i] + ((a10 * px[i] + a11 * py[i]) + a12 * pz[i]);
    z[i] = sz[i] + ((a20 * px[i] + a21 * py[i]) + a22 * pz[i]);
  }
}

}  // namespace

double FitSpheresForFrame(const Dataset& dataset, int num_orientations,
                          const Eigen::Matrix3d& machine_from_probe,
                          double sphere_radius, FrameSolution* solution) {
  const Eigen::Matrix3d& a = machine_from_probe;
  FrameFitter fitter(dataset, num_orientations);
  return fitter.Fit(a, sphere_radius, /*warm_start=*/false, solution);
}

FrameFitter::FrameFitter(const Dataset& dataset, int num_orientations)
    : num_orientations_(num_orientations),
      begin_(num_orientations + 1, 0),
      centers_(num_orientations),
      last_fit_(num_orientations) {
  const std::size_t n = dataset.size();
  for (std::size_t i = 0; i < n; ++i) ++begin_[dataset.orientation[i] + 1];
  std::size_t largest = 0;
  for (int k = 0; k < num_orientations; ++k) {
    largest = std::max(largest, begin_[k + 1]);
    begin_[k + 1] += begin_[k];
  }
  for (std::vector<double>* v :
       {&sx_, &sy_, &sz_, &px_, &py_, &pz_, &x_, &y_, &z_}) {
    v->resize(n);
  }
  // Stable grouping: within an orientation the points keep their order.
  std::vector<std::size_t> next(begin_.begin(), begin_.end() - 1);
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t j = next[dataset.orientation[i]]++;
    const Eigen::Vector3d& s = dataset.scale_in_machine[i];
    const Eigen::Vector3d& p = dataset.deflection_in_probe[i];
    sx_[j] = s(0);
    sy_[j] = s(1);
    sz_[j] = s(2);
    px_[j] = p(0);
    py_[j] = p(1);
    pz_[j] = p(2);
  }
  cold_points_.reserve(largest);
  const int m = 3 * num_orientations + 1;
  normal_.resize(m, m);
  rhs_.resize(m);
  step_.resize(m);
}

double FrameFitter::Fit(const Eigen::Matrix3d& machine_from_probe,
                        double sphere_radius, bool warm_start,
                        FrameSolution* solution) {
  const Eigen::Matrix3d& a = machine_from_probe;
  constexpr double kInf = std::numeric_limits<double>::infinity();
  const int num_orientations = num_orientations_;
  const std::size_t n = x_.size();
  TipCenters(a, n, sx_.data(), sy_.data(), sz_.data(), px_.data(), py_.data(),
             pz_.data(), x_.data(), y_.data(), z_.data());
  std::vector<Eigen::Vector3d>& centers = centers_;
  double rho = 0.0;
  SphereFitOptions fit_options;
  for (int k = 0; k < num_orientations; ++k) {
    const std::size_t b = begin_[k], count = begin_[k + 1] - b;
    SphereFit& fit = last_fit_[k];
    const bool warm = warm_start && fit.radius > 0.0 &&
                      RefineSphere(x_.data() + b, y_.data() + b, z_.data() + b,
                                   count, fit_options, &fit)
                          .ok();
    if (!warm) {
      // clear() keeps the capacity reserved: no allocation.
      cold_points_.clear();
      for (std::size_t i = b; i < b + count; ++i) {
        cold_points_.emplace_back(x_[i], y_[i], z_[i]);
      }
      if (!FitSphere(cold_points_, fit_options, &fit).ok()) {
        fit = SphereFit();  // no warm start from a failed fit
        return kInf;
      }
    }
    centers[k] = fit.center;
    rho += fit.radius * static_cast<double>(count);
  }
  rho /= static_cast<double>(n);
  if (num_orientations > 1) {
    // Joint Gauss-Newton: unknowns c_0 .. c_{K-1}, rho; residual
    // |x_i - c_k| - rho, Jacobian (-u_i at block k, -1).
    const int m = 3 * num_orientations + 1;
    Eigen::MatrixXd& normal = normal_;
    Eigen::VectorXd& rhs = rhs_;
    for (int it = 0; it < kJointIterations; ++it) {
      normal.setZero();
      rhs.setZero();
      for (int k = 0; k < num_orientations; ++k) {
        for (std::size_t i = begin_[k]; i < begin_[k + 1]; ++i) {
          const Eigen::Vector3d d =
              Eigen::Vector3d(x_[i], y_[i], z_[i]) - centers[k];
          const double dist = d.norm();
          const Eigen::Vector3d u = d / dist;
          const double e = dist - rho;
          // J row: [-u^T at 3k, -1 at m-1]; normal += J^T J, rhs -= J^T e.
          normal.block<3, 3>(3 * Eigen::Index{k}, 3 * Eigen::Index{k}) +=
              u * u.transpose();
          normal.block<3, 1>(3 * Eigen::Index{k}, m - 1) += u;
          normal.block<1, 3>(m - 1, 3 * Eigen::Index{k}) += u.transpose();
          normal(m - 1, m - 1) += 1.0;
          rhs.segment<3>(3 * Eigen::Index{k}) += u * e;
          rhs(m - 1) += e;
        }
      }
      ldlt_.compute(normal);
      step_ = ldlt_.solve(rhs);
      const Eigen::VectorXd& step = step_;
      if (!step.allFinite()) return kInf;
      for (int k = 0; k < num_orientations; ++k) {
        centers[k] += step.segment<3>(3 * Eigen::Index{k});
      }
      rho += step(m - 1);
      if (step.cwiseAbs().maxCoeff() < kJointStepTolerance) break;
    }
  }
  long double ssr = 0.0L;
  for (int k = 0; k < num_orientations; ++k) {
    // long double (x87 on x86-64): see the header; it is cheaper here than
    // a double-double pass (TwoSum, Dekker products) on SSE2
    // (docs/performance.md).
    for (std::size_t i = begin_[k]; i < begin_[k + 1]; ++i) {
      const long double dx = static_cast<long double>(x_[i]) - centers[k](0);
      const long double dy = static_cast<long double>(y_[i]) - centers[k](1);
      const long double dz = static_cast<long double>(z_[i]) - centers[k](2);
      const long double e = std::sqrt(dx * dx + dy * dy + dz * dz) - rho;
      ssr += e * e;
    }
  }
  solution->sphere_center = centers[0];
  solution->tip_radius = rho - sphere_radius;
  solution->offsets.assign(num_orientations, Eigen::Vector3d::Zero());
  for (int k = 1; k < num_orientations; ++k) {
    solution->offsets[k] = centers[0] - centers[k];
  }
  return std::isfinite(static_cast<double>(ssr)) ? static_cast<double>(ssr)
                                                 : kInf;
}

Status SolveSimplexGa(const Dataset& dataset, int num_orientations,
                      const CalibrationOptions& options,
                      FrameSolution* solution, SolverSummary* summary) {
  const auto t0 = std::chrono::steady_clock::now();
  const core::ModelType model = options.model;
  const std::vector<double> start = solution->model_parameters;
  const int n =
      model == core::ModelType::kRigid ? 3 : core::NumParameters(model);
  std::vector<double> x(n, 0.0);
  if (model != core::ModelType::kRigid) x = start;
  const std::vector<double> step(n, kFrameStep);

  double params[core::kMaxModelParameters];
  FrameSolution trial;
  FrameFitter fitter(dataset, num_orientations);
  auto objective = [&](const double* v) -> double {
    ModelFromSearch(model, start.data(), v, params);
    Eigen::Matrix3d a;
    if (core::MatrixFromParameters(model, params, &a) !=
        core::CoreStatus::kOk) {
      return std::numeric_limits<double>::infinity();
    }
    // 1/2 sum e^2, the same cost Ceres reports.
    return 0.5 *
           fitter.Fit(a, options.sphere_radius, /*warm_start=*/true, &trial);
  };
  summary->solver = SolverType::kSimplexGa;
  summary->initial_cost = objective(x.data());
  SimplexGaSummary ga;
  const Status status = MinimizeSimplexGa(objective, n, step.data(),
                                          options.simplex_ga, x.data(), &ga);
  summary->seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0)
          .count();
  summary->iterations = ga.restarts;
  summary->evaluations = ga.evaluations;
  summary->message = ga.message;
  if (!status.ok()) {
    return Status(status.code(), "simplex-ga: " + status.message());
  }
  summary->termination = ga.IsSolutionUsable() ? TerminationType::kConvergence
                                               : TerminationType::kFailure;
  ModelFromSearch(model, start.data(), x.data(), params);
  solution->model_parameters.assign(params,
                                    params + core::NumParameters(model));
  Eigen::Matrix3d a;
  if (core::MatrixFromParameters(model, params, &a) != core::CoreStatus::kOk) {
    summary->termination = TerminationType::kFailure;
    return Status::Ok();  // Reported through the summary.
  }
  summary->final_cost =
      0.5 * FitSpheresForFrame(dataset, num_orientations, a,
                               options.sphere_radius, solution);
  return Status::Ok();
}

}  // namespace probecal::internal
