// The checks every cold sphere fit makes on its points before solving
// (src/sphere_fit/moments.cc): count, finiteness and shape, and the
// conditioning behind the shape threshold. Each fit must refuse such points
// with the same message.
#include "probecal/sphere_fit.h"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <cstddef>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "sphere_fit_test_support.h"

namespace probecal {
namespace {

using ::probecal::test::CapPoints;
using ::probecal::test::Contains;
using ::probecal::test::ExactTol;
using ::probecal::test::GoodPoints;
using ::probecal::test::MaxAbsCoordinate;
using ::probecal::test::NormalMatrix;
using ::probecal::test::Rng;

// The conditioning claim behind kSphereFitMinRelativeSpread, measured: the
// normal matrix's condition is ~1.2 / tau^4, yet a cap just above the
// threshold is still fitted to rounding; one just below is refused.
TEST(SphereFitTest, ThinCapAtThresholdIsStillExact) {
  auto rng = Rng(7);
  const Eigen::Vector3d center(500.0, -700.0, 300.0);
  const double radius = 25.0;
  for (double half_angle : {0.01, 0.006}) {
    const auto points = CapPoints(rng, center, radius, Eigen::Vector3d(1, 2, 3),
                                  half_angle, 400);
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (const auto& p : points) mean += p;
    mean /= points.size();
    Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
    for (const auto& p : points) scatter += (p - mean) * (p - mean).transpose();
    const Eigen::Vector3d l =
        Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(scatter).eigenvalues();
    const double tau = std::sqrt(l(0) / l(2));
    const Eigen::Vector4d h = Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d>(
                                  NormalMatrix(points, center))
                                  .eigenvalues();
    const double condition = h(3) / h(0);
    SCOPED_TRACE("half-angle " + std::to_string(half_angle) + ", tau " +
                 std::to_string(tau) + ", condition " +
                 std::to_string(condition));
    ASSERT_GT(tau, kSphereFitMinRelativeSpread);
    EXPECT_NEAR(tau / half_angle, 0.28, 0.02);
    // Within a factor 3 of the documented 1.2 / tau^4.
    EXPECT_GT(condition * std::pow(tau, 4), 1.2 / 3);
    EXPECT_LT(condition * std::pow(tau, 4), 1.2 * 3);

    SphereFit fit;
    ASSERT_TRUE(FitSphere(points, SphereFitOptions(), &fit).ok());
    const double tol = ExactTol(MaxAbsCoordinate(points), half_angle);
    EXPECT_LE((fit.center - center).cwiseAbs().maxCoeff(), tol);
    EXPECT_NEAR(fit.radius, radius, tol);
  }
  // tau ~ 8e-4: refused.
  const auto thin =
      CapPoints(rng, center, radius, Eigen::Vector3d(1, 2, 3), 0.003, 400);
  SphereFit fit;
  const Status status = FitSphere(thin, SphereFitOptions(), &fit);
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_TRUE(Contains(status, "coplanar")) << status.message();
}

// --- Bad input --------------------------------------------------------------

// Runs the free, algebraic and (algebraic-start) fixed-radius fits and
// checks each fails with `code` and a message containing `text`, leaving the
// fit untouched.
void ExpectAllFail(const std::vector<Eigen::Vector3d>& points,
                   const std::string& text,
                   StatusCode code = StatusCode::kInvalidArgument) {
  SphereFit fit;
  const Status statuses[] = {
      FitSphere(points, SphereFitOptions(), &fit),
      AlgebraicSphereFit(points, &fit),
      FitSphereFixedRadius(points, 10.0, SphereFitOptions(), &fit),
  };
  for (const Status& status : statuses) {
    EXPECT_EQ(status.code(), code) << status.message();
    EXPECT_TRUE(Contains(status, text))
        << "'" << status.message() << "' lacks '" << text << "'";
  }
  EXPECT_EQ(fit.radius, -1.0);
  EXPECT_EQ(fit.rms, -1.0);
  EXPECT_EQ(fit.iterations, 0);
}

TEST(SphereFitBadInputTest, TooFewPoints) {
  const auto good = GoodPoints();
  for (std::size_t n = 0; n < 4; ++n) {
    SCOPED_TRACE(n);
    ExpectAllFail(std::vector<Eigen::Vector3d>(good.begin(), good.begin() + n),
                  "need at least 4 points");
  }
  SphereFit fit;
  Status status =
      FitSphereFixedRadius(good.data(), 3, 10.0, SphereFitOptions(), &fit);
  EXPECT_TRUE(Contains(status, "with an initial centre")) << status.message();
  for (std::size_t n = 0; n < 3; ++n) {
    status = FitSphereFixedRadius(good.data(), n, 10.0, good[0],
                                  SphereFitOptions(), &fit);
    EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
    EXPECT_TRUE(Contains(status, "need at least 3 points")) << status.message();
  }
}

TEST(SphereFitBadInputTest, NonFiniteCoordinates) {
  const double bad_values[] = {std::numeric_limits<double>::quiet_NaN(),
                               std::numeric_limits<double>::infinity(),
                               -std::numeric_limits<double>::infinity()};
  for (double bad : bad_values) {
    for (int k = 0; k < 3; ++k) {
      auto points = GoodPoints();
      points[17](k) = bad;
      ExpectAllFail(points, "point 17 has a non-finite coordinate");
      SphereFit fit;
      const Status status =
          FitSphereFixedRadius(points, 10.0, Eigen::Vector3d(120, -80, 400),
                               SphereFitOptions(), &fit);
      EXPECT_TRUE(Contains(status, "non-finite")) << status.message();
    }
  }
}

TEST(SphereFitBadInputTest, CoincidentPoints) {
  ExpectAllFail(std::vector<Eigen::Vector3d>(10, {1000.0, -500.0, 3.0}),
                "coincide");
  // Spread 1e-9 mm at 1000 mm: 6 digits of shape, below sqrt(eps).
  auto points = GoodPoints();
  for (auto& p : points) p = Eigen::Vector3d(1000, -500, 3) + 1e-10 * p;
  ExpectAllFail(points, "coincide");
}

TEST(SphereFitBadInputTest, OverflowingCoordinates) {
  auto points = GoodPoints();
  for (auto& p : points) p *= 1e160;  // finite, but |p|^2 is not
  ExpectAllFail(points, "overflow");
}

TEST(SphereFitBadInputTest, CollinearPoints) {
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < 20; ++i) {
    points.push_back(Eigen::Vector3d(900, 10, -30) +
                     0.37 * i * Eigen::Vector3d(1, 2, -2));
  }
  ExpectAllFail(points, "collinear");
  SphereFit fit;
  const Status status = FitSphereFixedRadius(
      points, 5.0, Eigen::Vector3d(900, 10, -20), SphereFitOptions(), &fit);
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_TRUE(Contains(status, "collinear")) << status.message();
}

TEST(SphereFitBadInputTest, CoplanarPoints) {
  auto rng = Rng(11);
  std::uniform_real_distribution<double> uniform(-20.0, 20.0);
  const Eigen::Vector3d normal = Eigen::Vector3d(1, -1, 3).normalized();
  const Eigen::Vector3d u = normal.unitOrthogonal();
  const Eigen::Vector3d v = normal.cross(u);
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < 50; ++i) {
    points.push_back(Eigen::Vector3d(-700, 650, 250) + uniform(rng) * u +
                     uniform(rng) * v);
  }
  ExpectAllFail(points, "coplanar");
  // Exactly on a plane and four points on a square.
  ExpectAllFail({{0, 0, 5}, {1, 0, 5}, {1, 1, 5}, {0, 1, 5}}, "coplanar");
}

}  // namespace
}  // namespace probecal
