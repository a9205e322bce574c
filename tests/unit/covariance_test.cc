// Uncertainty and identifiability at given parameters
// (calibration/covariance.h): standard deviations against sigma^2 (J^T J)^-1
// inverted directly, the residual sigma from the cost, a problem with a known
// null space named quantity by quantity, the sd threshold, the weighted
// problem's covariance scaled by its chi^2 / dof; under a robust loss the
// sandwich against B^-1 M B^-1 formed directly, and Huber's K^2 form where
// the bread is indefinite.
#include "calibration/covariance.h"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "calibration/normal_matrix.h"
#include "calibration/problem.h"

namespace probecal::internal {
namespace {

constexpr double kU = 0.5 * std::numeric_limits<double>::epsilon();
constexpr double kSphereRadius = 25.0;
constexpr double kTipRadius = 5.0;

// 200 points spread over a sphere (a Fibonacci lattice), the probe frame A
// = I, center 0, one orientation; deflection i of `deflection(i)`.
template <typename Deflection>
Dataset OnTheSphere(Deflection deflection) {
  Dataset data;
  const int n = 200;
  const double golden = 3.14159265358979323846 * (3.0 - std::sqrt(5.0));
  for (int i = 0; i < n; ++i) {
    const double z = 1.0 - (2.0 * i + 1.0) / n;
    const double r = std::sqrt(1.0 - z * z);
    const Eigen::Vector3d u(r * std::cos(golden * i), r * std::sin(golden * i),
                            z);
    const Eigen::Vector3d p = deflection(i, u);
    data.Add((kSphereRadius + kTipRadius) * u - p, p);
  }
  return data;
}

// The linear model's problem at A = I, center 0, the tip radius, with
// `loss` at `loss_scale`.
struct AtTruth {
  explicit AtTruth(const Dataset& points, LossType loss = LossType::kNone,
                   double loss_scale = 0.0, const NoiseOptions& noise = {})
      : data(points) {
    options.sphere_radius = kSphereRadius;
    options.loss = loss;
    if (loss != LossType::kNone) options.loss_scale = loss_scale;
    options.noise = noise;
    EXPECT_TRUE(SetParameters(options.model, Eigen::Matrix3d::Identity(),
                              Eigen::Vector3d::Zero(), kTipRadius,
                              {Eigen::Vector3d::Zero()}, 1, &params));
    sorted = SortByOrientation(data, 1);
    BuildProblem(options, sorted, &params, &problem);
    for (const Eigen::Vector3d& p : data.deflection_in_probe) {
      result.max_deflection = std::max(result.max_deflection, p.norm());
    }
  }

  void Fill(std::optional<double> sigma) {
    result.residuals.sigma =
        FillUncertainty(options, 1, data.size(), result.max_deflection, &params,
                        &problem, sigma, &result.uncertainty, &covariance);
  }

  Dataset data;
  CalibrationOptions options;
  Parameters params;
  SortedPoints sorted;
  ceres::Problem problem;
  CalibrationResult result;
  Eigen::MatrixXd covariance;
};

// Deflections of 0.05 and 0.3 mm along the normal and partly across it: a
// problem that determines all 13 unknowns.
Eigen::Vector3d Observable(int i, const Eigen::Vector3d& u) {
  const Eigen::Vector3d across = u.cross(Eigen::Vector3d(0.3, -0.5, 0.8));
  return (i % 2 == 0 ? 0.05 : 0.3) * (-u + 0.2 * across.normalized());
}

TEST(FillUncertainty, StandardDeviationsAreSigmaSquaredTimesTheInverse) {
  AtTruth at(OnTheSphere(Observable));
  // 0.01 um: the rotation about z, the weakest direction, stays below the
  // 1 um threshold.
  constexpr double kSigma = 1e-5;
  at.Fill(kSigma);
  const CalibrationResult& r = at.result;
  ASSERT_EQ(r.uncertainty.num_unknowns, 13);
  EXPECT_EQ(r.uncertainty.rank, 13);
  EXPECT_TRUE(r.uncertainty.determined);
  EXPECT_TRUE(r.uncertainty.undetermined.empty());
  EXPECT_EQ(r.residuals.sigma, kSigma);
  // J^T J (normal_matrix_test checks it) inverted by Cholesky, columns:
  // A row-major, center, tip radius.
  const std::vector<BlockColumns> columns = {{at.params.frames[0].data(), 0, 9, 9},
                                             {at.params.center, 9, 3, 3},
                                             {&at.params.tip_radii[0], 12, 1, 1}};
  Eigen::MatrixXd jtj;
  double cost = 0.0;
  AccumulateNormalMatrix(at.problem, columns,
                         Eigen::Matrix<double, 4, 3, Eigen::RowMajor>::Zero(),
                         13, 1, &jtj, &cost);
  const Eigen::MatrixXd cov =
      kSigma * kSigma *
      jtj.llt().solve(Eigen::MatrixXd::Identity(13, 13)).eval();
  // Both inverses err by about kappa(J^T J) u relative, kappa of the
  // column-scaled matrix (condition_number^2: Cholesky's error does not
  // depend on a column scaling, van der Sluis): 100 p kappa u bounds it on
  // the variance, the sd's is half that.
  ASSERT_TRUE(std::isfinite(r.uncertainty.condition_number));
  const double tol = 100.0 * 13.0 * r.uncertainty.condition_number *
                     r.uncertainty.condition_number * kU;
  ASSERT_LT(tol, 1e-6);
  for (int e = 0; e < 9; ++e) {
    EXPECT_NEAR(r.uncertainty.frame().matrix_sd(e / 3, e % 3),
                std::sqrt(cov(e, e)), tol * std::sqrt(cov(e, e)))
        << "matrix entry " << e;
  }
  for (int j = 0; j < 3; ++j) {
    EXPECT_NEAR(r.uncertainty.sphere_center_sd(j), std::sqrt(cov(9 + j, 9 + j)),
                tol * std::sqrt(cov(9 + j, 9 + j)));
  }
  EXPECT_NEAR(r.uncertainty.frame().tip_radius_sd, std::sqrt(cov(12, 12)),
              tol * std::sqrt(cov(12, 12)));
}

// Scale noise alone weights every residual by the constant 1 / sigma0: the
// weighted problem's J and residuals are the plain ones over sigma0, so its
// covariance scaled by chi^2 / dof is the plain one scaled by the residual
// variance, and its sigma (sqrt(chi^2 / dof)) the plain one over sigma0. The
// two differ by the rounding of the weights' division and of the
// eigen-decomposition (condition numbers ~100 here): 1e-10 relative.
constexpr double kWeightsRelTol = 1e-10;

TEST(FillUncertainty, ConstantWeightsScaleByChiSquaredPerDof) {
  NoiseOptions noise;
  noise.scale = 1e-3;
  AtTruth plain(OnTheSphere(Observable));
  AtTruth weighted(OnTheSphere(Observable), LossType::kNone, 0.0, noise);
  // Off the truth by 1 um in the tip radius: residuals of -1 um.
  plain.params.tip_radii[0] += 1e-3;
  weighted.params.tip_radii[0] += 1e-3;
  plain.Fill(std::nullopt);
  weighted.Fill(std::nullopt);
  EXPECT_NEAR(weighted.result.residuals.sigma,
              plain.result.residuals.sigma / *noise.scale,
              kWeightsRelTol * plain.result.residuals.sigma / *noise.scale);
  EXPECT_TRUE(weighted.covariance.isApprox(plain.covariance, kWeightsRelTol));
  EXPECT_NEAR(weighted.result.uncertainty.frame().tip_radius_sd,
              plain.result.uncertainty.frame().tip_radius_sd,
              kWeightsRelTol * plain.result.uncertainty.frame().tip_radius_sd);
}

// At A = I every |A^T u_i| is 1, so the weights are 1 / sigma0, sigma0^2 =
// scale^2 + probe^2; on exact data at the truth (e_i = 0) their derivatives
// do not enter J, and the covariance with the noise taken as given (known
// sigma 1) is the plain one at sigma0 (the Cramer-Rao bound for that noise).
TEST(FillUncertainty, WithTheNoiseAsGivenTheBoundIsThePlainOneAtItsSigma) {
  NoiseOptions noise;
  noise.scale = 0.6e-3;
  noise.probe = 0.8e-3;
  const double sigma0 = 1e-3;  // sqrt(0.6^2 + 0.8^2) um
  AtTruth plain(OnTheSphere(Observable));
  AtTruth weighted(OnTheSphere(Observable), LossType::kNone, 0.0, noise);
  plain.Fill(sigma0);
  weighted.Fill(1.0);
  EXPECT_TRUE(weighted.covariance.isApprox(plain.covariance, kWeightsRelTol));
  EXPECT_TRUE(weighted.result.uncertainty.frame().matrix_sd.isApprox(
      plain.result.uncertainty.frame().matrix_sd, kWeightsRelTol));
}

TEST(FillUncertainty, ResidualSigmaFromTheCostWithoutAKnownSigma) {
  // Exact data off the truth by 1 um in the tip radius: every residual is
  // -1 um (to rounding, 1e-13 of it), so the residual variance is
  // 2 cost / (N - p) = N 1e-6 mm^2 / (N - 13).
  AtTruth at(OnTheSphere(Observable));
  at.params.tip_radii[0] += 1e-3;
  at.Fill(std::nullopt);
  const double n = static_cast<double>(at.data.size());
  const double expected = 1e-3 * std::sqrt(n / (n - 13.0));
  EXPECT_NEAR(at.result.residuals.sigma, expected, 1e-9 * expected);
  // The sds scale with it: the same as with that sigma known, but for the
  // rounding of sigma^2 = residuals.sigma^2 against 2 cost / (N - p) (2 u)
  // carried through one product per covariance entry and the square root:
  // 8 u relative.
  const CalibrationResult fitted = at.result;
  at.result = CalibrationResult();
  at.result.max_deflection = fitted.max_deflection;
  at.Fill(fitted.residuals.sigma);
  EXPECT_NEAR(at.result.uncertainty.frame().tip_radius_sd,
              fitted.uncertainty.frame().tip_radius_sd,
              8.0 * kU * fitted.uncertainty.frame().tip_radius_sd);
  for (int e = 0; e < 9; ++e) {
    const double sd = fitted.uncertainty.frame().matrix_sd(e / 3, e % 3);
    EXPECT_NEAR(at.result.uncertainty.frame().matrix_sd(e / 3, e % 3), sd,
                8.0 * kU * sd);
  }
}

bool Lists(const CalibrationResult& r, const std::string& quantity,
           const std::string& reason) {
  for (const Undetermined& u : r.uncertainty.undetermined) {
    if (u.quantity == quantity) {
      return u.reason.find(reason) != std::string::npos;
    }
  }
  return false;
}

TEST(FillUncertainty, NamesTheQuantitiesOfANullSpace) {
  // Every deflection (0.1, 0, 0): the second and third columns of A never
  // act (their Jacobian columns are zero: 6 null directions), and A's first
  // column only shifts every tip center by 0.1 A e1, as the center does (3
  // more). Rank 13 - 9 = 4: the tip radius and three combinations.
  AtTruth at(OnTheSphere(
      [](int, const Eigen::Vector3d&) { return Eigen::Vector3d(0.1, 0, 0); }));
  at.Fill(1e-4);
  const CalibrationResult& r = at.result;
  EXPECT_EQ(r.uncertainty.rank, 4);
  EXPECT_FALSE(r.uncertainty.determined);
  EXPECT_TRUE(std::isinf(r.uncertainty.condition_number));
  const std::string kNull = "rank-deficient direction";
  for (int e = 0; e < 9; ++e) {
    const std::string name = "matrix[" + std::to_string(e / 3) + "][" +
                             std::to_string(e % 3) + "]";
    EXPECT_TRUE(Lists(r, name, kNull)) << name;
  }
  EXPECT_TRUE(Lists(r, "axes.y[0]", kNull));
  EXPECT_TRUE(Lists(r, "sphere_center[2]", kNull));
  for (const Undetermined& u : r.uncertainty.undetermined) {
    EXPECT_NE(u.quantity, "tip_radius") << u.reason;
  }
  EXPECT_LT(r.uncertainty.frame().tip_radius_sd, 1e-4);
}

TEST(FillUncertainty, AboveTheThresholdEveryQuantityIsListed) {
  // A threshold below every non-zero sd: all 9 matrix entries, 3 center
  // coordinates, the tip radius and 6 of the 9 unit-axis components, by
  // their sd. At A = I a unit axis' own component has a zero gradient (its
  // length is 1 to first order), so a zero sd: axes.x[0], y[1], z[2].
  AtTruth at(OnTheSphere(Observable));
  at.options.identifiability.undetermined_threshold = 1e-30;
  at.Fill(1e-4);
  EXPECT_EQ(at.result.uncertainty.rank, 13);
  EXPECT_FALSE(at.result.uncertainty.determined);
  EXPECT_EQ(at.result.uncertainty.undetermined.size(), 19u);
  for (const Undetermined& u : at.result.uncertainty.undetermined) {
    EXPECT_NE(u.reason.find("exceeds the threshold"), std::string::npos)
        << u.quantity << ": " << u.reason;
    EXPECT_NE(u.quantity, "axes.x[0]");
    EXPECT_NE(u.quantity, "axes.y[1]");
    EXPECT_NE(u.quantity, "axes.z[2]");
  }
  EXPECT_EQ(at.result.uncertainty.frame().unit_axes_sd.diagonal(),
            Eigen::Vector3d::Zero());
}

// Point i moved off the sphere along its normal by `residual(i)`.
template <typename Residual>
Dataset OffTheSphere(Residual residual) {
  Dataset data = OnTheSphere(Observable);
  for (std::size_t i = 0; i < data.size(); ++i) {
    const Eigen::Vector3d u =
        (data.scale_in_machine[i] + data.deflection_in_probe[i]).normalized();
    data.scale_in_machine[i] += residual(static_cast<int>(i)) * u;
  }
  return data;
}

// Residuals of +-0.5 um (a deterministic pattern) and every tenth point
// 5 um off: outliers for a 1 um Huber scale.
double Contaminated(int i) {
  if (i % 10 == 3) return (i % 20 == 3 ? 5e-3 : -5e-3);
  return 0.5e-3 * std::sin(1.7 * i + 0.3);
}

std::vector<BlockColumns> ColumnsOf(AtTruth* at) {
  return {{at->params.frames[0].data(), 0, 9, 9},
          {at->params.center, 9, 3, 3},
          {&at->params.tip_radii[0], 12, 1, 1}};
}

TEST(FillUncertainty, RobustLossGivesTheSandwich) {
  AtTruth at(OffTheSphere(Contaminated), LossType::kHuber, 1e-3);
  at.Fill(std::nullopt);
  const CalibrationUncertainty& u = at.result.uncertainty;
  EXPECT_EQ(u.rank, 13);
  // N / (N - p) B^-1 M B^-1 from the sums (normal_matrix_test checks them).
  Eigen::MatrixXd jtj;
  double cost = 0.0;
  RobustSums sums;
  AccumulateNormalMatrix(at.problem, ColumnsOf(&at),
                         Eigen::Matrix<double, 4, 3, Eigen::RowMajor>::Zero(),
                         13, 1, &jtj, &cost, &sums);
  const double n = static_cast<double>(at.data.size());
  const Eigen::MatrixXd bread_inverse =
      sums.bread.llt().solve(Eigen::MatrixXd::Identity(13, 13));
  const Eigen::MatrixXd cov =
      n / (n - 13.0) * bread_inverse * sums.meat * bread_inverse;
  // As the plain test: 100 p kappa^2 u on the variance, kappa of the bread
  // no worse than of J^T J by more than the inliers' share (0.9): 2x.
  const double tol = 2.0 * 100.0 * 13.0 * u.condition_number *
                     u.condition_number * kU;
  ASSERT_LT(tol, 1e-6);
  for (int e = 0; e < 9; ++e) {
    EXPECT_NEAR(u.frame().matrix_sd(e / 3, e % 3), std::sqrt(cov(e, e)),
                tol * std::sqrt(cov(e, e)))
        << "matrix entry " << e;
  }
  EXPECT_NEAR(u.frame().tip_radius_sd, std::sqrt(cov(12, 12)),
              tol * std::sqrt(cov(12, 12)));
  // The outliers (5 um, rho' = 0.2) barely count: the sandwich's tip-radius
  // sd is that of the inliers' 0.35 um rms, far below plain least squares'
  // with every residual (1.7 um rms).
  AtTruth plain(OffTheSphere(Contaminated));
  plain.Fill(std::nullopt);
  EXPECT_LT(u.frame().tip_radius_sd,
            0.5 * plain.result.uncertainty.frame().tip_radius_sd);
  // A known sigma is the Cramer-Rao bound: least squares' whatever the loss.
  AtTruth known(OffTheSphere(Contaminated), LossType::kHuber, 1e-3);
  known.Fill(1e-4);
  plain.result = CalibrationResult();
  plain.result.max_deflection = known.result.max_deflection;
  plain.Fill(1e-4);
  EXPECT_EQ(known.result.uncertainty.frame().matrix_sd,
            plain.result.uncertainty.frame().matrix_sd);
}

TEST(RobustCovariance, SandwichWherePositiveDefinite) {
  RobustSums sums;
  sums.count = 12;
  sums.bread = Eigen::Vector2d(2.0, 0.5).asDiagonal();
  sums.meat = (Eigen::Matrix2d() << 3.0, 1.0, 1.0, 2.0).finished();
  sums.sum_psi_prime = 9.0;
  sums.sum_psi_prime_squared = 9.0;
  sums.sum_psi_squared = 5.0;
  sums.sum_rho_prime = 10.0;
  Eigen::MatrixXd cov;
  const double sigma2 = RobustCovariance(
      sums, Eigen::Vector2d(1.0, 1.0), Eigen::Matrix2d::Identity(),
      Eigen::Vector2d(4.0, 1.0), 1e-6, &cov);
  const Eigen::Matrix2d b_inverse = Eigen::Vector2d(0.5, 2.0).asDiagonal();
  const Eigen::Matrix2d expected =
      12.0 / 10.0 * b_inverse * sums.meat * b_inverse;
  EXPECT_LT((cov - expected).cwiseAbs().maxCoeff(),
            16.0 * kU * expected.cwiseAbs().maxCoeff());
  // Huber's sigma^2: m = 0.75, var psi' = 0.75 - 0.5625, K = 1 + 2/12 / 3.
  const double k = 1.0 + (2.0 / 12.0) * (0.1875 / 0.5625);
  EXPECT_NEAR(sigma2, k * k * (5.0 / 10.0) / 0.5625, 8.0 * kU);
}

TEST(RobustCovariance, HubersFormWhereTheBreadIsIndefinite) {
  RobustSums sums;
  sums.count = 12;
  sums.bread = Eigen::Vector2d(3.0, -0.2).asDiagonal();
  sums.meat = Eigen::Matrix2d::Identity();
  sums.sum_psi_prime = 6.0;
  sums.sum_psi_prime_squared = 6.0;
  sums.sum_psi_squared = 5.0;
  sums.sum_rho_prime = 10.0;
  const Eigen::Vector2d information(4.0, 1.0);
  Eigen::MatrixXd cov;
  double sigma2 = RobustCovariance(sums, Eigen::Vector2d(1.0, 1.0),
                                   Eigen::Matrix2d::Identity(), information,
                                   1e-6, &cov);
  // m = 0.5, var psi' = 0.25, K = 1 + (2 / 12) 1 = 7/6.
  const double k = 7.0 / 6.0;
  EXPECT_NEAR(sigma2, k * k * 0.5 / 0.25, 8.0 * kU * sigma2);
  EXPECT_NEAR(cov(0, 0), sigma2 / 4.0, 8.0 * kU * sigma2);
  EXPECT_NEAR(cov(1, 1), sigma2, 8.0 * kU * sigma2);
  EXPECT_EQ(cov(0, 1), 0.0);
  // Mean psi' <= 0: the mean rho' (10 / 12) for m, K = 1.
  sums.sum_psi_prime = -1.0;
  sigma2 = RobustCovariance(sums, Eigen::Vector2d(1.0, 1.0),
                            Eigen::Matrix2d::Identity(), information, 1e-6,
                            &cov);
  const double m = 10.0 / 12.0;
  EXPECT_NEAR(sigma2, 0.5 / (m * m), 8.0 * kU * sigma2);
  EXPECT_NEAR(cov(1, 1), sigma2, 8.0 * kU * sigma2);
}

}  // namespace
}  // namespace probecal::internal
