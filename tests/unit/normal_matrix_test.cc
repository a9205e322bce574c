// The normal matrix of the calibration problem (calibration/normal_matrix.h)
// against J^T J formed directly from the Jacobian Ceres' Problem::Evaluate
// reports (in the tangent space of the quaternion, with the loss' correction
// applied), with and without a robust loss, on one thread and on two.
#include "calibration/normal_matrix.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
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
    const int frame = core::DegreesOfFreedom(model);
    columns = {{params.model, 0, core::NumParameters(model), frame},
               {params.center, frame, 3, 3},
               {&params.tip_radius, frame + 3, 1, 1},
               {params.offsets[1].data(), frame + 4, 3, 3}};
    blocks = {params.model, params.center, &params.tip_radius,
              params.offsets[1].data()};
    if (model == core::ModelType::kRigid) {
      ceres::QuaternionManifold().PlusJacobian(params.model,
                                               plus_jacobian.data());
    }
    p = frame + 7;
  }

  // The Jacobian Ceres evaluates, dense, columns in `blocks`' order, and
  // the cost.
  Eigen::MatrixXd CeresJacobian(double* cost) {
    ceres::Problem::EvaluateOptions options;
    options.parameter_blocks = blocks;
    ceres::CRSMatrix crs;
    EXPECT_TRUE(problem.Evaluate(options, cost, nullptr, nullptr, &crs));
    Eigen::MatrixXd j = Eigen::MatrixXd::Zero(crs.num_rows, crs.num_cols);
    for (int r = 0; r < crs.num_rows; ++r) {
      for (int k = crs.rows[r]; k < crs.rows[r + 1]; ++k) {
        j(r, crs.cols[k]) = crs.values[k];
      }
    }
    return j;
  }

  void Accumulate(int num_threads, Eigen::MatrixXd* jtj, double* cost) {
    AccumulateNormalMatrix(problem, columns, plus_jacobian, p, num_threads,
                           jtj, cost);
  }
};

// The two sides sum the same N products J_ki J_kj in different orders:
// each differs from the exact sum by at most N u sum_k |J_ki J_kj|. The
// Jacobian entries themselves may differ by a few u where the two map the
// quaternion to its tangent space (a 4-term product) or apply the loss'
// sqrt(rho'): 16 u covers those. So |ours - direct| <= 2 (N + 16) u
// (|J|^T |J|)_ij; the cost, a sum of N terms, likewise.
void ExpectSameNormalMatrix(Fixture* f, int num_threads) {
  double direct_cost = 0.0;
  const Eigen::MatrixXd j = f->CeresJacobian(&direct_cost);
  ASSERT_EQ(j.cols(), f->p);
  const double n = static_cast<double>(j.rows());
  const double gamma = 2.0 * (n + 16.0) * kU;
  const Eigen::MatrixXd direct = j.transpose() * j;
  const Eigen::MatrixXd bound =
      gamma * (j.cwiseAbs().transpose() * j.cwiseAbs());
  Eigen::MatrixXd jtj;
  double cost = 0.0;
  f->Accumulate(num_threads, &jtj, &cost);
  ASSERT_EQ(jtj.rows(), f->p);
  ASSERT_EQ(jtj.cols(), f->p);
  for (int r = 0; r < f->p; ++r) {
    for (int c = 0; c < f->p; ++c) {
      EXPECT_LE(std::abs(jtj(r, c) - direct(r, c)), bound(r, c))
          << "(" << r << ", " << c << ")";
      EXPECT_EQ(jtj(r, c), jtj(c, r));  // symmetric to the bit
    }
  }
  EXPECT_NEAR(cost, direct_cost, gamma * direct_cost);
}

TEST(AccumulateNormalMatrix, LinearModelBatchesAsJTransposeJ) {
  Fixture f(core::ModelType::kLinear, LossType::kNone);
  ExpectSameNormalMatrix(&f, 1);
}

TEST(AccumulateNormalMatrix, QuaternionInItsTangentSpaceWithHuber) {
  Fixture f(core::ModelType::kRigid, LossType::kHuber);
  ExpectSameNormalMatrix(&f, 1);
}

TEST(AccumulateNormalMatrix, CauchyLossCorrection) {
  Fixture f(core::ModelType::kLinear, LossType::kCauchy);
  ExpectSameNormalMatrix(&f, 1);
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
  f.Accumulate(2, &first, &first_cost);
  for (int run = 0; run < 5; ++run) {
    f.Accumulate(2, &again, &again_cost);
    EXPECT_EQ(again, first);
    EXPECT_EQ(again_cost, first_cost);
  }
}

}  // namespace
}  // namespace probecal::internal
