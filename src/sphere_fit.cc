// Least-squares sphere fits: algebraic start, then Levenberg-Marquardt on the
// orthogonal distances, all on fixed-size Eigen (see sphere_fit.h).
#include "probecal/sphere_fit.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <type_traits>

namespace probecal {
namespace {

constexpr double kEpsilon = std::numeric_limits<double>::epsilon();

// The undamped normal matrix J^T J is refused when its reciprocal condition
// (Eigen's 1-norm estimate) is below this. The solve's relative error is
// ~epsilon / rcond, here 1/16: each step still contracts the error 16-fold on
// top of Gauss-Newton's own rate, because the fixed point J^T r = 0 is
// evaluated from the residuals, not from the solve. Caps at
// kSphereFitMinRelativeSpread have rcond ~1e-12, 200 times above; this
// catches what the spread test cannot see: a fit running off to an infinite
// radius (noise deeper than a small cap) or a fixed-radius start in the plane
// of coplanar points.
constexpr double kMinReciprocalCondition = 16.0 * kEpsilon;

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

// sqrt(epsilon): steps below this times the radius are in the linear regime,
// where the cost cannot tell a good step from a bad one (see Minimize).
constexpr double kLinearRegimeStep = 1.4901161193847656e-8;

// Ulps of the radius by which each residual |y - c| - rho is rounded (the
// difference y - c, the norm, the subtraction, with margin): sets the
// rounding floor of a step (see Minimize).
constexpr double kRoundingFloorFactor = 4.0;

std::string FormatDouble(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%.6g", value);
  return buffer;
}

std::string FormatPoint(const Eigen::Vector3d& p) {
  return "(" + FormatDouble(p.x()) + ", " + FormatDouble(p.y()) + ", " +
         FormatDouble(p.z()) + ")";
}

// "caller: " before a message, built only when a message is: a successful
// fit allocates nothing.
struct Prefix {
  const char* caller;
};
std::string operator+(const Prefix& prefix, const std::string& message) {
  return std::string(prefix.caller) + ": " + message;
}

// Which fit the points are for: it sets what their shape must be.
enum class FitKind {
  kSphere,           // centre and radius: >= 4 points, not coplanar
  kFixedAlgebraic,   // fixed radius from the algebraic start: as kSphere
  kFixedGivenStart,  // fixed radius from a given centre: >= 3, not collinear
};

// The points' first and second moments about a shift near their mean.
struct Moments {
  Eigen::Vector3d shift;  // the mean as computed; the solve's origin
  double scale = 0.0;     // max |coordinate|, mm
  // The rest on y_i = x_i - shift, each divided by n.
  Eigen::Vector3d mean_y;    // ~0 up to rounding of the shift
  Eigen::Matrix3d scatter;   // sum (y - mean_y)(y - mean_y)^T / n
  Eigen::Vector3d mean_q_y;  // sum |y|^2 y / n
  double mean_q = 0.0;       // sum |y|^2 / n
  // The scatter's eigen-decomposition, eigenvalues ascending.
  Eigen::Vector3d eigenvalues;
  Eigen::Matrix3d eigenvectors;
};

// Two passes: validation, sum and scale; then the centred moments. Checks
// count, finiteness and shape for `kind`; `caller` prefixes messages.
Status ComputeMoments(const char* caller, const Eigen::Vector3d* points,
                      std::size_t count, FitKind kind, Moments* m) {
  const Prefix prefix{caller};
  const bool fixed_radius = kind != FitKind::kSphere;
  if (points == nullptr && count > 0) {
    return Status::InvalidArgument(prefix + "points is null");
  }
  const std::size_t min_points = kind == FitKind::kFixedGivenStart ? 3 : 4;
  if (count < min_points) {
    const char* what =
        kind == FitKind::kSphere ? "to fit a sphere (centre and radius)"
        : kind == FitKind::kFixedAlgebraic
            ? "to start a fixed-radius fit from the algebraic fit (3 will do "
              "with an initial centre)"
            : "to fit a centre with a fixed radius";
    return Status::InvalidArgument(prefix + "need at least " +
                                   std::to_string(min_points) + " points " +
                                   what + ", got " + std::to_string(count));
  }

  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  double scale = 0.0;
  for (std::size_t i = 0; i < count; ++i) {
    const Eigen::Vector3d& x = points[i];
    if (!x.allFinite()) {
      return Status::InvalidArgument(prefix + "point " + std::to_string(i) +
                                     " has a non-finite coordinate " +
                                     FormatPoint(x));
    }
    sum += x;
    scale = std::max(scale, x.cwiseAbs().maxCoeff());
  }
  const double n = static_cast<double>(count);
  m->shift = sum / n;
  m->scale = scale;

  Eigen::Vector3d sum_y = Eigen::Vector3d::Zero();
  Eigen::Matrix3d sum_yy = Eigen::Matrix3d::Zero();
  Eigen::Vector3d sum_q_y = Eigen::Vector3d::Zero();
  double sum_q = 0.0;
  for (std::size_t i = 0; i < count; ++i) {
    const Eigen::Vector3d y = points[i] - m->shift;
    const double q = y.squaredNorm();
    sum_y += y;
    sum_yy.noalias() += y * y.transpose();
    sum_q_y += q * y;
    sum_q += q;
  }
  m->mean_y = sum_y / n;
  m->scatter = sum_yy / n - m->mean_y * m->mean_y.transpose();
  m->mean_q_y = sum_q_y / n;
  m->mean_q = sum_q / n;

  if (!m->scatter.allFinite() || !std::isfinite(m->mean_q)) {
    return Status::InvalidArgument(
        prefix + "the points' squared distances from their mean overflow " +
        "(largest coordinate " + FormatDouble(scale) + " mm)");
  }

  // Shape, from the scatter's eigenvalues l3 <= l2 <= l1 (ascending here).
  const double rms_spread = std::sqrt(std::max(m->scatter.trace(), 0.0));
  if (!(rms_spread > kSphereFitMinAbsoluteSpread * scale)) {
    return Status::InvalidArgument(
        prefix + "the points coincide: their RMS distance from their mean, " +
        FormatDouble(rms_spread) + " mm, is below sqrt(epsilon) times their " +
        "largest coordinate (" + FormatDouble(scale) + " mm)");
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(m->scatter);
  if (eigen.info() != Eigen::Success) {
    return Status::NumericalError(prefix +
                                  "the eigen-decomposition of the points' "
                                  "scatter did not converge");
  }
  m->eigenvalues = eigen.eigenvalues();
  m->eigenvectors = eigen.eigenvectors();
  const Eigen::Vector3d l = m->eigenvalues.cwiseMax(0.0);
  const double across_line = std::sqrt(l(1) / l(2));
  if (!(across_line > kSphereFitMinRelativeSpread)) {
    return Status::InvalidArgument(
        prefix + "the points are collinear: their RMS distance from their " +
        "best-fit line is " + FormatDouble(across_line) +
        " of their RMS extent along it (threshold " +
        FormatDouble(kSphereFitMinRelativeSpread) + ")" +
        (fixed_radius ? "; points on a line leave the centre free to turn "
                        "about it"
                      : ""));
  }
  if (kind != FitKind::kFixedGivenStart) {
    const double across_plane = std::sqrt(l(0) / l(2));
    if (!(across_plane > kSphereFitMinRelativeSpread)) {
      return Status::InvalidArgument(
          prefix + "the points are coplanar: their RMS distance from their " +
          "best-fit plane is " + FormatDouble(across_plane) +
          " of their RMS extent (threshold " +
          FormatDouble(kSphereFitMinRelativeSpread) + "); " +
          (fixed_radius
               ? "two mirror-image centres, one either side of the plane, "
                 "fit them: pass an initial centre to choose the side"
               : "points on one plane (one scanned circle, say) do not "
                 "determine a sphere"));
    }
  }
  return Status::Ok();
}

// The algebraic fit on the centred moments: returns the centre offset from
// m.shift and the radius. Normal equations of |y|^2 = 2 c'.y + d, divided by
// n, with d eliminated:  scatter * c' = (mean_q_y - mean_q * mean_y) / 2.
// Solved on the eigen-decomposition: the scatter is symmetric positive
// definite (ComputeMoments checked its smallest eigenvalue).
Status SolveAlgebraic(const char* caller, const Moments& m,
                      Eigen::Vector3d* offset, double* radius) {
  const Eigen::Vector3d rhs = 0.5 * (m.mean_q_y - m.mean_q * m.mean_y);
  const Eigen::Matrix3d& v = m.eigenvectors;
  const Eigen::Vector3d c =
      v * (v.transpose() * rhs).cwiseQuotient(m.eigenvalues);
  // rho^2 = d + |c'|^2 = mean |y - c'|^2 > 0.
  const double rho2 = m.mean_q - 2.0 * m.mean_y.dot(c) + c.squaredNorm();
  if (!c.allFinite() || !std::isfinite(rho2) || !(rho2 > 0.0)) {
    return Status::NumericalError(std::string(caller) +
                                  ": the algebraic sphere fit failed");
  }
  *offset = c;
  *radius = std::sqrt(rho2);
  return Status::Ok();
}

// Residual statistics of a sphere (centre offset from shift) over the points.
void ResidualStats(const Eigen::Vector3d* points, std::size_t count,
                   const Eigen::Vector3d& shift, const Eigen::Vector3d& offset,
                   double radius, double* rms, double* max_abs) {
  double sum_r2 = 0.0;
  double max_r = 0.0;
  for (std::size_t i = 0; i < count; ++i) {
    const double r = ((points[i] - shift) - offset).norm() - radius;
    sum_r2 += r * r;
    max_r = std::max(max_r, std::abs(r));
  }
  *rms = std::sqrt(sum_r2 / static_cast<double>(count));
  *max_abs = max_r;
}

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

// How a minimisation ended.
enum class Outcome {
  kConverged,     // the step fell below the tolerance
  kNotConverged,  // the iteration limit (or the damping limit) was reached
  kSingular,      // the undamped normal equations are singular
};

struct MinimizeSummary {
  Outcome outcome = Outcome::kNotConverged;
  int iterations = 0;
  double last_step = std::numeric_limits<double>::infinity();  // max |step|
  double rcond = 0.0;  // of the normal matrix, when kSingular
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
    // The step's own rounding error, its floor: with e_i ~ 4 eps rho_scale
    // the error of each residual, H = J^T J ~ n (rows of J are O(1)) and
    // lambda_min(H) ~ n * rcond, |H^-1 J^T e| ~ 4 eps rho_scale / sqrt(rcond).
    // A step below it is rounding noise: the iterate is as good as double
    // makes it, whatever the tolerance asked.
    const double rounding_floor =
        kRoundingFloorFactor * kEpsilon * rho_scale / std::sqrt(rcond);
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

// Turns a minimisation into a fit and a status. `offset` is the centre less
// shift. Fills *fit unless the normal equations were singular or the result
// is not finite.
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

Status CheckCommon(const char* caller, const SphereFitOptions* options,
                   SphereFit* fit) {
  if (fit == nullptr) {
    return Status::InvalidArgument(std::string(caller) + ": fit is null");
  }
  std::string error;
  if (options != nullptr && !options->IsValid(&error)) {
    return Status::InvalidArgument(std::string(caller) +
                                   ": invalid options: " + error);
  }
  return Status::Ok();
}

Status CheckRadius(const char* caller, double radius) {
  if (!std::isfinite(radius) || !(radius > 0.0)) {
    return Status::InvalidArgument(std::string(caller) +
                                   ": the fixed radius must be positive and "
                                   "finite, got " +
                                   FormatDouble(radius));
  }
  return Status::Ok();
}

// The fixed-radius fit from a centre offset (from m.shift).
Status FitFixed(const char* caller, const Eigen::Vector3d* points,
                std::size_t count, double radius, const Moments& m,
                const Eigen::Vector3d& initial_offset,
                const SphereFitOptions& options, SphereFit* fit) {
  const double step_tolerance = options.parameter_tolerance * m.scale;
  Eigen::Vector3d p = initial_offset;
  const MinimizeSummary summary =
      Minimize<3>(points, count, m.shift, step_tolerance,
                  options.max_iterations, SphereModel<3>{radius}, &p);
  return FinishFit(caller, points, count, m.shift, step_tolerance, summary, p,
                   radius, fit);
}

// The sums of RefineSphere's normal equations at one iterate (J_i =
// [-u_i^T, -1], u_i the unit vector, r_i the residual):
//   J^T J = [sum u u^T, sum u; sum u^T, n],  -J^T r = [sum r u, sum r].
// T: double, or Eigen::Array4d for four points at a time (then Reduce adds
// the lanes).
template <typename T>
T ZeroOf() {
  if constexpr (std::is_same_v<T, double>) {
    return 0.0;
  } else {
    return T::Zero();
  }
}

template <typename T>
struct WarmSumsOf {
  T uxx = ZeroOf<T>(), uxy = ZeroOf<T>(), uxz = ZeroOf<T>(), uyy = ZeroOf<T>(),
    uyz = ZeroOf<T>(), uzz = ZeroOf<T>();
  T ux = ZeroOf<T>(), uy = ZeroOf<T>(), uz = ZeroOf<T>();
  T rx = ZeroOf<T>(), ry = ZeroOf<T>(), rz = ZeroOf<T>(), r1 = ZeroOf<T>(),
    cost = ZeroOf<T>();

  void Add(const T& x, const T& y, const T& z, const T& r) {
    uxx += x * x;
    uxy += x * y;
    uxz += x * z;
    uyy += y * y;
    uyz += y * z;
    uzz += z * z;
    ux += x;
    uy += y;
    uz += z;
    rx += r * x;
    ry += r * y;
    rz += r * z;
    r1 += r;
    cost += r * r;
  }
};
using WarmSums = WarmSumsOf<double>;

// Adds to `sums` the lane sums of four-point blocks kept as two pairs of
// lanes, `low` (lanes 0, 1) and `high` (2, 3), in Array4d::sum()'s order,
// (l0 + l2) + (l1 + l3).
void Reduce(const WarmSumsOf<Eigen::Array2d>& low,
            const WarmSumsOf<Eigen::Array2d>& high, WarmSums* sums) {
  sums->uxx += (low.uxx + high.uxx).sum();
  sums->uxy += (low.uxy + high.uxy).sum();
  sums->uxz += (low.uxz + high.uxz).sum();
  sums->uyy += (low.uyy + high.uyy).sum();
  sums->uyz += (low.uyz + high.uyz).sum();
  sums->uzz += (low.uzz + high.uzz).sum();
  sums->ux += (low.ux + high.ux).sum();
  sums->uy += (low.uy + high.uy).sum();
  sums->uz += (low.uz + high.uz).sum();
  sums->rx += (low.rx + high.rx).sum();
  sums->ry += (low.ry + high.ry).sum();
  sums->rz += (low.rz + high.rz).sum();
  sums->r1 += (low.r1 + high.r1).sum();
  sums->cost += (low.cost + high.cost).sum();
}

// RefineSphere's iteration for any layout of the points: `accumulate(shift,
// c, rho, &sums)` takes one pass at the centre shift + c, `scale()` returns
// the largest |coordinate| (the step tolerance's scale).
template <typename Accumulate, typename Scale>
Status RefineSphereFrom(std::size_t count, const SphereFitOptions& options,
                        const Accumulate& accumulate, const Scale& scale_of,
                        SphereFit* fit) {
  constexpr char kCaller[] = "RefineSphere";
  // A warm start converges in one or two steps; a start that needs more is
  // not warm, and the caller's cold fit (FitSphere) does better.
  constexpr int kMaxWarmIterations = 8;
  Status status = CheckCommon(kCaller, &options, fit);
  if (!status.ok()) return status;
  if (count < 4) {
    return Status::InvalidArgument(std::string(kCaller) +
                                   ": need at least 4 points, got " +
                                   std::to_string(count));
  }
  if (!fit->center.allFinite() || !std::isfinite(fit->radius) ||
      !(fit->radius > 0.0)) {
    return Status::InvalidArgument(
        std::string(kCaller) + ": the start is not a sphere: centre " +
        FormatPoint(fit->center) + ", radius " + FormatDouble(fit->radius));
  }
  // Gauss-Newton as Minimize's undamped steps, on the unknowns (c', rho)
  // about shift = the start's centre, with the normal equations accumulated
  // from their 14 distinct sums (WarmSums), one division a point.
  // The first pass also takes the coordinate scale of the step tolerance (as
  // ComputeMoments does for FitSphere); non-finite points show in the sums.
  const Eigen::Vector3d shift = fit->center;
  Eigen::Vector4d p(0.0, 0.0, 0.0, fit->radius);
  double scale = 0.0;
  double previous_cost = std::numeric_limits<double>::infinity();
  double previous_step = 0.0;
  double step_tolerance = 0.0;
  Eigen::LLT<Eigen::Matrix4d> llt;
  const double n = static_cast<double>(count);
  for (int iteration = 1; iteration <= kMaxWarmIterations; ++iteration) {
    const Eigen::Vector3d c = p.head<3>();
    const double rho = p(3);
    WarmSums s;
    accumulate(shift, c, rho, &s);
    if (iteration == 1) {
      scale = scale_of();
      step_tolerance = options.parameter_tolerance * scale;
    }
    // Non-finite points or a point at the centre: not a warm start's case.
    if (!std::isfinite(s.cost) || !std::isfinite(s.uxx + s.uyy + s.uzz) ||
        !std::isfinite(scale)) {
      return Status::NumericalError(std::string(kCaller) +
                                    ": non-finite residuals from this start");
    }
    // A step that raised the cost (outside the linear regime, where the
    // comparison is rounding noise; see Minimize): no warm start.
    const double rho_scale = std::abs(rho) + c.cwiseAbs().maxCoeff();
    if (s.cost > previous_cost &&
        previous_step > kLinearRegimeStep * rho_scale) {
      return Status::NumericalError(std::string(kCaller) +
                                    ": a step raised the cost");
    }
    Eigen::Matrix4d jtj;
    jtj << s.uxx, s.uxy, s.uxz, s.ux, s.uxy, s.uyy, s.uyz, s.uy, s.uxz, s.uyz,
        s.uzz, s.uz, s.ux, s.uy, s.uz, n;
    llt.compute(jtj);
    const double rcond = llt.info() == Eigen::Success ? llt.rcond() : 0.0;
    if (!(rcond >= kMinReciprocalCondition)) {
      return Status::NumericalError(std::string(kCaller) +
                                    ": singular normal equations");
    }
    const Eigen::Vector4d step =
        llt.solve(Eigen::Vector4d(s.rx, s.ry, s.rz, s.r1));
    const double step_size = step.cwiseAbs().maxCoeff();
    const double rounding_floor =
        kRoundingFloorFactor * kEpsilon * rho_scale / std::sqrt(rcond);
    p += step;
    if (step_size <= std::max(step_tolerance, rounding_floor)) {
      if (!p.allFinite() || !(p(3) > 0.0)) break;
      fit->center = shift + p.head<3>();
      fit->radius = p(3);
      fit->rms = -1.0;
      fit->max_abs_residual = -1.0;
      fit->iterations = iteration;
      fit->converged = true;
      return Status::Ok();
    }
    previous_cost = s.cost;
    previous_step = step_size;
  }
  return Status::NumericalError(std::string(kCaller) +
                                ": no convergence from this start");
}

}  // namespace

bool SphereFitOptions::IsValid(std::string* error) const {
  auto fail = [error](const std::string& message) {
    if (error != nullptr) *error = message;
    return false;
  };
  if (max_iterations < 1) {
    return fail("max_iterations must be >= 1, got " +
                std::to_string(max_iterations));
  }
  if (!std::isfinite(parameter_tolerance) || !(parameter_tolerance > 0.0) ||
      !(parameter_tolerance < 1.0)) {
    return fail("parameter_tolerance must be in (0, 1), got " +
                FormatDouble(parameter_tolerance));
  }
  return true;
}

std::string SphereFit::BriefReport() const {
  return "center " + FormatPoint(center) + " mm, radius " +
         FormatDouble(radius) + " mm, rms " + FormatDouble(rms) +
         " mm, max |residual| " + FormatDouble(max_abs_residual) + " mm, " +
         std::to_string(iterations) + " iterations, " +
         (converged ? "converged" : "NOT converged");
}

Status AlgebraicSphereFit(const Eigen::Vector3d* points, std::size_t count,
                          SphereFit* fit) {
  constexpr char kCaller[] = "AlgebraicSphereFit";
  Status status = CheckCommon(kCaller, nullptr, fit);
  if (!status.ok()) return status;
  Moments m;
  status = ComputeMoments(kCaller, points, count, FitKind::kSphere, &m);
  if (!status.ok()) return status;
  Eigen::Vector3d offset;
  double radius = 0.0;
  status = SolveAlgebraic(kCaller, m, &offset, &radius);
  if (!status.ok()) return status;
  fit->center = m.shift + offset;
  fit->radius = radius;
  ResidualStats(points, count, m.shift, offset, radius, &fit->rms,
                &fit->max_abs_residual);
  fit->iterations = 0;
  fit->converged = true;
  return Status::Ok();
}

Status AlgebraicSphereFit(const std::vector<Eigen::Vector3d>& points,
                          SphereFit* fit) {
  return AlgebraicSphereFit(points.data(), points.size(), fit);
}

Status FitSphere(const Eigen::Vector3d* points, std::size_t count,
                 const SphereFitOptions& options, SphereFit* fit) {
  constexpr char kCaller[] = "FitSphere";
  Status status = CheckCommon(kCaller, &options, fit);
  if (!status.ok()) return status;
  Moments m;
  status = ComputeMoments(kCaller, points, count, FitKind::kSphere, &m);
  if (!status.ok()) return status;
  Eigen::Vector4d p;
  Eigen::Vector3d offset;
  status = SolveAlgebraic(kCaller, m, &offset, &p(3));
  if (!status.ok()) return status;
  p.head<3>() = offset;

  const double step_tolerance = options.parameter_tolerance * m.scale;
  const MinimizeSummary summary =
      Minimize<4>(points, count, m.shift, step_tolerance,
                  options.max_iterations, SphereModel<4>{0.0}, &p);
  return FinishFit(kCaller, points, count, m.shift, step_tolerance, summary,
                   p.head<3>(), p(3), fit);
}

Status FitSphere(const std::vector<Eigen::Vector3d>& points,
                 const SphereFitOptions& options, SphereFit* fit) {
  return FitSphere(points.data(), points.size(), options, fit);
}

Status RefineSphere(const Eigen::Vector3d* points, std::size_t count,
                    const SphereFitOptions& options, SphereFit* fit) {
  if (points == nullptr) count = 0;  // refused below with the count
  auto accumulate = [points, count](const Eigen::Vector3d& shift,
                                    const Eigen::Vector3d& c, double rho,
                                    WarmSums* sums) {
    WarmSums s;
    for (std::size_t i = 0; i < count; ++i) {
      const Eigen::Vector3d d = (points[i] - shift) - c;
      const double length = d.norm();
      const double inverse = 1.0 / length;
      s.Add(d(0) * inverse, d(1) * inverse, d(2) * inverse, length - rho);
    }
    *sums = s;
  };
  auto scale = [points, count]() {
    double scale = 0.0;
    for (std::size_t i = 0; i < count; ++i) {
      scale = std::max(scale, points[i].cwiseAbs().maxCoeff());
    }
    return scale;
  };
  return RefineSphereFrom(count, options, accumulate, scale, fit);
}

Status RefineSphere(const double* x, const double* y, const double* z,
                    std::size_t count, const SphereFitOptions& options,
                    SphereFit* fit) {
  if (x == nullptr || y == nullptr || z == nullptr) count = 0;
  // Four-point blocks in Eigen's fixed-size packets: the square roots,
  // divisions and sums vectorise; the tail goes to lane 0. Lanes 0-1 and 2-3
  // of the blocks are taken in two loops, so that each loop's 14 sums fit
  // one SSE2 register apiece: with all four lanes in one loop they took 28
  // of the 16 registers, and the spills made it 44 instructions a point
  // against 35. The same sums, lane for lane, as one four-lane loop.
  using Lanes = Eigen::Array4d;
  using ConstLanes = Eigen::Map<const Lanes>;
  using Pair = Eigen::Array2d;
  using ConstPair = Eigen::Map<const Pair>;
  const std::size_t blocked = count - count % 4;
  auto accumulate = [=](const Eigen::Vector3d& shift, const Eigen::Vector3d& c,
                        double rho, WarmSums* sums) {
    auto lanes = [&](std::size_t first, WarmSumsOf<Pair>* pair_sums) {
      WarmSumsOf<Pair> t;
      for (std::size_t i = first; i < blocked; i += 4) {
        const Pair dx = (ConstPair(x + i) - shift(0)) - c(0);
        const Pair dy = (ConstPair(y + i) - shift(1)) - c(1);
        const Pair dz = (ConstPair(z + i) - shift(2)) - c(2);
        const Pair length = (dx * dx + dy * dy + dz * dz).sqrt();
        const Pair inverse = length.inverse();
        t.Add(dx * inverse, dy * inverse, dz * inverse, length - rho);
      }
      *pair_sums = t;
    };
    WarmSumsOf<Pair> low, high;
    lanes(0, &low);
    lanes(2, &high);
    WarmSums s;
    for (std::size_t i = blocked; i < count; ++i) {
      const Eigen::Vector3d d = (Eigen::Vector3d(x[i], y[i], z[i]) - shift) - c;
      const double length = d.norm();
      const double inverse = 1.0 / length;
      s.Add(d(0) * inverse, d(1) * inverse, d(2) * inverse, length - rho);
    }
    Reduce(low, high, &s);
    *sums = s;
  };
  auto scale = [=]() {
    Lanes m = Lanes::Zero();
    for (std::size_t i = 0; i < blocked; i += 4) {
      m = m.max(ConstLanes(x + i).abs())
              .max(ConstLanes(y + i).abs())
              .max(ConstLanes(z + i).abs());
    }
    double scale = m.maxCoeff();
    for (std::size_t i = blocked; i < count; ++i) {
      scale = std::max({scale, std::abs(x[i]), std::abs(y[i]), std::abs(z[i])});
    }
    return scale;
  };
  return RefineSphereFrom(count, options, accumulate, scale, fit);
}

Status FitSphereFixedRadius(const Eigen::Vector3d* points, std::size_t count,
                            double radius, const SphereFitOptions& options,
                            SphereFit* fit) {
  constexpr char kCaller[] = "FitSphereFixedRadius";
  Status status = CheckCommon(kCaller, &options, fit);
  if (!status.ok()) return status;
  status = CheckRadius(kCaller, radius);
  if (!status.ok()) return status;
  Moments m;
  status = ComputeMoments(kCaller, points, count, FitKind::kFixedAlgebraic, &m);
  if (!status.ok()) return status;
  Eigen::Vector3d offset;
  double algebraic_radius = 0.0;
  status = SolveAlgebraic(kCaller, m, &offset, &algebraic_radius);
  if (!status.ok()) return status;
  return FitFixed(kCaller, points, count, radius, m, offset, options, fit);
}

Status FitSphereFixedRadius(const std::vector<Eigen::Vector3d>& points,
                            double radius, const SphereFitOptions& options,
                            SphereFit* fit) {
  return FitSphereFixedRadius(points.data(), points.size(), radius, options,
                              fit);
}

Status FitSphereFixedRadius(const Eigen::Vector3d* points, std::size_t count,
                            double radius,
                            const Eigen::Vector3d& initial_center,
                            const SphereFitOptions& options, SphereFit* fit) {
  constexpr char kCaller[] = "FitSphereFixedRadius";
  Status status = CheckCommon(kCaller, &options, fit);
  if (!status.ok()) return status;
  status = CheckRadius(kCaller, radius);
  if (!status.ok()) return status;
  if (!initial_center.allFinite()) {
    return Status::InvalidArgument(std::string(kCaller) +
                                   ": the initial centre is not finite " +
                                   FormatPoint(initial_center));
  }
  Moments m;
  status =
      ComputeMoments(kCaller, points, count, FitKind::kFixedGivenStart, &m);
  if (!status.ok()) return status;
  return FitFixed(kCaller, points, count, radius, m, initial_center - m.shift,
                  options, fit);
}

Status FitSphereFixedRadius(const std::vector<Eigen::Vector3d>& points,
                            double radius,
                            const Eigen::Vector3d& initial_center,
                            const SphereFitOptions& options, SphereFit* fit) {
  return FitSphereFixedRadius(points.data(), points.size(), radius,
                              initial_center, options, fit);
}

}  // namespace probecal
