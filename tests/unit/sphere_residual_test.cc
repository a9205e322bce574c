// The Ceres cost functor's autodiff derivatives against central differences
// (as COLMAP checks its cost functions), for every model and
// with and without a head offset.
//
// Tolerance: central differences with step h = 1e-6 have truncation error
// h^2 |e'''| / 6 ~ 1e-13 (third derivatives of |v| are ~1/|v|^2 ~ 1e-3 here)
// and rounding error eps |e| / h ~ 3e-9 (|v| ~ 30 mm), so 1e-7 (relative to
// entries of order 1) separates a wrong derivative from noise.
#include "calibration/sphere_residual.h"

#include <ceres/ceres.h>
#include <gtest/gtest.h>

#include <random>
#include <vector>

namespace probecal::internal {
namespace {

constexpr double kStep = 1e-6;
constexpr double kDerivativeTol = 1e-7;

template <typename Model, bool kHasOffset>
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
  std::unique_ptr<ceres::CostFunction> cost(
      SphereRadiusResidual<Model, kHasOffset>::Create(
          scale.data(), deflection.data(), count, 25.0));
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
                    kDerivativeTol)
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
