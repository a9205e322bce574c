// RefineSphere, the geometric fit from a warm start
// (src/sphere_fit/refine.cc), on points and on coordinate arrays.
#include "probecal/sphere_fit.h"

#include <gtest/gtest.h>

#include <cstddef>
#include <vector>

#include "sphere_fit_test_support.h"

namespace probecal {
namespace {

using ::probecal::test::CapPoints;
using ::probecal::test::Rng;
using ::probecal::test::kPi;

// RefineSphere from a nearby sphere (a warm start, as the hybrid solver's
// consecutive trial frames give) reaches FitSphere's minimum: the same
// convergence test, so both are within the rounding of the step tolerance
// (64 epsilon of the coordinates); the fit's own scatter on noisy data is
// ~1e-13 mm here, so 1e-11 mm separates a different minimum from rounding.
TEST(SphereFitTest, RefineFromAWarmStartReachesTheSameMinimum) {
  constexpr double kSameMinimumTol = 1e-11;  // mm
  auto rng = Rng(31);
  for (const double sigma : {0.0, 0.002}) {
    const Eigen::Vector3d center(250.0, -120.0, -380.0);
    const auto points = CapPoints(rng, center, 30.0, Eigen::Vector3d(0, 1, 2),
                                  kPi / 2, 384, sigma);
    SphereFit cold;
    ASSERT_TRUE(FitSphere(points, SphereFitOptions(), &cold).ok());
    SphereFit warm;
    warm.center = cold.center + Eigen::Vector3d(3e-4, -2e-4, 1e-4);
    warm.radius = cold.radius + 2e-4;
    const Status status =
        RefineSphere(points.data(), points.size(), SphereFitOptions(), &warm);
    ASSERT_TRUE(status.ok()) << status.message();
    EXPECT_TRUE(warm.converged);
    EXPECT_LE(warm.iterations, 3);
    EXPECT_LT(warm.rms, 0.0) << "not computed";
    EXPECT_LE((warm.center - cold.center).cwiseAbs().maxCoeff(),
              kSameMinimumTol);
    EXPECT_NEAR(warm.radius, cold.radius, kSameMinimumTol);
  }
  // Not a sphere to start from, too few points: refused.
  const auto points = CapPoints(rng, Eigen::Vector3d::Zero(), 10.0,
                                Eigen::Vector3d(1, 0, 0), kPi, 10);
  SphereFit bad;
  EXPECT_EQ(RefineSphere(points.data(), points.size(), SphereFitOptions(), &bad)
                .code(),
            StatusCode::kInvalidArgument);
  bad.radius = 10.0;
  EXPECT_EQ(RefineSphere(points.data(), 3, SphereFitOptions(), &bad).code(),
            StatusCode::kInvalidArgument);
}

// The coordinate-array overload runs the same iteration four points at a
// time: only the order of its sums differs, so it agrees with the point
// overload to the rounding of the step tolerance (the same 1e-11 mm as
// above), for counts that are and are not multiples of 4, and refuses the
// same inputs.
TEST(SphereFitTest, RefineOnCoordinateArraysAgreesWithRefineOnPoints) {
  constexpr double kSameMinimumTol = 1e-11;  // mm
  auto rng = Rng(47);
  const Eigen::Vector3d center(250.0, -120.0, -380.0);
  for (const int count : {4, 7, 384, 385, 1027}) {
    const auto points = CapPoints(rng, center, 30.0, Eigen::Vector3d(0, 1, 2),
                                  kPi / 2, count, 0.002);
    std::vector<double> x, y, z;
    for (const Eigen::Vector3d& q : points) {
      x.push_back(q(0));
      y.push_back(q(1));
      z.push_back(q(2));
    }
    SphereFit start;
    start.center = center + Eigen::Vector3d(3e-4, -2e-4, 1e-4);
    start.radius = 30.0 + 2e-4;
    SphereFit on_points = start;
    SphereFit on_arrays = start;
    const Status a = RefineSphere(points.data(), points.size(),
                                  SphereFitOptions(), &on_points);
    const Status b = RefineSphere(x.data(), y.data(), z.data(), x.size(),
                                  SphereFitOptions(), &on_arrays);
    ASSERT_EQ(a.ok(), b.ok())
        << count << ": " << a.message() << " / " << b.message();
    if (!a.ok()) continue;  // 4 points on a cap: may be singular either way
    EXPECT_TRUE(on_arrays.converged) << count;
    EXPECT_LE((on_arrays.center - on_points.center).cwiseAbs().maxCoeff(),
              kSameMinimumTol)
        << count;
    EXPECT_NEAR(on_arrays.radius, on_points.radius, kSameMinimumTol) << count;
  }
  SphereFit bad;
  bad.radius = 10.0;
  const double coordinate[3] = {1.0, 2.0, 3.0};
  EXPECT_EQ(RefineSphere(coordinate, coordinate, coordinate, 3,
                         SphereFitOptions(), &bad)
                .code(),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(
      RefineSphere(nullptr, coordinate, coordinate, 8, SphereFitOptions(), &bad)
          .code(),
      StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace probecal
