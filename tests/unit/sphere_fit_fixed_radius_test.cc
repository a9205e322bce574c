// FitSphereFixedRadius, the centre with the radius fixed
// (src/sphere_fit/fixed_radius.cc): from the algebraic start or a given
// centre, on exact, noisy and one-circle data, and its own bad input.
#include "probecal/sphere_fit.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <cmath>
#include <cstddef>
#include <limits>
#include <string>
#include <vector>

#include "sphere_fit_test_support.h"

namespace probecal {
namespace {

using ::probecal::test::Contains;
using ::probecal::test::ExactTol;
using ::probecal::test::ForEachExactCase;
using ::probecal::test::ForEachNoisyCase;
using ::probecal::test::GoodPoints;
using ::probecal::test::MaxAbsCoordinate;
using ::probecal::test::NormalMatrix;
using ::probecal::test::SphereCase;
using ::probecal::test::kExactMaxIterations;
using ::probecal::test::kNoisySigma;
using ::probecal::test::kPi;
using ::probecal::test::kSigmaBound;

class FixedRadiusExactSphereTest : public ::testing::TestWithParam<double> {};

// Started from the algebraic fit's centre: exact data converge at once.
TEST_P(FixedRadiusExactSphereTest, RecoveredToRoundingFarFromOrigin) {
  ForEachExactCase(GetParam(), [](const SphereCase& c, double tol) {
    SphereFit fixed;
    ASSERT_TRUE(FitSphereFixedRadius(c.points.data(), c.points.size(),
                                     c.radius, SphereFitOptions(), &fixed)
                    .ok());
    EXPECT_TRUE(fixed.converged);
    EXPECT_LE(fixed.iterations, kExactMaxIterations);
    EXPECT_LE((fixed.center - c.center).cwiseAbs().maxCoeff(), tol);
    EXPECT_EQ(fixed.radius, c.radius);
  });
}

// Full sphere, hemisphere, and caps of 57, 17 and 5.7 degrees half-angle.
INSTANTIATE_TEST_SUITE_P(Caps, FixedRadiusExactSphereTest,
                         ::testing::Values(kPi, kPi / 2, 1.0, 0.3, 0.1));

class FixedRadiusNoisySphereTest : public ::testing::TestWithParam<double> {};

// Centre only, radius known: covariance sigma^2 (J_c^T J_c)^-1.
TEST_P(FixedRadiusNoisySphereTest, CenterWithinFewSigmaOfTruth) {
  ForEachNoisyCase(GetParam(), [](const SphereCase& c) {
    const Eigen::Matrix3d covariance_fixed =
        kNoisySigma * kNoisySigma *
        NormalMatrix(c.points, c.center).topLeftCorner<3, 3>().inverse();
    SphereFit fixed;
    ASSERT_TRUE(
        FitSphereFixedRadius(c.points, c.radius, SphereFitOptions(), &fixed)
            .ok());
    EXPECT_TRUE(fixed.converged);
    for (int k = 0; k < 3; ++k) {
      EXPECT_LE(std::abs(fixed.center(k) - c.center(k)),
                kSigmaBound * std::sqrt(covariance_fixed(k, k)));
    }
  });
}

INSTANTIATE_TEST_SUITE_P(Caps, FixedRadiusNoisySphereTest,
                         ::testing::Values(kPi, kPi / 2, 1.0));

// --- One circle: coplanar points and a fixed radius -----------------------

TEST(SphereFitTest, FixedRadiusOnOneCircleTakesTheInitialCentersSide) {
  const Eigen::Vector3d center(-310.0, 455.0, 120.0);
  const double radius = 12.5;
  const Eigen::Vector3d normal = Eigen::Vector3d(0.2, -0.3, 1.0).normalized();
  const Eigen::Vector3d u = normal.unitOrthogonal();
  const Eigen::Vector3d v = normal.cross(u);
  // A circle 30 degrees above the equator, over 200 degrees of arc (the
  // stem blocks the rest, docs/method.md M5).
  const double polar = kPi / 3;
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < 40; ++i) {
    const double phi = 200.0 / 180.0 * kPi * i / 39;
    points.push_back(center + radius * (std::sin(polar) * (std::cos(phi) * u +
                                                           std::sin(phi) * v) +
                                        std::cos(polar) * normal));
  }
  const double plane_offset = radius * std::cos(polar);
  const Eigen::Vector3d mirror = center + 2.0 * plane_offset * normal;
  const double tol = ExactTol(MaxAbsCoordinate(points), kPi / 2);
  const SphereFitOptions options;

  SphereFit fit;
  Status status = FitSphereFixedRadius(points, radius, options, &fit);
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_TRUE(Contains(status, "coplanar")) << status.message();
  EXPECT_TRUE(Contains(status, "initial centre")) << status.message();
  status = FitSphere(points, options, &fit);
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_TRUE(Contains(status, "do not determine a sphere"))
      << status.message();

  // A start 3 mm off the truth, on its side of the plane.
  const Eigen::Vector3d offset(2.0, -1.0, 2.0);
  status = FitSphereFixedRadius(points, radius, center + offset, options, &fit);
  ASSERT_TRUE(status.ok()) << status.message();
  EXPECT_TRUE(fit.converged);
  EXPECT_LE((fit.center - center).cwiseAbs().maxCoeff(), tol);
  EXPECT_LE(fit.max_abs_residual, tol);
  // The same start about the mirror centre finds the mirror centre.
  status = FitSphereFixedRadius(points, radius, mirror + offset, options, &fit);
  ASSERT_TRUE(status.ok()) << status.message();
  EXPECT_LE((fit.center - mirror).cwiseAbs().maxCoeff(), tol);
  // Three points are enough with a start.
  const Eigen::Vector3d three[] = {points[0], points[19], points[39]};
  status =
      FitSphereFixedRadius(three, 3, radius, center + offset, options, &fit);
  ASSERT_TRUE(status.ok()) << status.message();
  EXPECT_LE((fit.center - center).cwiseAbs().maxCoeff(), tol);
  // A start in the plane: nothing tells the sides apart.
  Eigen::Vector3d in_plane = Eigen::Vector3d::Zero();
  for (const auto& p : points) in_plane += p;
  in_plane /= points.size();
  SphereFit untouched;
  status = FitSphereFixedRadius(points, radius, in_plane, options, &untouched);
  EXPECT_EQ(status.code(), StatusCode::kNumericalError);
  EXPECT_TRUE(Contains(status, "singular")) << status.message();
  EXPECT_EQ(untouched.radius, -1.0);
}

// --- Bad input --------------------------------------------------------------

TEST(SphereFitBadInputTest, NonPositiveFixedRadius) {
  const auto points = GoodPoints();
  for (double radius : {0.0, -10.0, std::numeric_limits<double>::quiet_NaN(),
                        std::numeric_limits<double>::infinity()}) {
    SphereFit fit;
    Status status =
        FitSphereFixedRadius(points, radius, SphereFitOptions(), &fit);
    EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
    EXPECT_TRUE(Contains(status, "radius must be positive and finite"))
        << status.message();
    status = FitSphereFixedRadius(points, radius, points[0], SphereFitOptions(),
                                  &fit);
    EXPECT_TRUE(Contains(status, "radius must be positive and finite"))
        << status.message();
    EXPECT_EQ(fit.radius, -1.0);
  }
}

TEST(SphereFitBadInputTest, NonFiniteInitialCenter) {
  SphereFit fit;
  const Status status = FitSphereFixedRadius(
      GoodPoints(), 10.0,
      Eigen::Vector3d(0, std::numeric_limits<double>::quiet_NaN(), 0),
      SphereFitOptions(), &fit);
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_TRUE(Contains(status, "initial centre is not finite"))
      << status.message();
}

}  // namespace
}  // namespace probecal
