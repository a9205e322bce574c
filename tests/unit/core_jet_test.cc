// The core's templates instantiated for Ceres' Jet: every model and apply
// path compiles for Jets, and the derivatives autodiff gets through them
// match central differences. Tolerance: central differences with step h have
// truncation error O(h^2 * |f'''|) ~ 1e-10 here and rounding O(eps / h) ~
// 1e-10, so 1e-8 separates a wrong derivative from noise.
#include <ceres/jet.h>
#include <gtest/gtest.h>

#include <limits>

#include "probecal/core/core.h"

namespace probecal::core {
namespace {

constexpr double kCentralDifferenceTol = 1e-8;
constexpr double kStep = 1e-6;

template <typename Model, int N>
void CheckModelDerivatives(const double (&params)[N]) {
  static_assert(N == Model::kNumParameters);
  using Jet = ceres::Jet<double, N>;
  Jet jet_params[N];
  for (int i = 0; i < N; ++i) jet_params[i] = Jet(params[i], i);
  Matrix3<Jet> a_jet;
  ASSERT_EQ(Model::MatrixFromParameters(jet_params, &a_jet), CoreStatus::kOk);
  for (int k = 0; k < N; ++k) {
    double plus[N], minus[N];
    for (int i = 0; i < N; ++i) plus[i] = minus[i] = params[i];
    plus[k] += kStep;
    minus[k] -= kStep;
    Matrix3<double> a_plus, a_minus;
    ASSERT_EQ(Model::MatrixFromParameters(plus, &a_plus), CoreStatus::kOk);
    ASSERT_EQ(Model::MatrixFromParameters(minus, &a_minus), CoreStatus::kOk);
    const Matrix3<double> numeric = (a_plus - a_minus) / (2 * kStep);
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) {
        EXPECT_NEAR(a_jet(r, c).v[k], numeric(r, c), kCentralDifferenceTol)
            << Model::kName << " d A(" << r << "," << c << ") / d p" << k;
      }
    }
  }
}

TEST(CoreJet, ModelDerivativesMatchCentralDifferences) {
  CheckModelDerivatives<Paper5Model>({0.998, 0.0199, 0.059, 0.999, -0.0338});
  CheckModelDerivatives<RigidModel>({0.9, 0.1, -0.2, 0.3});
  CheckModelDerivatives<LinearModel>({1, 0.1, 0, 0.2, 1, 0, 0, 0.3, 1});
}

TEST(CoreJet, InverseAndApplyCompileForJets) {
  using Jet = ceres::Jet<double, 4>;
  Matrix3<Jet> a = Matrix3<Jet>::Identity();
  Jet q[4], p5[5], l[9];
  EXPECT_EQ(RigidModel::ParametersFromMatrix(a, q), CoreStatus::kOk);
  EXPECT_EQ(Paper5Model::ParametersFromMatrix(a, p5), CoreStatus::kOk);
  EXPECT_EQ(LinearModel::ParametersFromMatrix(a, l), CoreStatus::kOk);
  Matrix3<Jet> axes;
  EXPECT_EQ(UnitAxes(a, &axes), CoreStatus::kOk);

  ProbeCalibration<Jet> cal;
  cal.SetIdentity();
  cal.tip_radius[0] = Jet(2.0, 3);  // d/d r
  const Vector3<Jet> s(Jet(0), Jet(0), Jet(25));
  const Vector3<Jet> p(Jet(0), Jet(0), Jet(0.05));
  Vector3<Jet> surface, tip;
  ASSERT_EQ(cal.SurfacePoint(s, p, 0, Jet(1e-3), &surface, &tip),
            CoreStatus::kOk);
  EXPECT_DOUBLE_EQ(surface(2).a, 25.05 - 2.0);
  EXPECT_DOUBLE_EQ(surface(2).v[3], -1.0);  // d surface_z / d r

  // The batched forms for Jets: the same values and derivatives.
  Vector3<Jet> batch_surface, batch_tip;
  BatchReport report;
  ASSERT_EQ(cal.SurfacePoints(s.data(), p.data(), 1, 0, Jet(1e-3),
                              batch_surface.data(), batch_tip.data(), nullptr,
                              &report),
            CoreStatus::kOk);
  EXPECT_EQ(report.first_non_finite, -1);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(batch_surface(i).a, surface(i).a);
    EXPECT_EQ(batch_surface(i).v, surface(i).v);
    EXPECT_EQ(batch_tip(i).a, tip(i).a);
  }
  ASSERT_EQ(cal.TipCenters(s.data(), p.data(), 1, 0, batch_tip.data()),
            CoreStatus::kOk);
  EXPECT_EQ(batch_tip(2).a, tip(2).a);
  const Vector3<Jet> bad(Jet(std::numeric_limits<double>::quiet_NaN()), Jet(0),
                         Jet(0));
  EXPECT_EQ(
      cal.TipCenters(bad.data(), p.data(), 1, 0, batch_tip.data(), &report),
      CoreStatus::kNonFinite);
  EXPECT_EQ(report.first_non_finite, 0);
}

}  // namespace
}  // namespace probecal::core
