// What the sphere fit tests (tests/unit/sphere_fit*_test.cc) share: points
// on caps of spheres, exact and noisy cases, and the tolerances that go with
// them.
#ifndef PROBECAL_TESTS_UNIT_SPHERE_FIT_TEST_SUPPORT_H_
#define PROBECAL_TESTS_UNIT_SPHERE_FIT_TEST_SUPPORT_H_

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "probecal/sphere_fit.h"
#include "probecal/status.h"

namespace probecal {
namespace test {

inline constexpr double kEps = std::numeric_limits<double>::epsilon();
inline constexpr double kPi = 3.14159265358979323846;

// Exact data: the generated points are rounded to doubles, an error of half
// an ulp of the largest coordinate `scale` each; the radius is read from the
// cap's depth rho (1 - cos t), so that error reaches it magnified by
// 1 / (1 - cos t) (t <= pi/2). The worst error measured over 1600 random fits
// (t from pi to 0.006, radii 1-100 mm, centres within 1000 mm of the origin)
// was 0.27 eps * scale / (1 - cos t); 4 of them leaves a margin for other
// compilers and FMA while still catching the loss of one digit.
inline constexpr double kExactUlps = 4.0;
inline double ExactTol(double scale, double half_angle) {
  const double depth = 1.0 - std::cos(std::min(half_angle, kPi / 2));
  return kExactUlps * kEps * scale / depth;
}

// Noisy data: |estimate - truth| <= kSigmaBound standard deviations of the
// linearised covariance sigma^2 (J^T J)^-1 at the truth. 5 sd is exceeded
// with probability 6e-7 per component for Gaussian estimates; the seeds are
// fixed, so the test is deterministic either way.
inline constexpr double kSigmaBound = 5.0;

// Exact fits start at the answer: one step confirms it, two if the first
// lands on a rounding floor.
inline constexpr int kExactMaxIterations = 2;

inline std::mt19937_64 Rng(unsigned seed) { return std::mt19937_64(seed); }

// n points uniform in area on the cap of half-angle `half_angle` about
// `axis`, each moved along its normal by N(0, sigma).
inline std::vector<Eigen::Vector3d> CapPoints(
    std::mt19937_64& rng, const Eigen::Vector3d& center, double radius,
    const Eigen::Vector3d& axis, double half_angle, int n, double sigma = 0.0) {
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  std::normal_distribution<double> normal(0.0, 1.0);
  const Eigen::Vector3d w = axis.normalized();
  const Eigen::Vector3d u = w.unitOrthogonal();
  const Eigen::Vector3d v = w.cross(u);
  const double min_cos = std::cos(half_angle);
  std::vector<Eigen::Vector3d> points;
  points.reserve(n);
  for (int i = 0; i < n; ++i) {
    const double z = 1.0 - uniform(rng) * (1.0 - min_cos);
    const double s = std::sqrt(std::max(0.0, 1.0 - z * z));
    const double phi = 2.0 * kPi * uniform(rng);
    const Eigen::Vector3d n_i =
        s * std::cos(phi) * u + s * std::sin(phi) * v + z * w;
    const double e = sigma > 0.0 ? sigma * normal(rng) : 0.0;
    points.push_back(center + (radius + e) * n_i);
  }
  return points;
}

inline Eigen::Vector3d RandomDirection(std::mt19937_64& rng) {
  std::normal_distribution<double> normal(0.0, 1.0);
  return Eigen::Vector3d(normal(rng), normal(rng), normal(rng)).normalized();
}

inline double MaxAbsCoordinate(const std::vector<Eigen::Vector3d>& points) {
  double scale = 0.0;
  for (const auto& p : points) scale = std::max(scale, p.cwiseAbs().maxCoeff());
  return scale;
}

// The Gauss-Newton normal matrix at a sphere, free radius (4x4).
inline Eigen::Matrix4d NormalMatrix(const std::vector<Eigen::Vector3d>& points,
                             const Eigen::Vector3d& center) {
  Eigen::Matrix4d h = Eigen::Matrix4d::Zero();
  for (const auto& p : points) {
    Eigen::Vector4d j;
    j.head<3>() = -(p - center).normalized();
    j(3) = -1.0;
    h += j * j.transpose();
  }
  return h;
}

inline bool Contains(const Status& status, const std::string& text) {
  return status.message().find(text) != std::string::npos;
}

// A hemisphere of 40 points, off the origin.
inline std::vector<Eigen::Vector3d> GoodPoints() {
  auto rng = Rng(5);
  return CapPoints(rng, Eigen::Vector3d(120.0, -80.0, 400.0), 10.0,
                   Eigen::Vector3d::UnitZ(), kPi / 2, 40);
}

// A sphere and points on it.
struct SphereCase {
  Eigen::Vector3d center;
  double radius = 0.0;
  std::vector<Eigen::Vector3d> points;
};

// Calls check(c, tol) for 50 exact cases on caps of `half_angle` (centres
// within 1000 mm of the origin, radii 1-100 mm, 20 + 7 k points), tol their
// ExactTol, each under a trace naming the trial and the radius.
template <typename Check>
void ForEachExactCase(double half_angle, const Check& check) {
  auto rng = Rng(42);
  std::uniform_real_distribution<double> uniform(-1000.0, 1000.0);
  std::uniform_real_distribution<double> log_radius(0.0, std::log(100.0));
  for (int trial = 0; trial < 50; ++trial) {
    const Eigen::Vector3d center(uniform(rng), uniform(rng), uniform(rng));
    const double radius = std::exp(log_radius(rng));  // 1..100 mm
    const SphereCase c{center, radius,
                       CapPoints(rng, center, radius, RandomDirection(rng),
                                 half_angle, 20 + trial * 7)};
    SCOPED_TRACE("trial " + std::to_string(trial) + ", radius " +
                 std::to_string(radius));
    check(c, ExactTol(MaxAbsCoordinate(c.points), half_angle));
  }
}

// Calls check(c) for 10 noisy cases, each under a trace naming the trial:
// kNoisyPoints points with kNoisySigma noise on caps of `half_angle` of a
// 25 mm sphere, centres near (600, -450, 820) mm.
inline constexpr double kNoisySigma = 0.001;  // 1 um, a CMM's probing noise
inline constexpr int kNoisyPoints = 2000;
template <typename Check>
void ForEachNoisyCase(double half_angle, const Check& check) {
  auto rng = Rng(2024);
  const double radius = 25.0;
  for (int trial = 0; trial < 10; ++trial) {
    SCOPED_TRACE("trial " + std::to_string(trial));
    const Eigen::Vector3d center =
        Eigen::Vector3d(600.0, -450.0, 820.0) + 10.0 * RandomDirection(rng);
    const SphereCase c{center, radius,
                       CapPoints(rng, center, radius, RandomDirection(rng),
                                 half_angle, kNoisyPoints, kNoisySigma)};
    check(c);
  }
}

}  // namespace test
}  // namespace probecal

#endif  // PROBECAL_TESTS_UNIT_SPHERE_FIT_TEST_SUPPORT_H_
