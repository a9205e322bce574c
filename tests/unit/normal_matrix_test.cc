// The normal matrix of the calibration problem (calibration/normal_matrix.h)
// against J^T J formed directly from the Jacobian Ceres' Problem::Evaluate
// reports for the same residuals without a loss (in the tangent space of the
// quaternion), and a robust loss' sandwich sums against the same Jacobian
// rows weighted by psi' and psi^2 from the loss itself, on one thread and on
// two.
#include "calibration/normal_matrix.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <memory>
#include <vector>

#include "calibration/problem.h"
#include "probecal/simulation/simulate.h"
#include "support/sim_support.h"

namespace probecal::internal {
namespace {

constexpr double kU = 0.5 * std::numeric_limits<double>::epsilon();

// A problem at the truth of noisy data with two head orientations, with the
// columns of its blocks in the order the covariance counts them.
struct Fixture {
  Dataset data;
  SortedPoints sorted;
  Parameters params;
  ceres::Problem problem;
  ceres::Problem plain_problem;  // the same residuals without the loss
  std::unique_ptr<ceres::LossFunction> loss;  // as `problem`'s
  std::vector<BlockColumns> columns;
  std::vector<double*> blocks;  // in column order
  Eigen::Matrix<double, 4, 3, Eigen::RowMajor> plus_jacobian =
      Eigen::Matrix<double, 4, 3, Eigen::RowMajor>::Zero();
  int p = 0;

  Fixture(core::ModelType model, LossType loss) {
    const sim::Truth truth = test::TwoOrientationTruth();
    sim::ErrorModel errors;
    errors.seed = 4;
    errors.scale_noise_mm = 0.5e-3;  // beyond the loss scale: rho' < 1
    data = test::SimulateOrDie(truth, test::ObservablePlanWithStem(24), errors);
    CalibrationOptions options;
    options.model = model;
    options.sphere_radius = truth.sphere_radius;
    options.loss = loss;
    options.loss_scale = 0.3e-3;
    EXPECT_TRUE(SetParameters(model, truth.machine_from_probe,
                              truth.sphere_center, truth.tip_radius,
                              truth.offset_in_machine, 2, &params));
    sorted = SortByOrientation(data, 2);
    BuildProblem(options, sorted, &params, &problem);
    CalibrationOptions plain = options;
    plain.loss = LossType::kNone;
    BuildProblem(plain, sorted, &params, &plain_problem);
    if (loss == LossType::kHuber) {
      this->loss = std::make_unique<ceres::HuberLoss>(*options.loss_scale);
    } else if (loss == LossType::kCauchy) {
      this->loss = std::make_unique<ceres::CauchyLoss>(*options.loss_scale);
    }
    const int frame = core::DegreesOfFreedom(model);
    columns = {{params.frames[0].data(), 0, core::NumParameters(model), frame},
               {params.center, frame, 3, 3},
               {&params.tip_radii[0], frame + 3, 1, 1},
               {params.offsets[1].data(), frame + 4, 3, 3}};
    blocks = {params.frames[0].data(), params.center, &params.tip_radii[0],
              params.offsets[1].data()};
    if (model == core::ModelType::kRigid) {
      ceres::QuaternionManifold().PlusJacobian(params.frames[0].data(),
                                               plus_jacobian.data());
    }
    p = frame + 7;
  }

  // The plain Jacobian Ceres evaluates, dense, columns in `blocks`' order,
  // the residuals and the cost (with the loss).
  Eigen::MatrixXd CeresJacobian(Eigen::VectorXd* residuals, double* cost) {
    ceres::Problem::EvaluateOptions options;
    options.parameter_blocks = blocks;
    EXPECT_TRUE(problem.Evaluate(options, cost, nullptr, nullptr, nullptr));
    ceres::CRSMatrix crs;
    std::vector<double> e;
    double plain_cost = 0.0;
    EXPECT_TRUE(
        plain_problem.Evaluate(options, &plain_cost, &e, nullptr, &crs));
    *residuals = Eigen::Map<Eigen::VectorXd>(e.data(), e.size());
    Eigen::MatrixXd j = Eigen::MatrixXd::Zero(crs.num_rows, crs.num_cols);
    for (int r = 0; r < crs.num_rows; ++r) {
      for (int k = crs.rows[r]; k < crs.rows[r + 1]; ++k) {
        j(r, crs.cols[k]) = crs.values[k];
      }
    }
    return j;
  }

  void Accumulate(int num_threads, Eigen::MatrixXd* jtj, double* cost,
                  RobustSums* robust = nullptr) {
    AccumulateNormalMatrix(problem, columns, plus_jacobian, p, num_threads,
                           jtj, cost, robust);
  }
};

// The two sides sum the same N products w_k J_ki J_kj in different orders:
// each differs from the exact sum by at most N u sum_k |w_k J_ki J_kj|. The
// Jacobian entries themselves may differ by a few u where the two map the
// quaternion to its tangent space (a 4-term product), and the weights w_k
// (psi', psi^2) by a few u where one forms them from J^T e: 16 u covers
// those. So |ours - direct| <= 2 (N + 16) u (|J|^T |w| |J|)_ij; the cost and
// the scalar sums, sums of N terms, likewise.
void ExpectSameSum(const Eigen::MatrixXd& ours, const Eigen::MatrixXd& j,
                   const Eigen::VectorXd& w, double gamma, const char* what) {
  const Eigen::MatrixXd direct = j.transpose() * w.asDiagonal() * j;
  const Eigen::MatrixXd bound =
      gamma * (j.cwiseAbs().transpose() * w.cwiseAbs().asDiagonal() *
               j.cwiseAbs());
  ASSERT_EQ(ours.rows(), j.cols());
  ASSERT_EQ(ours.cols(), j.cols());
  for (int r = 0; r < j.cols(); ++r) {
    for (int c = 0; c < j.cols(); ++c) {
      EXPECT_LE(std::abs(ours(r, c) - direct(r, c)), bound(r, c))
          << what << " (" << r << ", " << c << ")";
      EXPECT_EQ(ours(r, c), ours(c, r));  // symmetric to the bit
    }
  }
}

void ExpectSameScalars(Fixture* f, const RobustSums& robust,
                       const Eigen::VectorXd& psi_prime,
                       const Eigen::VectorXd& psi_squared,
                       double sum_rho_prime, double gamma) {
  EXPECT_EQ(robust.count,
            static_cast<std::size_t>(f->problem.NumResidualBlocks()));
  EXPECT_NEAR(robust.sum_psi_prime, psi_prime.sum(),
              gamma * psi_prime.cwiseAbs().sum());
  EXPECT_NEAR(robust.sum_psi_prime_squared, psi_prime.squaredNorm(),
              gamma * psi_prime.squaredNorm());
  EXPECT_NEAR(robust.sum_psi_squared, psi_squared.sum(),
              gamma * psi_squared.sum());
  EXPECT_NEAR(robust.sum_rho_prime, sum_rho_prime, gamma * sum_rho_prime);
}

void ExpectSameNormalMatrix(Fixture* f, int num_threads) {
  Eigen::VectorXd e;
  double direct_cost = 0.0;
  const Eigen::MatrixXd j = f->CeresJacobian(&e, &direct_cost);
  ASSERT_EQ(j.cols(), f->p);
  const double n = static_cast<double>(j.rows());
  const double gamma = 2.0 * (n + 16.0) * kU;
  Eigen::MatrixXd jtj;
  double cost = 0.0;
  RobustSums robust;
  f->Accumulate(num_threads, &jtj, &cost, &robust);
  ExpectSameSum(jtj, j, Eigen::VectorXd::Ones(j.rows()), gamma, "J^T J");
  EXPECT_NEAR(cost, direct_cost, gamma * direct_cost);
  // psi' and psi^2 of each point from the loss (none: rho(s) = s).
  Eigen::VectorXd psi_prime(j.rows()), psi_squared(j.rows());
  double sum_rho_prime = 0.0;
  for (int k = 0; k < j.rows(); ++k) {
    const double s = e(k) * e(k);
    double rho[3] = {s, 1.0, 0.0};
    if (f->loss != nullptr) f->loss->Evaluate(s, rho);
    psi_prime(k) = rho[1] + 2.0 * s * rho[2];
    psi_squared(k) = rho[1] * rho[1] * s;
    sum_rho_prime += rho[1];
  }
  ExpectSameSum(robust.bread, j, psi_prime, gamma, "bread");
  // Without a loss a block holds a batch of points: its score J^T e is the
  // batch's, and the meat and the scalars are per point only with a loss.
  if (f->loss != nullptr) {
    ExpectSameSum(robust.meat, j, psi_squared, gamma, "meat");
    ExpectSameScalars(f, robust, psi_prime, psi_squared, sum_rho_prime, gamma);
  }
  // Without the robust sums, the same J^T J and cost to the bit.
  Eigen::MatrixXd alone;
  double alone_cost = 0.0;
  f->Accumulate(num_threads, &alone, &alone_cost);
  EXPECT_EQ(alone, jtj);
  EXPECT_EQ(alone_cost, cost);
}

TEST(AccumulateNormalMatrix, LinearModelBatchesAsJTransposeJ) {
  Fixture f(core::ModelType::kLinear, LossType::kNone);
  ExpectSameNormalMatrix(&f, 1);
}

TEST(AccumulateNormalMatrix, QuaternionInItsTangentSpaceWithHuber) {
  Fixture f(core::ModelType::kRigid, LossType::kHuber);
  ExpectSameNormalMatrix(&f, 1);
}

TEST(AccumulateNormalMatrix, CauchyBreadWithNegativeCurvature) {
  Fixture f(core::ModelType::kLinear, LossType::kCauchy);
  ExpectSameNormalMatrix(&f, 1);
  // 0.5 um noise against a 0.3 um scale: the bread's weights change sign.
  Eigen::MatrixXd jtj;
  double cost = 0.0;
  RobustSums robust;
  f.Accumulate(1, &jtj, &cost, &robust);
  EXPECT_LT(robust.sum_psi_prime, robust.sum_rho_prime);
  EXPECT_LT(robust.sum_psi_prime * robust.sum_psi_prime,
            robust.sum_psi_prime_squared * static_cast<double>(robust.count));
}

TEST(AccumulateNormalMatrix, TwoThreadsSameSumsEveryRun) {
  // With a loss every point is a block: enough blocks (>= 128) for two.
  Fixture f(core::ModelType::kRigid, LossType::kHuber);
  ASSERT_GE(f.problem.NumResidualBlocks(), 128);
  ExpectSameNormalMatrix(&f, 2);
  // The parts are added in a fixed order: the bits do not depend on the
  // scheduling.
  Eigen::MatrixXd first, again;
  double first_cost = 0.0, again_cost = 0.0;
  RobustSums first_robust, again_robust;
  f.Accumulate(2, &first, &first_cost, &first_robust);
  for (int run = 0; run < 5; ++run) {
    f.Accumulate(2, &again, &again_cost, &again_robust);
    EXPECT_EQ(again, first);
    EXPECT_EQ(again_cost, first_cost);
    EXPECT_EQ(again_robust.bread, first_robust.bread);
    EXPECT_EQ(again_robust.meat, first_robust.meat);
    EXPECT_EQ(again_robust.sum_psi_prime, first_robust.sum_psi_prime);
  }
}

}  // namespace
}  // namespace probecal::internal
