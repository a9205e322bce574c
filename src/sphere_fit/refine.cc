// RefineSphere: the free geometric fit from a nearby sphere (a warm start),
// Gauss-Newton on the normal equations' 14 distinct sums, on points or on
// coordinate arrays four points at a time.
#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <string>
#include <type_traits>

#include "probecal/sphere_fit.h"
#include "sphere_fit/common.h"

namespace probecal {
namespace {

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
  Status status = internal::CheckCommon(kCaller, &options, fit);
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
        internal::FormatPoint(fit->center) + ", radius " +
        internal::FormatDouble(fit->radius));
  }
  // Gauss-Newton as Minimize's (geometric.cc) undamped steps, on the unknowns
  // (c', rho) about shift = the start's centre, with the normal equations
  // accumulated from their 14 distinct sums (WarmSums), one division a point.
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
        previous_step > internal::kLinearRegimeStep * rho_scale) {
      return Status::NumericalError(std::string(kCaller) +
                                    ": a step raised the cost");
    }
    Eigen::Matrix4d jtj;
    jtj << s.uxx, s.uxy, s.uxz, s.ux, s.uxy, s.uyy, s.uyz, s.uy, s.uxz, s.uyz,
        s.uzz, s.uz, s.ux, s.uy, s.uz, n;
    llt.compute(jtj);
    const double rcond = llt.info() == Eigen::Success ? llt.rcond() : 0.0;
    if (!(rcond >= internal::kMinReciprocalCondition)) {
      return Status::NumericalError(std::string(kCaller) +
                                    ": singular normal equations");
    }
    const Eigen::Vector4d step =
        llt.solve(Eigen::Vector4d(s.rx, s.ry, s.rz, s.r1));
    const double step_size = step.cwiseAbs().maxCoeff();
    const double rounding_floor = internal::RoundingFloor(rho_scale, rcond);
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
  // one SSE2 register apiece (all four lanes in one loop would need 28 of
  // the 16). The same sums, lane for lane, as one four-lane loop.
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

}  // namespace probecal
