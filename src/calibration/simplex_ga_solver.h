// The hybrid simplex/GA optimizer as a calibration solver (docs/method.md M7).
//
// As in the paper it searches only the frame parameters; for each trial frame
// A the tip centres x_i = s_i + A p_i are fitted with spheres (one centre per
// head orientation, one common radius R + r: the joint geometric least
// squares), so the objective is the sum of squared residuals minimised over
// everything else. Search variables and steps L per model:
//   paper5  (Xi, Xj, Xk, Yj, Yk), L = 0.01 each;
//   rigid   a rotation vector w about the start, A = A0 exp([w]x), L = 0.01 rad
//           (3 variables: the quaternion's norm is no search direction);
//   linear  the nine entries of A, L = 0.01.
// The objective is accumulated in long double: near the optimum the frame
// enters at second order (docs/physics.md P1), the cost at fourth, and the
// residuals |x - c| - rho (~1e-15 mm of 30 mm) sit at the rounding of
// double, which would hide the last decades from a method that only compares
// values.
#ifndef PROBECAL_SRC_CALIBRATION_SIMPLEX_GA_SOLVER_H_
#define PROBECAL_SRC_CALIBRATION_SIMPLEX_GA_SOLVER_H_

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <vector>

#include "probecal/calibration/calibration.h"
#include "probecal/sphere_fit.h"

namespace probecal::internal {

struct FrameSolution {
  std::vector<double> model_parameters;  // the model's own parameters
  Eigen::Vector3d sphere_center = Eigen::Vector3d::Zero();
  double tip_radius = 0.0;
  std::vector<Eigen::Vector3d> offsets;  // [0] = 0
};

// Fits the spheres for a fixed frame: centres per orientation and a common
// radius by Gauss-Newton from per-orientation free fits. Returns the sum of
// squared residuals, or +inf when the points cannot be fitted.
double FitSpheresForFrame(const Dataset& dataset, int num_orientations,
                          const Eigen::Matrix3d& machine_from_probe,
                          double sphere_radius, FrameSolution* solution);

// FitSpheresForFrame for many trial frames of one data set. The readings are
// copied once, grouped by orientation, into one array per coordinate
// (structure of arrays), so that the tip centres of a trial frame, the
// sphere fits' passes and the cost vectorise; the buffers, the joint normal
// equations and their factorisation are allocated once. With `warm_start`
// each orientation's free fit starts from the previous frame's
// (RefineSphere) rather than from the algebraic fit with its moments and
// shape checks: two or three Gauss-Newton passes instead of six or seven.
// Both starts converge to the same minimum to the fit's tolerance (64
// epsilon of the coordinates), and the cost is stationary there, so the
// returned cost differs from the cold one by at most O(n tolerance^2), some
// 1e-21 mm^2: far below noisy data's costs, though not below the 2.5e-27 of
// the paper's exact data, where the fits in fact converge far inside their
// tolerance (paper_experiments_test: the Ceres optimum to 2e-7). A warm fit
// that fails falls back to the cold one. Without warm_start the result is
// bit for bit FitSpheresForFrame's.
class FrameFitter {
 public:
  FrameFitter(const Dataset& dataset, int num_orientations);

  double Fit(const Eigen::Matrix3d& machine_from_probe, double sphere_radius,
             bool warm_start, FrameSolution* solution);

 private:
  const int num_orientations_;
  // Orientation k holds the points [begin_[k], begin_[k + 1]) of each array.
  std::vector<std::size_t> begin_;
  std::vector<double> sx_, sy_, sz_, px_, py_, pz_;  // the readings s, p
  std::vector<double> x_, y_, z_;  // the trial frame's tip centres s + A p
  std::vector<Eigen::Vector3d> cold_points_;  // one orientation, for FitSphere
  std::vector<Eigen::Vector3d> centers_;
  std::vector<SphereFit> last_fit_;  // warm starts; radius < 0: none yet
  Eigen::MatrixXd normal_;
  Eigen::VectorXd rhs_;
  Eigen::VectorXd step_;
  Eigen::LDLT<Eigen::MatrixXd> ldlt_;
};

// `solution` holds the start (model parameters, and the sphere values as a
// fallback) on input and the optimum on output.
Status SolveSimplexGa(const Dataset& dataset, int num_orientations,
                      const CalibrationOptions& options,
                      FrameSolution* solution, SolverSummary* summary);

}  // namespace probecal::internal

#endif  // PROBECAL_SRC_CALIBRATION_SIMPLEX_GA_SOLVER_H_
