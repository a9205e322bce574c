// The rounding-floor stop and the valley extrapolation
// (calibration/stopping_rules.h): each rule on hand-made iteration
// summaries and iterates, then both in whole calibrations with the rule on
// and off (StoppingOptions::stop_at_rounding_floor, extrapolate_valleys).
#include "calibration/stopping_rules.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <string>

#include "probecal/calibration/calibration.h"
#include "probecal/simulation/simulate.h"
#include "support/sim_support.h"

namespace probecal::internal {
namespace {

using test::ObservablePlanWithStem;
using test::SimulateOrDie;

constexpr double kU = 0.5 * std::numeric_limits<double>::epsilon();
constexpr double kPi = 3.14159265358979323846;

// --- The rounding noise of the cost ---------------------------------------

TEST(RoundingMagnitudes, NoiseIsTheFormula) {
  // mean(m^2) = 4, sum m^4 = 16 at C = 2: u sqrt(2 * 2 * 4) + u^2 sqrt(16),
  // every operation on powers of two, so exact up to the final addition,
  // which the expectation rounds the same way.
  const RoundingMagnitudes m{4.0, 16.0};
  EXPECT_EQ(m.Noise(2.0), 4.0 * kU + 4.0 * kU * kU);
  // A negative cost (it is not, but rounding may say so) counts as zero.
  EXPECT_EQ(m.Noise(-1.0), 4.0 * kU * kU);
}

TEST(RoundingMagnitudes, AtStartFromTheTipCentersAndOffsets) {
  // m_i = |s_i + o_k| + 2 (R + |r|) with R = 10, r = -2: point 0 of
  // orientation 0 at |(3, 4, 0)| = 5, m = 29; point 1 of orientation 1 at
  // |(0, 0, 1) + (0, 0, 2)| = 3, m = 27. Integers: exact.
  Dataset data;
  data.Add(Eigen::Vector3d(3, 4, 0), Eigen::Vector3d::Zero(), 0, 0);
  data.Add(Eigen::Vector3d(0, 0, 1), Eigen::Vector3d::Zero(), 0, 1);
  StartValues start;
  start.tip_radius = -2.0;
  start.offsets = {Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, 2)};
  const RoundingMagnitudes m =
      MagnitudesAtStart(SortByOrientation(data, 2), start, 10.0);
  EXPECT_EQ(m.mean_m2, (29.0 * 29.0 + 27.0 * 27.0) / 2.0);
  EXPECT_EQ(m.sum_m4, 29.0 * 29.0 * 29.0 * 29.0 + 27.0 * 27.0 * 27.0 * 27.0);
}

// --- The rounding-floor callback --------------------------------------------

constexpr double kFirstRadius = 1e8;

ceres::IterationSummary Iteration(int iteration, double cost_change,
                                  double relative_decrease,
                                  double radius_after = kFirstRadius) {
  ceres::IterationSummary s;
  s.iteration = iteration;
  s.step_is_valid = true;
  s.step_is_successful = true;
  s.cost = 1e-20;
  s.cost_change = cost_change;
  s.relative_decrease = relative_decrease;
  s.trust_region_radius = radius_after;
  return s;
}

// Magnitudes of 384 points at m = 50 mm; the noise at the summaries' cost.
const RoundingMagnitudes kMagnitudes{2500.0, 384.0 * 2500.0 * 2500.0};
const double kNoise = kMagnitudes.Noise(1e-20);

TEST(RoundingFloorCallback, StopsWhereActualAndPredictedAreWithinTheNoise) {
  RoundingFloorCallback floor(kMagnitudes, kFirstRadius);
  EXPECT_EQ(floor(Iteration(0, 0.0, 0.0)), ceres::SOLVER_CONTINUE);
  EXPECT_FALSE(floor.reached());
  // relative_decrease 1: predicted = actual = the noise itself (<=).
  EXPECT_EQ(floor(Iteration(1, -kNoise, 1.0)),
            ceres::SOLVER_TERMINATE_SUCCESSFULLY);
  EXPECT_TRUE(floor.reached());
  EXPECT_NE(floor.Message().find("rounding floor"), std::string::npos)
      << floor.Message();
}

TEST(RoundingFloorCallback, GoesOnAboveTheNoise) {
  RoundingFloorCallback floor(kMagnitudes, kFirstRadius);
  floor(Iteration(0, 0.0, 0.0));
  // The actual change one ulp above the noise.
  const double above = std::nextafter(kNoise, 1.0);
  EXPECT_EQ(floor(Iteration(1, above, 1.0)), ceres::SOLVER_CONTINUE);
  // The actual change within, the predicted one (actual / relative
  // decrease) twice the noise.
  EXPECT_EQ(floor(Iteration(2, 0.5 * kNoise, 0.25)), ceres::SOLVER_CONTINUE);
  // No prediction to compare (relative_decrease 0).
  EXPECT_EQ(floor(Iteration(3, 0.0, 0.0)), ceres::SOLVER_CONTINUE);
  EXPECT_FALSE(floor.reached());
  EXPECT_TRUE(floor.Message().empty());
}

TEST(RoundingFloorCallback, IgnoresStepsADampedTrustRegionSized) {
  RoundingFloorCallback floor(kMagnitudes, kFirstRadius);
  floor(Iteration(0, 0.0, 0.0));
  // A rejected step shrinks the region to a tenth...
  ceres::IterationSummary rejected = Iteration(1, 0.0, 0.0, 0.1 * kFirstRadius);
  rejected.step_is_valid = false;
  EXPECT_EQ(floor(rejected), ceres::SOLVER_CONTINUE);
  // ... so the next step, sized by it, says nothing of the floor; it grows
  // the region back.
  EXPECT_EQ(floor(Iteration(2, 0.5 * kNoise, 1.0)), ceres::SOLVER_CONTINUE);
  // The step after that is undamped again.
  EXPECT_EQ(floor(Iteration(3, 0.5 * kNoise, 1.0)),
            ceres::SOLVER_TERMINATE_SUCCESSFULLY);
}

// --- The valley extrapolation ------------------------------------------------

constexpr int kNumModel = 5;  // paper5's parameters; one orientation

// Iterates handed to a ValleyExtrapolation through the parameters it watches,
// as Ceres does with update_state_every_iteration.
class Iterates {
 public:
  Iterates() : valley_(&params_, kNumModel) { params_.offsets.resize(1); }

  ceres::CallbackReturnType Next(const Eigen::VectorXd& x,
                                 bool successful = true) {
    UnpackParameters(x, kNumModel, &params_);
    ceres::IterationSummary summary;
    summary.iteration = iteration_++;
    summary.step_is_successful = successful;
    return valley_(summary);
  }
  const Eigen::VectorXd& jump() const { return valley_.jump(); }

 private:
  Parameters params_;
  ValleyExtrapolation valley_;
  int iteration_ = 0;
};

// A limit and a direction whose sums with d 2^-k are exact in double.
Eigen::VectorXd Limit() {
  Eigen::VectorXd x(kNumModel + 4);
  x << 1, -2, 3, 0.5, 4, 10, 20, 30, 7;
  return x;
}
Eigen::VectorXd Direction(double scale) {
  Eigen::VectorXd d(kNumModel + 4);
  d << 1, 2, -1, 0.5, 0.25, -2, 1, 0, 3;
  return scale * d;
}

TEST(ValleyExtrapolation, JumpsToTheLimitOfAGeometricSeries) {
  // x_k = x* + d 2^-k: steps -d 2^-k-1, all parallel, ratio exactly 1/2, so
  // the jump s3 rho / (1 - rho) = s3 lands on x* exactly (every operation
  // on these values is exact, the norms scale by powers of two).
  const Eigen::VectorXd limit = Limit();
  const Eigen::VectorXd d = Direction(std::ldexp(1.0, -10));
  Iterates iterates;
  for (int k = 0; k < 3; ++k) {
    EXPECT_EQ(iterates.Next(limit + std::ldexp(1.0, -k) * d),
              ceres::SOLVER_CONTINUE);
  }
  const Eigen::VectorXd x3 = limit + 0.125 * d;
  ASSERT_EQ(iterates.Next(x3), ceres::SOLVER_TERMINATE_SUCCESSFULLY);
  EXPECT_EQ(x3 + iterates.jump(), limit);
}

TEST(ValleyExtrapolation, RejectedStepsAreNoIterates) {
  const Eigen::VectorXd limit = Limit();
  const Eigen::VectorXd d = Direction(std::ldexp(1.0, -10));
  Iterates iterates;
  iterates.Next(limit + d);
  iterates.Next(limit + 0.5 * d);
  // Ceres leaves a rejected step's trial point in the parameters.
  EXPECT_EQ(iterates.Next(limit - 100.0 * d, /*successful=*/false),
            ceres::SOLVER_CONTINUE);
  iterates.Next(limit + 0.25 * d);
  const Eigen::VectorXd x3 = limit + 0.125 * d;
  ASSERT_EQ(iterates.Next(x3), ceres::SOLVER_TERMINATE_SUCCESSFULLY);
  EXPECT_EQ(x3 + iterates.jump(), limit);
}

// Four iterates whose steps have lengths 1, rho1, rho1 rho (times `scale`),
// the third turned by `turn` radians in the plane of the first two axes.
ceres::CallbackReturnType Series(double rho1, double rho, double turn,
                                 double scale) {
  Eigen::VectorXd s = Eigen::VectorXd::Zero(kNumModel + 4);
  s(0) = scale;
  Eigen::VectorXd s3 = Eigen::VectorXd::Zero(kNumModel + 4);
  s3(0) = scale * rho1 * rho * std::cos(turn);
  s3(1) = scale * rho1 * rho * std::sin(turn);
  Iterates iterates;
  Eigen::VectorXd x = Limit();
  iterates.Next(x);
  iterates.Next(x += s);
  iterates.Next(x += rho1 * s);
  const ceres::CallbackReturnType last = iterates.Next(x += s3);
  EXPECT_EQ(iterates.jump().size(),
            last == ceres::SOLVER_CONTINUE ? 0 : kNumModel + 4);
  return last;
}

TEST(ValleyExtrapolation, OnlyWhereTheSeriesIsGeometric) {
  constexpr double kSmall = 1e-9;  // step length, raw parameter units
  EXPECT_EQ(Series(0.5, 0.5, 0.0, kSmall),
            ceres::SOLVER_TERMINATE_SUCCESSFULLY);
  // Turned by 3 degrees: cos 3 deg = 0.99863 < kMinCosine.
  EXPECT_EQ(Series(0.5, 0.5, 3.0 * kPi / 180.0, kSmall),
            ceres::SOLVER_CONTINUE);
  // Ratios 0.5 and 0.52 differ by 3.8% of 0.52 (> kRatioAgreement).
  EXPECT_EQ(Series(0.5, 0.52, 0.0, kSmall), ceres::SOLVER_CONTINUE);
  // Ratios outside (0.1, 0.9): a series that barely shrinks, or has
  // converged already.
  EXPECT_EQ(Series(0.95, 0.95, 0.0, kSmall), ceres::SOLVER_CONTINUE);
  EXPECT_EQ(Series(0.05, 0.05, 0.0, kSmall), ceres::SOLVER_CONTINUE);
}

TEST(ValleyExtrapolation, OnlyWhereTheJumpIsKnownWellEnough) {
  // Ratios 0.5 and 0.505 agree within 2%; the jump's uncertainty is
  // n3 |rho - rho1| / (1 - rho)^2 with n3 = 0.5 * 0.505 times the first
  // step (about 5.2e-3 times it). The steps' rounding (u 30 mm over 1e-5 mm,
  // 3e-10 relative) is far inside the 10% margins.
  const double uncertainty_per_first_step =
      0.5 * 0.505 * 0.005 / ((1.0 - 0.505) * (1.0 - 0.505));
  const double first_step_limit =
      ValleyExtrapolation::kMaxJumpUncertainty / uncertainty_per_first_step;
  EXPECT_EQ(Series(0.5, 0.505, 0.0, 0.9 * first_step_limit),
            ceres::SOLVER_TERMINATE_SUCCESSFULLY);
  EXPECT_EQ(Series(0.5, 0.505, 0.0, 1.1 * first_step_limit),
            ceres::SOLVER_CONTINUE);
}

// --- Both rules in whole calibrations ---------------------------------------

// Exact data: residuals are computed to ~2 eps |x| ~ 2e-13 mm (coordinates up
// to ~500 mm); a parameter is then known to that times the condition number
// (10-1000 for these plans) over its effect on a point (0.05-0.3 mm for frame
// entries, 1 for lengths). 1e-9 holds with a factor >10 to spare.
constexpr double kExactMatrixTol = 1e-9;  // matrix entries, unit axes
constexpr double kExactLengthTol = 1e-9;  // mm: tip radius, centre, offsets

double MaxAbs(const Eigen::MatrixXd& m) { return m.cwiseAbs().maxCoeff(); }

// The rounding magnitudes of RoundingFloorCallback, recomputed here from the
// data: e_i is computed to about u m_i, m_i = |s_i + o| + 2 (R + r).
struct CostRounding {
  double sum_m2 = 0.0, sum_m4 = 0.0, u = 0.0;
  std::size_t n = 0;
  // The rounding noise of the cost 1/2 sum e_i^2 at C.
  double Noise(double cost) const {
    return u * std::sqrt(2.0 * cost * sum_m2 / n) + u * u * std::sqrt(sum_m4);
  }
  // The cost that rounding alone leaves: 1/2 sum (u m_i)^2.
  double Level() const { return 0.5 * u * u * sum_m2; }
};

CostRounding RoundingOf(const Dataset& data, const CalibrationResult& r) {
  CostRounding c;
  c.u = kU;
  c.n = data.size();
  for (std::size_t i = 0; i < data.size(); ++i) {
    const int k = data.orientation[i];
    const Eigen::Vector3d offset =
        k == 0 ? Eigen::Vector3d::Zero() : r.parameters.offsets[k];
    const double m =
        (data.scale_in_machine[i] + offset).norm() +
        2.0 * (r.parameters.sphere_radius + r.parameters.frame().tip_radius);
    c.sum_m2 += m * m;
    c.sum_m4 += m * m * m * m;
  }
  return c;
}

// Calibrate with an option on (its default) and off.
bool SolveOnAndOff(const Dataset& data, core::ModelType model,
                   double sphere_radius, bool StoppingOptions::*option,
                   CalibrationResult* on, CalibrationResult* off) {
  CalibrationOptions options;
  options.model = model;
  options.sphere_radius = sphere_radius;
  if (!Calibrate(data, options, on).ok()) return false;
  options.stopping.*option = false;
  return Calibrate(data, options, off).ok();
}

// Two solves end within `bound_in_sd` standard deviations of each other in
// every matrix entry, the centre and the tip radius.
void ExpectWithinSds(const CalibrationResult& a, const CalibrationResult& b,
                     double bound_in_sd) {
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      EXPECT_LE(std::abs(a.parameters.frame().machine_from_probe(i, j) -
                         b.parameters.frame().machine_from_probe(i, j)),
                bound_in_sd * a.uncertainty.frame().matrix_sd(i, j));
    }
    EXPECT_LE(
        std::abs(a.parameters.sphere_center(i) - b.parameters.sphere_center(i)),
        bound_in_sd * a.uncertainty.sphere_center_sd(i));
  }
  EXPECT_LE(std::abs(a.parameters.frame().tip_radius -
                     b.parameters.frame().tip_radius),
            bound_in_sd * a.uncertainty.frame().tip_radius_sd);
}

TEST(RoundingFloor, ExactDataEndsThereAtTheSameAccuracy) {
  // The paper's experiment 3 at two depths with friction (the benchmark's
  // 384-point linear set), exact data: both rules reach the truth to the
  // exact-data tolerance; the floor rule says why it stopped and stops before
  // Ceres' trust region collapses.
  const sim::Truth truth = sim::PaperTruth();
  sim::ScanPlan plan = sim::PaperPlan();
  plan.points_per_circle = 64;
  plan.depths_mm = {0.05, 0.3};
  plan.friction_ratio = 0.2;
  const Dataset data =
      SimulateOrDie(truth, plan, sim::PaperErrors(3, false, 2013));
  CalibrationResult floor, ceres_rules;
  ASSERT_TRUE(SolveOnAndOff(data, core::ModelType::kLinear, truth.sphere_radius,
                            &StoppingOptions::stop_at_rounding_floor, &floor,
                            &ceres_rules));
  for (const CalibrationResult* r : {&floor, &ceres_rules}) {
    EXPECT_EQ(r->summary.termination, TerminationType::kConvergence);
    EXPECT_LE(MaxAbs(r->parameters.frame().machine_from_probe -
                     truth.machine_from_probe),
              kExactMatrixTol);
    EXPECT_NEAR(r->parameters.frame().tip_radius, truth.tip_radius,
                kExactLengthTol);
  }
  EXPECT_NE(floor.summary.message.find("rounding floor"), std::string::npos)
      << floor.summary.message;
  EXPECT_EQ(ceres_rules.summary.message.find("rounding floor"),
            std::string::npos);
  EXPECT_LT(floor.summary.iterations, ceres_rules.summary.iterations);
  // Where it stopped, the residuals are rounding alone.
  EXPECT_LE(floor.summary.final_cost, RoundingOf(data, floor).Level());
}

TEST(RoundingFloor, NoisyDataSameOptimumWithinTheFloorsBound) {
  // With noise, stopping where the predicted decrease of an undamped step is
  // below the cost's rounding noise leaves an excess cost of at most that
  // noise, i.e. a distance sqrt(2 noise) from the optimum in the metric of
  // J^T J, which is sqrt(2 noise) / sigma standard deviations in every
  // quantity. Ceres' rules wander at the floor by as much, so the two answers
  // differ by at most twice that (here about 1e-4 sd).
  sim::Truth truth = sim::PaperTruth();
  truth.machine_from_probe *= 1.01;
  truth.sphere_center = Eigen::Vector3d(250, -120, -380);
  sim::ErrorModel errors;
  errors.seed = 11;
  errors.scale_noise_mm = 0.5e-3;
  const Dataset data =
      SimulateOrDie(truth, ObservablePlanWithStem(100), errors);
  CalibrationResult floor, ceres_rules;
  ASSERT_TRUE(SolveOnAndOff(data, core::ModelType::kRigid, truth.sphere_radius,
                            &StoppingOptions::stop_at_rounding_floor, &floor,
                            &ceres_rules));
  ASSERT_TRUE(floor.uncertainty.determined);
  EXPECT_NE(floor.summary.message.find("rounding floor"), std::string::npos)
      << floor.summary.message;
  const double noise = RoundingOf(data, floor).Noise(floor.summary.final_cost);
  const double bound_in_sd =
      2.0 * std::sqrt(2.0 * noise) / floor.residuals.sigma;
  EXPECT_LT(bound_in_sd, 1e-3);  // the rule can cost nothing measurable
  ExpectWithinSds(floor, ceres_rules, bound_in_sd);
  EXPECT_LE(floor.summary.iterations, ceres_rules.summary.iterations);
}

// Largest error of the probe's X and Y unit axes.
double AxisError(const CalibrationResult& r, const sim::Truth& truth) {
  double error = 0.0;
  for (int c = 0; c < 2; ++c) {
    error = std::max(
        error,
        MaxAbs(r.parameters.frame().machine_from_probe.col(c).normalized() -
               truth.machine_from_probe.col(c).normalized()));
  }
  return error;
}

TEST(ValleyExtrapolation, PaperExactDataSameLimitInFewerIterations) {
  // Experiment 3 read as positioning error: down the second-order valley
  // (docs/physics.md P3) each Gauss-Newton step halves the distance to the
  // truth; with the jump paper5 and rigid still reach the engine's 1e-6 on
  // the axes, in fewer iterations.
  const sim::Truth truth = sim::PaperTruth();
  const Dataset data =
      SimulateOrDie(truth, sim::PaperPlan(), sim::PaperErrors(3, false, 2013));
  constexpr double kAxisTol = 1e-6;  // the engine's requirement
  for (core::ModelType model :
       {core::ModelType::kPaper5, core::ModelType::kRigid}) {
    SCOPED_TRACE(core::ModelName(model));
    CalibrationResult jumps, plain;
    ASSERT_TRUE(SolveOnAndOff(data, model, truth.sphere_radius,
                              &StoppingOptions::extrapolate_valleys, &jumps,
                              &plain));
    EXPECT_NE(jumps.summary.message.find("valley extrapolation"),
              std::string::npos)
        << jumps.summary.message;
    EXPECT_EQ(plain.summary.message.find("valley"), std::string::npos);
    EXPECT_LT(jumps.summary.iterations, plain.summary.iterations);
    EXPECT_LE(AxisError(jumps, truth), kAxisTol);
    EXPECT_LE(AxisError(plain, truth), kAxisTol);
    EXPECT_NEAR(jumps.parameters.frame().tip_radius, truth.tip_radius,
                kExactLengthTol);
  }
}

TEST(ValleyExtrapolation, NoisyDataSameOptimumWithinTheFloorsBound) {
  // Experiment 2 read as measurement noise (2 um, docs/physics.md P3): rigid
  // walks down its valley in fewer iterations with the jump, to the same
  // optimum within the rounding floor's bound (see the RoundingFloor test).
  const sim::Truth truth = sim::PaperTruth();
  const Dataset data =
      SimulateOrDie(truth, sim::PaperPlan(), sim::PaperErrors(2, true, 2013));
  CalibrationResult jumps, plain;
  ASSERT_TRUE(SolveOnAndOff(data, core::ModelType::kRigid, truth.sphere_radius,
                            &StoppingOptions::extrapolate_valleys, &jumps,
                            &plain));
  EXPECT_LT(jumps.summary.iterations, plain.summary.iterations);
  const double noise = RoundingOf(data, jumps).Noise(jumps.summary.final_cost);
  const double bound_in_sd =
      2.0 * std::sqrt(2.0 * noise) / jumps.residuals.sigma;
  ExpectWithinSds(jumps, plain, bound_in_sd);
}

}  // namespace
}  // namespace probecal::internal
