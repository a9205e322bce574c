#include "sphere_fit/geometric.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "sphere_fit/algebraic.h"
#include "sphere_fit/common.h"
#include "sphere_fit/moments.h"

namespace probecal {
namespace internal {
namespace {

// Levenberg-Marquardt damping. Steps are pure Gauss-Newton (lambda = 0)
// until one fails to lower the cost; then lambda starts at kInitialLambda and
// grows by kLambdaFactor per rejection, shrinks by it per acceptance, and
// returns to 0 below kInitialLambda. The damping matrix is diag(J^T J), each
// entry floored at kMinRelativeDiagonal of the largest (as Ceres'
// min_diagonal), so that a direction the data hardly see is damped too.
constexpr double kInitialLambda = 1e-4;
constexpr double kLambdaFactor = 10.0;
constexpr double kMaxLambda = 1e32;
constexpr double kMinRelativeDiagonal = 1e-6;

// Normal equations of the residuals r_i = |y_i - c| - rho at one point.
template <int kDim>
struct Linearization {
  Eigen::Matrix<double, kDim, kDim> jtj;
  Eigen::Matrix<double, kDim, 1> jtr;
  double cost = 0.0;  // sum r_i^2
};

// The parameters: (c', rho) free (kDim = 4) or c' with rho fixed (kDim = 3).
template <int kDim>
struct SphereModel {
  static_assert(kDim == 3 || kDim == 4, "centre, or centre and radius");
  double fixed_radius;

  double Radius(const Eigen::Matrix<double, kDim, 1>& p) const {
    if constexpr (kDim == 4) {
      return p(3);
    } else {
      return fixed_radius;
    }
  }

  // One pass over the points: J_i = [-(y_i - c)^T / |y_i - c|, -1].
  void Linearize(const Eigen::Vector3d* points, std::size_t count,
                 const Eigen::Vector3d& shift,
                 const Eigen::Matrix<double, kDim, 1>& p,
                 Linearization<kDim>* lin) const {
    const Eigen::Vector3d c = p.template head<3>();
    const double rho = Radius(p);
    lin->jtj.setZero();
    lin->jtr.setZero();
    lin->cost = 0.0;
    Eigen::Matrix<double, kDim, 1> j;
    for (std::size_t i = 0; i < count; ++i) {
      const Eigen::Vector3d d = (points[i] - shift) - c;
      const double length = d.norm();
      const double r = length - rho;
      // At the centre itself the direction is undefined; the point then
      // pulls on the radius alone.
      if (length > 0.0) {
        j.template head<3>() = d / -length;
      } else {
        j.template head<3>().setZero();
      }
      if constexpr (kDim == 4) j(3) = -1.0;
      lin->jtj.noalias() += j * j.transpose();
      lin->jtr += r * j;
      lin->cost += r * r;
    }
  }
};

// Levenberg-Marquardt from *p; on return *p is the last accepted iterate
// plus, when converged, the final sub-tolerance step.
template <int kDim>
MinimizeSummary Minimize(const Eigen::Vector3d* points, std::size_t count,
                         const Eigen::Vector3d& shift, double step_tolerance,
                         int max_iterations, const SphereModel<kDim>& model,
                         Eigen::Matrix<double, kDim, 1>* p) {
  using Vector = Eigen::Matrix<double, kDim, 1>;
  using Matrix = Eigen::Matrix<double, kDim, kDim>;
  MinimizeSummary summary;
  Linearization<kDim> current;
  Linearization<kDim> trial;
  model.Linearize(points, count, shift, *p, &current);
  double lambda = 0.0;
  Eigen::LLT<Matrix> llt;
  while (summary.iterations < max_iterations) {
    ++summary.iterations;
    Matrix a = current.jtj;
    if (lambda > 0.0) {
      const Vector diagonal = current.jtj.diagonal();
      a.diagonal() += lambda * diagonal.cwiseMax(kMinRelativeDiagonal *
                                                 diagonal.maxCoeff());
    }
    llt.compute(a);
    const double rcond = llt.info() == Eigen::Success ? llt.rcond() : 0.0;
    if (!(rcond >= kMinReciprocalCondition)) {
      if (lambda == 0.0) {
        summary.outcome = Outcome::kSingular;
        summary.rcond = rcond;
        return summary;
      }
      lambda *= kLambdaFactor;  // more damping makes the matrix better
      if (lambda > kMaxLambda) break;
      continue;
    }
    const Vector step = llt.solve(-current.jtr);
    const double step_size = step.cwiseAbs().maxCoeff();
    const double rho_scale = std::abs(model.Radius(*p)) +
                             p->template head<3>().cwiseAbs().maxCoeff();
    const double rounding_floor = RoundingFloor(rho_scale, rcond);
    summary.last_step = step_size;
    if (step_size <= std::max(step_tolerance, rounding_floor)) {
      *p += step;
      if (lambda == 0.0) {
        summary.outcome = Outcome::kConverged;
        return summary;
      }
      lambda = 0.0;  // a damped step is short: let Gauss-Newton confirm
      model.Linearize(points, count, shift, *p, &current);
      continue;
    }
    const Vector candidate = *p + step;
    model.Linearize(points, count, shift, candidate, &trial);
    // Below kLinearRegimeStep * radius the linearisation is exact to
    // rounding (its error is ~|step|^2 / radius per residual), while the
    // cost's own rounding, ~eps * radius * sum |r_i|, exceeds the decrease
    // such a step can make: the comparison would be noise, so trust the
    // model.
    const bool linear_regime = step_size <= kLinearRegimeStep * rho_scale;
    if (trial.cost <= current.cost ||
        (linear_regime && std::isfinite(trial.cost))) {
      *p = candidate;
      current = trial;
      lambda /= kLambdaFactor;
      if (lambda < kInitialLambda) lambda = 0.0;
    } else {
      lambda = lambda == 0.0 ? kInitialLambda : lambda * kLambdaFactor;
      if (lambda > kMaxLambda) break;
    }
  }
  summary.outcome = Outcome::kNotConverged;
  return summary;
}

}  // namespace

MinimizeSummary MinimizeFreeRadius(const Eigen::Vector3d* points,
                                   std::size_t count,
                                   const Eigen::Vector3d& shift,
                                   double step_tolerance, int max_iterations,
                                   Eigen::Vector4d* p) {
  return Minimize<4>(points, count, shift, step_tolerance, max_iterations,
                     SphereModel<4>{0.0}, p);
}

MinimizeSummary MinimizeFixedRadius(const Eigen::Vector3d* points,
                                    std::size_t count,
                                    const Eigen::Vector3d& shift,
                                    double radius, double step_tolerance,
                                    int max_iterations, Eigen::Vector3d* p) {
  return Minimize<3>(points, count, shift, step_tolerance, max_iterations,
                     SphereModel<3>{radius}, p);
}

Status FinishFit(const char* caller, const Eigen::Vector3d* points,
                 std::size_t count, const Eigen::Vector3d& shift,
                 double step_tolerance, const MinimizeSummary& summary,
                 const Eigen::Vector3d& offset, double radius, SphereFit* fit) {
  const Prefix prefix{caller};
  if (summary.outcome == Outcome::kSingular) {
    return Status::NumericalError(
        prefix + "the normal equations are singular (reciprocal condition " +
        FormatDouble(summary.rcond) + ") after " +
        std::to_string(summary.iterations - 1) + " iterations, at radius " +
        FormatDouble(radius) +
        " mm: the points do not determine the fit from this start (noise " +
        "deeper than a small cap drives the radius to infinity)");
  }
  if (!offset.allFinite() || !std::isfinite(radius) || !(radius > 0.0)) {
    return Status::NumericalError(prefix + "the fit diverged (centre offset " +
                                  FormatPoint(offset) + " mm, radius " +
                                  FormatDouble(radius) + " mm)");
  }
  fit->center = shift + offset;
  fit->radius = radius;
  ResidualStats(points, count, shift, offset, radius, &fit->rms,
                &fit->max_abs_residual);
  fit->iterations = summary.iterations;
  fit->converged = summary.outcome == Outcome::kConverged;
  if (!fit->converged) {
    return Status::NumericalError(
        prefix + "did not converge in " + std::to_string(summary.iterations) +
        " iterations (last step " + FormatDouble(summary.last_step) +
        " mm, tolerance " + FormatDouble(step_tolerance) +
        " mm); the fit holds the last iterate");
  }
  return Status::Ok();
}

}  // namespace internal

Status FitSphere(const Eigen::Vector3d* points, std::size_t count,
                 const SphereFitOptions& options, SphereFit* fit) {
  constexpr char kCaller[] = "FitSphere";
  Status status = internal::CheckCommon(kCaller, &options, fit);
  if (!status.ok()) return status;
  internal::Moments m;
  status = internal::ComputeMoments(kCaller, points, count,
                                    internal::FitKind::kSphere, &m);
  if (!status.ok()) return status;
  Eigen::Vector4d p;
  Eigen::Vector3d offset;
  status = internal::SolveAlgebraic(kCaller, m, &offset, &p(3));
  if (!status.ok()) return status;
  p.head<3>() = offset;

  const double step_tolerance = options.parameter_tolerance * m.scale;
  const internal::MinimizeSummary summary = internal::MinimizeFreeRadius(
      points, count, m.shift, step_tolerance, options.max_iterations, &p);
  return internal::FinishFit(kCaller, points, count, m.shift, step_tolerance,
                             summary, p.head<3>(), p(3), fit);
}

Status FitSphere(const std::vector<Eigen::Vector3d>& points,
                 const SphereFitOptions& options, SphereFit* fit) {
  return FitSphere(points.data(), points.size(), options, fit);
}

}  // namespace probecal
