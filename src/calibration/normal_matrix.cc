// The normal matrix J^T J with the robust loss' correction, accumulated on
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

// The residual blocks [begin, end) of `residual_blocks` into `jtj` (its lower
// and upper triangles partly filled: the caller folds them) and `cost`.
void AccumulateResidualBlocks(
    const ceres::Problem& problem,
    const std::vector<ceres::ResidualBlockId>& residual_blocks,
    std::size_t begin, std::size_t end, const ColumnMap& column_of,
    const Eigen::Matrix<double, 4, 3, Eigen::RowMajor>& plus_jacobian, int p,
    Eigen::MatrixXd* jtj, double* cost) {
  using RowMajorMatrix =
      Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  jtj->setZero(p, p);
  *cost = 0.0;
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
        local.middleCols(local_column[b], 3) =
            block_jacobians[b] * plus_jacobian;  // the quaternion
      } else {
        local.middleCols(local_column[b], where[b]->tangent_size) =
            block_jacobians[b];
      }
    }
    const double squared_norm = residuals.squaredNorm();
    const ceres::LossFunction* loss =
        problem.GetLossFunctionForResidualBlock(id);
    if (loss == nullptr) {
      *cost += 0.5 * squared_norm;
    } else {
      double rho[3];
      loss->Evaluate(squared_norm, rho);
      *cost += 0.5 * rho[0];
      const double sqrt_rho1 = std::sqrt(rho[1]);
      if (squared_norm == 0.0 || rho[2] <= 0.0) {
        local *= sqrt_rho1;
      } else {
        const double alpha =
            1.0 - std::sqrt(1.0 + 2.0 * squared_norm * rho[2] / rho[1]);
        local = sqrt_rho1 * (local - (alpha / squared_norm) * residuals *
                                         (residuals.transpose() * local));
      }
    }
    local_jtj.setZero(local_columns, local_columns);
    local_jtj.selfadjointView<Eigen::Lower>().rankUpdate(local.transpose());
    // Each entry of the local lower triangle lands at one global position,
    // above or below the diagonal; AccumulateNormalMatrix folds them.
    for (int b = 0; b < num_blocks; ++b) {
      for (int d = 0; d <= b; ++d) {
        for (int i = 0; i < where[b]->tangent_size; ++i) {
          for (int j = 0; j < where[d]->tangent_size; ++j) {
            const int li = local_column[b] + i;
            const int lj = local_column[d] + j;
            if (lj > li) continue;
            (*jtj)(where[b]->first_column + i, where[d]->first_column + j) +=
                local_jtj(li, lj);
          }
        }
      }
    }
  }
}

}  // namespace

void AccumulateNormalMatrix(
    const ceres::Problem& problem, const std::vector<BlockColumns>& columns,
    const Eigen::Matrix<double, 4, 3, Eigen::RowMajor>& plus_jacobian, int p,
    int num_threads, Eigen::MatrixXd* jtj, double* cost) {
  ColumnMap column_of;
  for (const BlockColumns& c : columns) column_of[c.block] = &c;
  std::vector<ceres::ResidualBlockId> residual_blocks;
  problem.GetResidualBlocks(&residual_blocks);
  const std::size_t num_blocks = residual_blocks.size();
  const int parts = static_cast<int>(std::max<std::size_t>(
      1, std::min<std::size_t>(num_threads, num_blocks / 64)));
  std::vector<Eigen::MatrixXd> part_jtj(parts);
  std::vector<double> part_cost(parts, 0.0);
  auto run = [&](int t) {
    AccumulateResidualBlocks(problem, residual_blocks, num_blocks * t / parts,
                             num_blocks * (t + 1) / parts, column_of,
                             plus_jacobian, p, &part_jtj[t], &part_cost[t]);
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
  // Fold: each local lower-triangle entry landed above or below the
  // diagonal.
  for (int i = 0; i < p; ++i) {
    for (int j = 0; j < i; ++j) {
      const double sum = (*jtj)(i, j) + (*jtj)(j, i);
      (*jtj)(i, j) = sum;
      (*jtj)(j, i) = sum;
    }
  }
}

}  // namespace probecal::internal
