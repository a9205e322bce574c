// AlgebraicSphereFit (src/sphere_fit/algebraic.cc).
#include "probecal/sphere_fit.h"

#include <gtest/gtest.h>

#include <cstddef>
#include <string>
#include <vector>

#include "sphere_fit_test_support.h"

namespace probecal {
namespace {

using ::probecal::test::ForEachExactCase;
using ::probecal::test::SphereCase;
using ::probecal::test::kPi;

// The algebraic fit is exact for points exactly on a sphere: full sphere,
// hemisphere (a stem blocks the rest), and caps of 57, 17 and 5.7 degrees
// half-angle, far from the origin.
class AlgebraicExactSphereTest : public ::testing::TestWithParam<double> {};

TEST_P(AlgebraicExactSphereTest, RecoveredToRoundingFarFromOrigin) {
  ForEachExactCase(GetParam(), [](const SphereCase& c, double tol) {
    SphereFit algebraic;
    ASSERT_TRUE(AlgebraicSphereFit(c.points, &algebraic).ok());
    EXPECT_EQ(algebraic.iterations, 0);
    EXPECT_LE((algebraic.center - c.center).cwiseAbs().maxCoeff(), tol);
    EXPECT_NEAR(algebraic.radius, c.radius, tol);
  });
}

INSTANTIATE_TEST_SUITE_P(Caps, AlgebraicExactSphereTest,
                         ::testing::Values(kPi, kPi / 2, 1.0, 0.3, 0.1));

}  // namespace
}  // namespace probecal
