// Probe models (docs/method.md M2): hand-computed matrices, orthonormality,
// round trips, the paper5 singularity, float and double through the same code.
#include "probecal/core/probe_model.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "test_tolerances.h"

namespace probecal::core {
namespace {

using test::kRoundingTol;

template <typename T>
class ProbeModelTest : public ::testing::Test {};
using Scalars = ::testing::Types<float, double>;
TYPED_TEST_SUITE(ProbeModelTest, Scalars);

TYPED_TEST(ProbeModelTest, Paper5HandComputed) {
  using T = TypeParam;
  // X = (2, 1, 0), Yj = 4, Yk = 1: Yi = -(1*4 + 0*1)/2 = -2,
  // Z = X x Y = (1*1 - 0*4, 0*(-2) - 2*1, 2*4 - 1*(-2)) = (1, -2, 10).
  const T params[5] = {T(2), T(1), T(0), T(4), T(1)};
  Matrix3<T> a;
  ASSERT_EQ(Paper5Model::MatrixFromParameters(params, &a), CoreStatus::kOk);
  Matrix3<T> expected;
  expected << T(2), T(-2), T(1),  //
      T(1), T(4), T(-2),          //
      T(0), T(1), T(10);
  EXPECT_LE((a - expected).cwiseAbs().maxCoeff(), kRoundingTol<T> * T(10));
}

TYPED_TEST(ProbeModelTest, Paper5UnitInputsGiveOrthonormalAxes) {
  using T = TypeParam;
  // The paper's true axes (docs/method.md M8), renormalised to unit length so
  // the orthonormality check is exact up to rounding.
  Vector3<T> x(T(0.998062), T(0.019898), T(0.058962));
  x.normalize();
  Vector3<T> y(T(-0.017928), T(0.999269), T(-0.033759));
  y -= x.dot(y) * x;  // Exactly orthogonal, then unit.
  y.normalize();
  const T params[5] = {x(0), x(1), x(2), y(1), y(2)};
  Matrix3<T> a;
  ASSERT_EQ(Paper5Model::MatrixFromParameters(params, &a), CoreStatus::kOk);
  const Matrix3<T> gram = a.transpose() * a;
  EXPECT_LE((gram - Matrix3<T>::Identity()).cwiseAbs().maxCoeff(),
            kRoundingTol<T>);
  EXPECT_GT(a.col(0).dot(internal::Cross<T>(a.col(1), a.col(2))), T(0));
  EXPECT_LE((a.col(1) - y).cwiseAbs().maxCoeff(), kRoundingTol<T>);
}

TYPED_TEST(ProbeModelTest, Paper5SingularAtXiZero) {
  using T = TypeParam;
  // A probe turned 90 degrees about Z: X = (0, 1, 0).
  const T params[5] = {T(0), T(1), T(0), T(0), T(1)};
  Matrix3<T> a = Matrix3<T>::Constant(T(7));
  EXPECT_EQ(Paper5Model::MatrixFromParameters(params, &a),
            CoreStatus::kSingular);
  EXPECT_EQ(a(0, 0), T(7)) << "output untouched on failure";
  // Just inside the threshold is still singular; just outside is fine.
  const T near[5] = {T(0.5e-3), T(1), T(0), T(0), T(1)};
  EXPECT_EQ(Paper5Model::MatrixFromParameters(near, &a), CoreStatus::kSingular);
  const T fine[5] = {T(2e-3), T(1), T(0), T(0), T(1)};
  EXPECT_EQ(Paper5Model::MatrixFromParameters(fine, &a), CoreStatus::kOk);
  EXPECT_TRUE(AllFinite(a));
  // The inverse refuses the 90-degree probe's matrix too.
  Matrix3<T> turned;
  turned << T(0), T(-1), T(0), T(1), T(0), T(0), T(0), T(0), T(1);
  T out[5];
  EXPECT_EQ(Paper5Model::ParametersFromMatrix(turned, out),
            CoreStatus::kSingular);
}

TYPED_TEST(ProbeModelTest, NonFiniteParametersAreReported) {
  using T = TypeParam;
  const T nan = std::numeric_limits<T>::quiet_NaN();
  Matrix3<T> a;
  const T p5[5] = {T(1), nan, T(0), T(1), T(0)};
  EXPECT_EQ(Paper5Model::MatrixFromParameters(p5, &a), CoreStatus::kNonFinite);
  const T q[4] = {T(1), T(0), nan, T(0)};
  EXPECT_EQ(RigidModel::MatrixFromParameters(q, &a), CoreStatus::kNonFinite);
  T l[9] = {T(1), T(0), T(0), T(0), T(1), T(0), T(0), T(0), T(1)};
  l[4] = std::numeric_limits<T>::infinity();
  EXPECT_EQ(LinearModel::MatrixFromParameters(l, &a), CoreStatus::kNonFinite);
}

TYPED_TEST(ProbeModelTest, RigidHandComputed) {
  using T = TypeParam;
  // 90 degrees about Z: q = (cos 45, 0, 0, sin 45); X -> Y, Y -> -X.
  const T h = std::sqrt(T(0.5));
  const T q[4] = {h, T(0), T(0), h};
  Matrix3<T> a;
  ASSERT_EQ(RigidModel::MatrixFromParameters(q, &a), CoreStatus::kOk);
  Matrix3<T> expected;
  expected << T(0), T(-1), T(0), T(1), T(0), T(0), T(0), T(0), T(1);
  EXPECT_LE((a - expected).cwiseAbs().maxCoeff(), kRoundingTol<T>);
  // A non-unit quaternion gives the same rotation.
  const T q3[4] = {T(3) * h, T(0), T(0), T(3) * h};
  Matrix3<T> a3;
  ASSERT_EQ(RigidModel::MatrixFromParameters(q3, &a3), CoreStatus::kOk);
  EXPECT_LE((a3 - expected).cwiseAbs().maxCoeff(), kRoundingTol<T>);
  const T zero[4] = {T(0), T(0), T(0), T(0)};
  EXPECT_EQ(RigidModel::MatrixFromParameters(zero, &a), CoreStatus::kSingular);
}

TYPED_TEST(ProbeModelTest, RigidRoundTripOverSO3) {
  using T = TypeParam;
  std::mt19937_64 rng(42);
  std::normal_distribution<double> normal;
  for (int trial = 0; trial < 500; ++trial) {
    // Uniform on SO(3): a normalised 4-D Gaussian. Includes 180-degree-ish
    // rotations where the trace branch of Shepperd's method is not taken.
    T q[4];
    double n = 0;
    double qd[4];
    for (double& v : qd) {
      v = normal(rng);
      n += v * v;
    }
    n = std::sqrt(n);
    const double sign = qd[0] < 0 ? -1.0 : 1.0;
    for (int i = 0; i < 4; ++i) q[i] = T(sign * qd[i] / n);
    Matrix3<T> a;
    ASSERT_EQ(RigidModel::MatrixFromParameters(q, &a), CoreStatus::kOk);
    T back[4];
    ASSERT_EQ(RigidModel::ParametersFromMatrix(a, back), CoreStatus::kOk)
        << "trial " << trial;
    for (int i = 0; i < 4; ++i) {
      EXPECT_NEAR(back[i], q[i], kRoundingTol<T>) << "trial " << trial;
    }
  }
  // A reflection and a scaled matrix are not rotations.
  Matrix3<T> reflection = Matrix3<T>::Identity();
  reflection(2, 2) = T(-1);
  T out[4];
  EXPECT_EQ(RigidModel::ParametersFromMatrix(reflection, out),
            CoreStatus::kNotRepresentable);
  EXPECT_EQ(RigidModel::ParametersFromMatrix(
                Matrix3<T>(T(1.01) * Matrix3<T>::Identity()), out),
            CoreStatus::kNotRepresentable);
}

TYPED_TEST(ProbeModelTest, Paper5RoundTrip) {
  using T = TypeParam;
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 200; ++trial) {
    T p[5] = {T(1.0 + 0.5 * u(rng)), T(0.3 * u(rng)), T(0.3 * u(rng)),
              T(1.0 + 0.2 * u(rng)), T(0.3 * u(rng))};
    Matrix3<T> a;
    ASSERT_EQ(Paper5Model::MatrixFromParameters(p, &a), CoreStatus::kOk);
    T back[5];
    ASSERT_EQ(Paper5Model::ParametersFromMatrix(a, back), CoreStatus::kOk);
    for (int i = 0; i < 5; ++i) EXPECT_EQ(back[i], p[i]);
    Matrix3<T> again;
    ASSERT_EQ(Paper5Model::MatrixFromParameters(back, &again), CoreStatus::kOk);
    EXPECT_EQ(again, a);
  }
  // A general matrix is not of paper5's form.
  Matrix3<T> general;
  general << T(1), T(0.1), T(0), T(0), T(1), T(0), T(0), T(0), T(1);
  T out[5];
  EXPECT_EQ(Paper5Model::ParametersFromMatrix(general, out),
            CoreStatus::kNotRepresentable);
}

TYPED_TEST(ProbeModelTest, LinearRoundTripIsRowMajor) {
  using T = TypeParam;
  const T p[9] = {T(1), T(2), T(3), T(4), T(5), T(6), T(7), T(8), T(9)};
  Matrix3<T> a;
  ASSERT_EQ(LinearModel::MatrixFromParameters(p, &a), CoreStatus::kOk);
  EXPECT_EQ(a(0, 1), T(2));
  EXPECT_EQ(a(1, 0), T(4));
  EXPECT_EQ(a(2, 2), T(9));
  T back[9];
  ASSERT_EQ(LinearModel::ParametersFromMatrix(a, back), CoreStatus::kOk);
  for (int i = 0; i < 9; ++i) EXPECT_EQ(back[i], p[i]);
}

TYPED_TEST(ProbeModelTest, UnitAxes) {
  using T = TypeParam;
  Matrix3<T> a;
  a << T(2), T(0), T(0), T(0), T(0), T(-3), T(0), T(0.5), T(0);
  Matrix3<T> axes;
  ASSERT_EQ(UnitAxes(a, &axes), CoreStatus::kOk);
  Matrix3<T> expected;
  expected << T(1), T(0), T(0), T(0), T(0), T(-1), T(0), T(1), T(0);
  EXPECT_EQ(axes, expected);
  a.col(1).setZero();
  EXPECT_EQ(UnitAxes(a, &axes), CoreStatus::kSingular);
}

TEST(ProbeModelDispatch, MatchesStaticModels) {
  EXPECT_EQ(NumParameters(ModelType::kPaper5), 5);
  EXPECT_EQ(NumParameters(ModelType::kRigid), 4);
  EXPECT_EQ(NumParameters(ModelType::kLinear), 9);
  EXPECT_EQ(DegreesOfFreedom(ModelType::kRigid), 3);
  EXPECT_STREQ(ModelName(ModelType::kPaper5), "paper5");
  EXPECT_STREQ(ModelName(ModelType::kRigid), "rigid");
  EXPECT_STREQ(ModelName(ModelType::kLinear), "linear");
  const double q[4] = {1, 0, 0, 0};
  Matrix3<double> a;
  ASSERT_EQ(MatrixFromParameters(ModelType::kRigid, q, &a), CoreStatus::kOk);
  EXPECT_EQ(a, Matrix3<double>::Identity());
  double back[4];
  ASSERT_EQ(ParametersFromMatrix(ModelType::kRigid, a, back), CoreStatus::kOk);
  EXPECT_EQ(back[0], 1.0);
}

}  // namespace
}  // namespace probecal::core
