// What every sphere fit of probecal/sphere_fit.h shares (src/sphere_fit.cc,
// src/sphere_fit/common.cc): options, null arguments, the brief report, and
// no allocation on success.
#include "probecal/sphere_fit.h"

#include <gtest/gtest.h>

#include <limits>
#include <string>

#include "sphere_fit_test_support.h"

// Counts operator new while enabled, to show that a successful fit allocates
// nothing (it runs thousands of times inside the calibration's optimizer).
// Eigen's dynamic-size storage would go through malloc, not counted here; the
// fit uses fixed-size Eigen only.
#include "allocation_counter.h"

using probecal::test::g_allocations;
using probecal::test::g_count_allocations;

namespace probecal {
namespace {

using ::probecal::test::CapPoints;
using ::probecal::test::Contains;
using ::probecal::test::GoodPoints;
using ::probecal::test::Rng;
using ::probecal::test::kPi;

TEST(SphereFitBadInputTest, NullPointers) {
  const auto good = GoodPoints();
  SphereFit fit;
  Status status = FitSphere(nullptr, 10, SphereFitOptions(), &fit);
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_TRUE(Contains(status, "points is null")) << status.message();
  status = FitSphere(good, SphereFitOptions(), nullptr);
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_TRUE(Contains(status, "fit is null")) << status.message();
  status = AlgebraicSphereFit(good, nullptr);
  EXPECT_TRUE(Contains(status, "fit is null")) << status.message();
  status = FitSphereFixedRadius(good, 10.0, SphereFitOptions(), nullptr);
  EXPECT_TRUE(Contains(status, "fit is null")) << status.message();
}

TEST(SphereFitBadInputTest, InvalidOptions) {
  std::string error;
  EXPECT_TRUE(SphereFitOptions().IsValid(&error)) << error;
  EXPECT_TRUE(SphereFitOptions().IsValid(nullptr));

  SphereFitOptions options;
  options.max_iterations = 0;
  EXPECT_FALSE(options.IsValid(&error));
  EXPECT_NE(error.find("max_iterations"), std::string::npos) << error;
  SphereFit fit;
  Status status = FitSphere(GoodPoints(), options, &fit);
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_TRUE(Contains(status, "invalid options: max_iterations"))
      << status.message();
  status = FitSphereFixedRadius(GoodPoints(), 10.0, options, &fit);
  EXPECT_TRUE(Contains(status, "invalid options")) << status.message();

  for (double tolerance :
       {0.0, -1e-12, 1.0, std::numeric_limits<double>::quiet_NaN(),
        std::numeric_limits<double>::infinity()}) {
    options = SphereFitOptions();
    options.parameter_tolerance = tolerance;
    EXPECT_FALSE(options.IsValid(&error)) << tolerance;
    EXPECT_NE(error.find("parameter_tolerance"), std::string::npos) << error;
    EXPECT_FALSE(options.IsValid(nullptr));
  }
  EXPECT_EQ(fit.radius, -1.0);
}

TEST(SphereFitTest, SuccessfulFitsDoNotAllocate) {
  auto rng = Rng(9);
  const Eigen::Vector3d center(250.0, 250.0, -250.0);
  const auto points = CapPoints(rng, center, 8.0, Eigen::Vector3d(1, 0, 1),
                                kPi / 2, 500, 0.002);
  const SphereFitOptions options;
  SphereFit fit;
  SphereFit fixed;
  SphereFit algebraic;
  g_allocations = 0;
  g_count_allocations = true;
  const bool ok =
      FitSphere(points, options, &fit).ok() &&
      FitSphereFixedRadius(points, 8.0, options, &fixed).ok() &&
      FitSphereFixedRadius(points, 8.0, center, options, &fixed).ok() &&
      AlgebraicSphereFit(points, &algebraic).ok();
  SphereFit warm = fit;
  const bool warm_ok =
      RefineSphere(points.data(), points.size(), options, &warm).ok();
  g_count_allocations = false;
  EXPECT_TRUE(ok);
  EXPECT_TRUE(warm_ok);
  EXPECT_EQ(g_allocations, 0u);
  EXPECT_NE(fit.BriefReport().find(", converged"), std::string::npos)
      << fit.BriefReport();
}

}  // namespace
}  // namespace probecal
