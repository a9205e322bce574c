// The normal matrix J^T J and a robust loss' sandwich sums, accumulated on
// threads (see normal_matrix.h).
#include "calibration/normal_matrix.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <thread>
#include <unordered_map>

namespace probecal::internal {
namespace {

using ColumnMap = std::unordered_map<const double*, const BlockColumns*>;

// Adds each entry of the lower triangle of the block's `local` matrix at its
// one global position, above or below the diagonal (the caller folds them).
void Scatter(const std::vector<const BlockColumns*>& where,
             const std::vector<int>& local_column,
             const Eigen::MatrixXd& local, Eigen::MatrixXd* global) {
  const int num_blocks = static_cast<int>(where.size());
  for (int b = 0; b < num_blocks; ++b) {
    for (int d = 0; d <= b; ++d) {
      for (int i = 0; i < where[b]->tangent_size; ++i) {
        for (int j = 0; j < where[d]->tangent_size; ++j) {
          const int li = local_column[b] + i;
          const int lj = local_column[d] + j;
          if (lj > li) continue;
          (*global)(where[b]->first_column + i, where[d]->first_column + j) +=
              local(li, lj);
        }
      }
    }
  }
}

// Both triangles of `m` hold parts of each sum: folds them, symmetric.
void Fold(Eigen::MatrixXd* m) {
  for (int i = 0; i < m->rows(); ++i) {
    for (int j = 0; j < i; ++j) {
      const double sum = (*m)(i, j) + (*m)(j, i);
      (*m)(i, j) = sum;
      (*m)(j, i) = sum;
    }
  }
}

// The residual blocks [begin, end) of `residual_blocks` into `jtj` and
// `robust`'s matrices (their lower and upper triangles partly filled: the
// caller folds them), `cost` and `robust`'s scalars (`robust` may be null).
void AccumulateResidualBlocks(
    const ceres::Problem& problem,
    const std::vector<ceres::ResidualBlockId>& residual_blocks,
    std::size_t begin, std::size_t end, const ColumnMap& column_of,
    const Eigen::Matrix<double, 4, 3, Eigen::RowMajor>& plus_jacobian, int p,
    Eigen::MatrixXd* jtj, double* cost, RobustSums* robust) {
  using RowMajorMatrix =
      Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  jtj->setZero(p, p);
  *cost = 0.0;
  if (robust != nullptr) {
    *robust = RobustSums();
    robust->bread.setZero(p, p);
    robust->meat.setZero(p, p);
  }
  Eigen::VectorXd score;  // J^T e of the block
  Eigen::MatrixXd local_bread, local_meat;
  std::vector<double*> parameter_blocks;
  std::vector<const BlockColumns*> where;
  std::vector<int> local_column;
  std::vector<RowMajorMatrix> block_jacobians;
  std::vector<double*> jacobian_pointers;
  Eigen::VectorXd residuals;
  Eigen::MatrixXd local;  // the block's tangent Jacobian, blocks side by side
  Eigen::MatrixXd local_jtj;
  for (std::size_t r = begin; r < end; ++r) {
    const ceres::ResidualBlockId id = residual_blocks[r];
    const ceres::CostFunction* cost_function =
        problem.GetCostFunctionForResidualBlock(id);
    problem.GetParameterBlocksForResidualBlock(id, &parameter_blocks);
    const int m = cost_function->num_residuals();
    const int num_blocks = static_cast<int>(parameter_blocks.size());
    where.resize(num_blocks);
    local_column.resize(num_blocks);
    block_jacobians.resize(num_blocks);
    jacobian_pointers.resize(num_blocks);
    int local_columns = 0;
    for (int b = 0; b < num_blocks; ++b) {
      where[b] = column_of.at(parameter_blocks[b]);  // every block is listed
      block_jacobians[b].resize(m, where[b]->ambient_size);
      jacobian_pointers[b] = block_jacobians[b].data();
      local_column[b] = local_columns;
      local_columns += where[b]->tangent_size;
    }
    residuals.resize(m);
    cost_function->Evaluate(parameter_blocks.data(), residuals.data(),
                            jacobian_pointers.data());
    local.resize(m, local_columns);
    for (int b = 0; b < num_blocks; ++b) {
      if (where[b]->ambient_size != where[b]->tangent_size) {
        // The quaternion.
        if (where[b]->plus_jacobian != nullptr) {
          local.middleCols(local_column[b], 3) =
              block_jacobians[b] *
              Eigen::Map<const Eigen::Matrix<double, 4, 3, Eigen::RowMajor>>(
                  where[b]->plus_jacobian);
        } else {
          local.middleCols(local_column[b], 3) =
              block_jacobians[b] * plus_jacobian;
        }
      } else {
        local.middleCols(local_column[b], where[b]->tangent_size) =
            block_jacobians[b];
      }
    }
    const double squared_norm = residuals.squaredNorm();
    const ceres::LossFunction* loss =
        problem.GetLossFunctionForResidualBlock(id);
    double rho[3] = {squared_norm, 1.0, 0.0};  // no loss: rho(s) = s
    if (loss == nullptr) {
      *cost += 0.5 * squared_norm;
    } else {
      loss->Evaluate(squared_norm, rho);
      *cost += 0.5 * rho[0];
    }
    local_jtj.setZero(local_columns, local_columns);
    local_jtj.selfadjointView<Eigen::Lower>().rankUpdate(local.transpose());
    Scatter(where, local_column, local_jtj, jtj);
    if (robust == nullptr) continue;
    score.noalias() = local.transpose() * residuals;
    local_bread = rho[1] * local_jtj;
    local_bread.selfadjointView<Eigen::Lower>().rankUpdate(score,
                                                           2.0 * rho[2]);
    local_meat.setZero(local_columns, local_columns);
    local_meat.selfadjointView<Eigen::Lower>().rankUpdate(score,
                                                          rho[1] * rho[1]);
    Scatter(where, local_column, local_bread, &robust->bread);
    Scatter(where, local_column, local_meat, &robust->meat);
    const double psi_prime = rho[1] + 2.0 * squared_norm * rho[2];
    ++robust->count;
    robust->sum_psi_prime += psi_prime;
    robust->sum_psi_prime_squared += psi_prime * psi_prime;
    robust->sum_psi_squared += rho[1] * rho[1] * squared_norm;
    robust->sum_rho_prime += rho[1];
  }
}

}  // namespace

void AccumulateNormalMatrix(
    const ceres::Problem& problem, const std::vector<BlockColumns>& columns,
    const Eigen::Matrix<double, 4, 3, Eigen::RowMajor>& plus_jacobian, int p,
    int num_threads, Eigen::MatrixXd* jtj, double* cost,
    RobustSums* robust) {
  ColumnMap column_of;
  for (const BlockColumns& c : columns) column_of[c.block] = &c;
  std::vector<ceres::ResidualBlockId> residual_blocks;
  problem.GetResidualBlocks(&residual_blocks);
  const std::size_t num_blocks = residual_blocks.size();
  const int parts = static_cast<int>(std::max<std::size_t>(
      1, std::min<std::size_t>(num_threads, num_blocks / 64)));
  std::vector<Eigen::MatrixXd> part_jtj(parts);
  std::vector<double> part_cost(parts, 0.0);
  std::vector<RobustSums> part_robust(robust != nullptr ? parts : 0);
  auto run = [&](int t) {
    AccumulateResidualBlocks(
        problem, residual_blocks, num_blocks * t / parts,
        num_blocks * (t + 1) / parts, column_of, plus_jacobian, p,
        &part_jtj[t], &part_cost[t],
        robust != nullptr ? &part_robust[t] : nullptr);
  };
  std::vector<std::thread> threads;
  for (int t = 1; t < parts; ++t) threads.emplace_back(run, t);
  run(0);
  for (std::thread& thread : threads) thread.join();
  *jtj = part_jtj[0];
  *cost = part_cost[0];
  for (int t = 1; t < parts; ++t) {
    *jtj += part_jtj[t];
    *cost += part_cost[t];
  }
  Fold(jtj);
  if (robust == nullptr) return;
  *robust = part_robust[0];
  for (int t = 1; t < parts; ++t) {
    const RobustSums& part = part_robust[t];
    robust->bread += part.bread;
    robust->meat += part.meat;
    robust->count += part.count;
    robust->sum_psi_prime += part.sum_psi_prime;
    robust->sum_psi_prime_squared += part.sum_psi_prime_squared;
    robust->sum_psi_squared += part.sum_psi_squared;
    robust->sum_rho_prime += part.sum_rho_prime;
  }
  Fold(&robust->bread);
  Fold(&robust->meat);
}

}  // namespace probecal::internal
