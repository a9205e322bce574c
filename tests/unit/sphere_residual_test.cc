// The Ceres cost functor's autodiff derivatives against central differences
// (as COLMAP checks its cost functions), for every model, with and without a
// head offset, plain, noise-weighted and as the normal gain |A^T u|; the
// weighted residual and its derivatives against a hand computation.
//
// Tolerance: central differences with step h = 1e-6 have truncation error
// h^2 |e'''| / 6 ~ 1e-13 (third derivatives of |v| are ~1/|v|^2 ~ 1e-3 here)
// and rounding error eps |e| / h ~ 3e-9 (|v| ~ 30 mm), so 1e-7 (relative to
// entries of order 1) separates a wrong derivative from noise.
#include "calibration/sphere_residual.h"

#include <ceres/ceres.h>
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <random>
#include <vector>

namespace probecal::internal {
namespace {

constexpr double kStep = 1e-6;
constexpr double kDerivativeTol = 1e-7;

template <typename Model, bool kHasOffset,
          ResidualKind kKind = ResidualKind::kPlain>
void CheckDerivatives(std::vector<double> model_params) {
  std::mt19937_64 rng(11);
  std::normal_distribution<double> normal;
  std::vector<Eigen::Vector3d> scale, deflection;
  for (int i = 0; i < 7; ++i) {
    Eigen::Vector3d n(normal(rng), normal(rng), normal(rng));
    n.normalize();
    scale.push_back(Eigen::Vector3d(10, -20, 30) + 29.9 * n);
    deflection.push_back(0.1 * n + 0.02 * Eigen::Vector3d(normal(rng), 0, 0));
  }
  const int count = static_cast<int>(scale.size());
  // Weights of 2 um scale and 3 um probe noise: sigma_i >= 2 um, so the
  // weighted residuals and their derivatives are at most 1 / (2 um) = 500
  // times the plain ones, and the tolerance scales with that.
  const NoiseVariances noise{4e-6, 9e-6};
  const double magnitude =
      kKind == ResidualKind::kNoiseWeighted ? 1.0 / std::sqrt(4e-6) : 1.0;
  std::unique_ptr<ceres::CostFunction> cost(
      SphereRadiusResidual<Model, kHasOffset, kKind>::Create(
          scale.data(), deflection.data(), count, 25.0, noise));
  std::vector<std::vector<double>> blocks = {
      model_params, {10.1, -19.9, 30.2}, {4.9}};
  if (kHasOffset) blocks.push_back({0.3, -0.2, 0.1});
  std::vector<double*> ptrs;
  for (auto& b : blocks) ptrs.push_back(b.data());

  std::vector<double> residuals(count);
  std::vector<std::vector<double>> jacobians(blocks.size());
  std::vector<double*> jac_ptrs;
  for (std::size_t b = 0; b < blocks.size(); ++b) {
    jacobians[b].resize(count * blocks[b].size());
    jac_ptrs.push_back(jacobians[b].data());
  }
  ASSERT_TRUE(cost->Evaluate(ptrs.data(), residuals.data(), jac_ptrs.data()));
  for (std::size_t b = 0; b < blocks.size(); ++b) {
    for (std::size_t k = 0; k < blocks[b].size(); ++k) {
      const double saved = blocks[b][k];
      std::vector<double> plus(count), minus(count);
      blocks[b][k] = saved + kStep;
      ASSERT_TRUE(cost->Evaluate(ptrs.data(), plus.data(), nullptr));
      blocks[b][k] = saved - kStep;
      ASSERT_TRUE(cost->Evaluate(ptrs.data(), minus.data(), nullptr));
      blocks[b][k] = saved;
      for (int i = 0; i < count; ++i) {
        const double numeric = (plus[i] - minus[i]) / (2 * kStep);
        EXPECT_NEAR(jacobians[b][i * blocks[b].size() + k], numeric,
                    kDerivativeTol * magnitude)
            << Model::kName << " block " << b << " param " << k << " point "
            << i;
      }
    }
  }
}

TEST(SphereRadiusResidual, DerivativesMatchCentralDifferences) {
  CheckDerivatives<core::Paper5Model, false>({0.998, 0.02, 0.059, 1.0, -0.03});
  CheckDerivatives<core::Paper5Model, true>({0.998, 0.02, 0.059, 1.0, -0.03});
  CheckDerivatives<core::RigidModel, false>({0.9, 0.1, -0.2, 0.3});
  CheckDerivatives<core::RigidModel, true>({0.9, 0.1, -0.2, 0.3});
  CheckDerivatives<core::LinearModel, false>(
      {1.01, 0.02, -0.01, 0.03, 0.99, 0.0, -0.02, 0.01, 1.02});
  CheckDerivatives<core::LinearModel, true>(
      {1.01, 0.02, -0.01, 0.03, 0.99, 0.0, -0.02, 0.01, 1.02});
}

TEST(SphereRadiusResidual, WeightedAndGainDerivativesMatchCentralDifferences) {
  constexpr ResidualKind kWeighted = ResidualKind::kNoiseWeighted;
  constexpr ResidualKind kGain = ResidualKind::kNormalGain;
  const std::vector<double> paper5 = {0.998, 0.02, 0.059, 1.0, -0.03};
  const std::vector<double> rigid = {0.9, 0.1, -0.2, 0.3};
  const std::vector<double> linear = {1.01, 0.02, -0.01, 0.03, 0.99,
                                      0.0,  -0.02, 0.01, 1.02};
  CheckDerivatives<core::Paper5Model, true, kWeighted>(paper5);
  CheckDerivatives<core::RigidModel, false, kWeighted>(rigid);
  CheckDerivatives<core::LinearModel, false, kWeighted>(linear);
  CheckDerivatives<core::LinearModel, true, kWeighted>(linear);
  CheckDerivatives<core::RigidModel, true, kGain>(rigid);
  CheckDerivatives<core::LinearModel, false, kGain>(linear);
}

// One point through the linear model, by hand: v = s + A p - c,
// e = |v| - (R + r), u = v / |v|, g = A^T u, sigma^2 = scale^2 + probe^2 |g|^2,
// w = e / sigma. Derivatives: de/dA_rc = u_r p_c, de/dc = -u, de/dr = -1;
// d|g|^2/dA_rc = 2 g_c u_r + 2 ((I - u u^T) A g)_r p_c / |v| (through u),
// d|g|^2/dc = -2 (I - u u^T) A g / |v|; dw = de / sigma - e dsigma^2 /
// (2 sigma^3). The functor's values agree with these to rounding: 1e-12
// relative to w ~ 1e2 and its derivatives ~ 1e3.
TEST(SphereRadiusResidual, WeightedResidualIsTheHandComputation) {
  const Eigen::Vector3d s(3.0, -1.0, 29.0), p(0.02, -0.01, 0.05);
  Eigen::Matrix3d a;
  a << 1.05, 0.02, -0.01, 0.01, 0.95, 0.03, -0.02, 0.01, 1.10;
  const Eigen::Vector3d c(0.1, 0.2, -0.3);
  const double r = 4.95, radius = 25.0, scale_sd = 0.5e-3, probe_sd = 2e-3;
  const NoiseVariances noise{scale_sd * scale_sd, probe_sd * probe_sd};
  std::unique_ptr<ceres::CostFunction> cost(
      SphereRadiusResidual<core::LinearModel, false,
                           ResidualKind::kNoiseWeighted>::Create(&s, &p, 1,
                                                                 radius, noise));
  double theta[9], center[3] = {c(0), c(1), c(2)}, tip = r;
  for (int e = 0; e < 9; ++e) theta[e] = a(e / 3, e % 3);
  const double* ptrs[3] = {theta, center, &tip};
  double w = 0, d_theta[9], d_center[3], d_tip = 0;
  double* jacobians[3] = {d_theta, d_center, &d_tip};
  ASSERT_TRUE(cost->Evaluate(ptrs, &w, jacobians));

  const Eigen::Vector3d v = s + a * p - c;
  const double norm = v.norm();
  const double e = norm - (radius + r);
  const Eigen::Vector3d u = v / norm;
  const Eigen::Vector3d g = a.transpose() * u;
  const double sigma2 = noise.scale + noise.probe * g.squaredNorm();
  const double sigma = std::sqrt(sigma2);
  constexpr double kRelTol = 1e-12;
  EXPECT_NEAR(w, e / sigma, kRelTol * std::abs(e / sigma));
  const Eigen::Vector3d through_u =
      (Eigen::Matrix3d::Identity() - u * u.transpose()) * a * g / norm;
  auto weighted = [&](double de, double dg2) {
    return de / sigma - e * noise.probe * dg2 / (2 * sigma2 * sigma);
  };
  for (int row = 0; row < 3; ++row) {
    for (int col = 0; col < 3; ++col) {
      const double expected =
          weighted(u(row) * p(col),
                   2 * g(col) * u(row) + 2 * through_u(row) * p(col));
      EXPECT_NEAR(d_theta[3 * row + col], expected,
                  kRelTol * (1 + std::abs(expected)) / sigma)
          << row << col;
    }
    const double expected = weighted(-u(row), -2 * through_u(row));
    EXPECT_NEAR(d_center[row], expected, kRelTol / sigma) << row;
  }
  EXPECT_NEAR(d_tip, -1.0 / sigma, kRelTol / sigma);

  // The normal gain of the same point is |g|.
  std::unique_ptr<ceres::CostFunction> gain(
      SphereRadiusResidual<core::LinearModel, false,
                           ResidualKind::kNormalGain>::Create(&s, &p, 1,
                                                              radius));
  double gain_value = 0;
  ASSERT_TRUE(gain->Evaluate(ptrs, &gain_value, nullptr));
  EXPECT_NEAR(gain_value, g.norm(), 1e-15);
}

TEST(SphereRadiusResidual, ResidualIsDistanceMinusRadii) {
  // One point: s = (0, 0, 29.95), p = (0, 0, 0.05), A = I, c = 0, R + r = 30.
  const Eigen::Vector3d s(0, 0, 29.95), p(0, 0, 0.05);
  std::unique_ptr<ceres::CostFunction> cost(
      SphereRadiusResidual<core::LinearModel, false>::Create(&s, &p, 1, 25.0));
  double a[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1}, c[3] = {0, 0, 0.01}, r = 4.99;
  const double* ptrs[3] = {a, c, &r};
  double e = 0;
  ASSERT_TRUE(cost->Evaluate(ptrs, &e, nullptr));
  // |(0, 0, 30) - (0, 0, 0.01)| - 29.99 = 0.
  EXPECT_NEAR(e, 0.0, 1e-14);
}

TEST(SphereRadiusResidual, SingularPaper5IsRejected) {
  const Eigen::Vector3d s(0, 0, 30), p(0, 0, 0.05);
  std::unique_ptr<ceres::CostFunction> cost(
      SphereRadiusResidual<core::Paper5Model, false>::Create(&s, &p, 1, 25.0));
  double theta[5] = {0.0, 1.0, 0.0, 0.0, 1.0}, c[3] = {0, 0, 0}, r = 5;
  const double* ptrs[3] = {theta, c, &r};
  double e = 0;
  EXPECT_FALSE(cost->Evaluate(ptrs, &e, nullptr));
}

}  // namespace
}  // namespace probecal::internal
