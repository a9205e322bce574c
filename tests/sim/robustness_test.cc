// Numerical robustness: a sphere far from the machine origin,
// sphere radii from 1 to 100 mm, deflections from 10 um to 1 mm, float32
// apply far from the origin, points in any order, duplicated points and data
// sets of a single group, each a test.
//
// Tolerances. All come from calibration's CramerRaoBound (docs/physics.md P2),
// which gives, for every reported quantity q with gradient g_q,
// sd_q(sigma) = sigma sqrt(g_q^T (J^T J)^-1 g_q): the effect on q of
// independent residual errors of sd sigma, through the conditioning of J.
//  - Data rounding (DataRoundingTolerance). Exact data are exact only to the
//    rounding of the simulated coordinates: s = c + (R + r) n - D - offset
//    is rounded at the magnitude of the coordinates, two or three roundings
//    of half an ulp; the residual |s - c + A p| - (R + r) adds ~2 ulps at the
//    magnitude of R + r (s - c is exact by Sterbenz's lemma, s and c agree
//    to a factor 2). So each residual is off by at most
//    kRoundingUlps eps (|c| + R + r), and, treating rounding errors as
//    independent (the usual probabilistic model, Higham ch. 2), a quantity
//    by at most kSdMultiple sd_q at that sigma.
//  - Solver resolution (SolverTolerance). Levenberg-Marquardt accepts a step
//    when the cost falls; the cost C = 1/2 sum e_i^2 is computed with an
//    absolute error of at most dC = kRoundingUlps eps (R + r) sum |e_i| +
//    N eps C (each residual's rounding times the residual, the summation).
//    A Gauss-Newton step from a point delta off the optimum predicts a fall
//    of 1/2 delta^T J^T J delta >= 1/2 dq^2 / sd_q(1)^2; steps are rejected
//    (and the trust region shrinks until the relative step falls below
//    parameter_tolerance, "CONVERGENCE") only once that is below the error
//    of two cost evaluations, 2 dC. A converged solve is therefore within
//    sd_q(2 sqrt(dC)) of its optimum, plus one last undamped step,
//    kSolverStepTolerance (= parameter_tolerance) times |theta|. On exact
//    data (C ~ 0) this is negligible; with 1 um noise, 2 sqrt(dC) ~ 2e-7 mm,
//    2e-4 of the noise: two solves of the same data agree to 2e-4 of the
//    bound (a worst case: measured, 1e-7 to 2e-4 of this tolerance).
//  - Noise. A noisy estimate is off the truth by its sd times a normal draw;
//    kSdMultiple = 5 fails by chance with p ~ 6e-7 per quantity (seeded, so
//    the outcome is fixed; the margin says the seed was not tuned).
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <numeric>
#include <string>
#include <utility>
#include <vector>

#include "probecal/calibration/calibration.h"
#include "probecal/core/apply.h"
#include "probecal/core/probe_model.h"
#include "probecal/simulation/design_study.h"
#include "probecal/simulation/simulate.h"
#include "support/sim_support.h"

namespace probecal {
namespace {

using test::SimulateOrDie;

constexpr double kEps = std::numeric_limits<double>::epsilon();
constexpr double kRoundingUlps = 4.0;
constexpr double kSolverStepTolerance = 1e-15;  // CalibrationOptions default
constexpr double kSdMultiple = 5.0;

// A sphere 2 m from the machine origin (|c| = 2.01 m).
const Eigen::Vector3d kFarCenter(1500.0, -1200.0, -600.0);
// Where the other tests put the sphere: off the origin, as on a machine.
const Eigen::Vector3d kTableCenter(120.0, -80.0, -250.0);

// Measurement noise (docs/physics.md P3 reading 2) for the noisy cases: 1 um
// per machine axis, 0.5 um per probe axis (a probe quieter than the scales,
// where least squares is efficient for the linear model: monte_carlo_test).
sim::ErrorModel Noise(std::uint64_t seed) {
  sim::ErrorModel errors;
  errors.seed = seed;
  errors.scale_noise_mm = 0.001;
  errors.probe_noise_mm = 0.0005;
  return errors;
}
const double kNoiseSigma = sim::NoiseAlongNormal(0.001, 0.0005);

// Positioning error only (docs/physics.md P3 reading 1): exactly consistent data.
// 2 um off the path; the touch depth off by 2 um, or by a sixteenth of the
// smallest depth where that is less (Simulate needs 8 sigma below it).
sim::ErrorModel Exact(std::uint64_t seed, const sim::ScanPlan& plan) {
  sim::ErrorModel errors;
  errors.seed = seed;
  errors.path_sigma_mm = 0.002;
  errors.touch_sigma_mm = std::min(
      0.002,
      *std::min_element(plan.depths_mm.begin(), plan.depths_mm.end()) / 16.0);
  return errors;
}

// The paper's frame with gains within 0.4% and cross-talk within 0.2%
// (as monte_carlo_test): every entry of the linear model matters.
sim::Truth LinearTruth(const Eigen::Vector3d& center,
                       double sphere_radius = 25.0, double tip_radius = 5.0) {
  sim::Truth truth = sim::PaperTruth();
  Eigen::Matrix3d gains;
  gains << 1.004, 0.002, -0.001,  //
      -0.0015, 0.997, 0.002,      //
      0.001, -0.002, 1.002;
  truth.machine_from_probe = truth.machine_from_probe * gains;
  truth.sphere_center = center;
  truth.sphere_radius = sphere_radius;
  truth.tip_radius = tip_radius;
  return truth;
}

CalibrationOptions Options(const sim::Truth& truth,
                           core::ModelType model = core::ModelType::kLinear) {
  CalibrationOptions options;
  options.model = model;
  options.sphere_radius = truth.sphere_radius;
  return options;
}

CalibrationResult CalibrateOrDie(const Dataset& data,
                                 const CalibrationOptions& options) {
  CalibrationResult result;
  const Status status = Calibrate(data, options, &result);
  EXPECT_TRUE(status.ok()) << status.message();
  return result;
}

CalibrationUncertainty BoundOrDie(const Dataset& data,
                                  const CalibrationOptions& options,
                                  const sim::Truth& truth, double sigma) {
  CalibrationUncertainty bound;
  const Status status = CramerRaoBound(
      data, options, sim::ParametersAtTruth(truth, options.model), sigma,
      &bound);
  EXPECT_TRUE(status.ok()) << status.message();
  return bound;
}

// The compared quantities: matrix entries (row-major), tip radius, centre,
// offsets of orientations >= 1; their values or their sds.
std::vector<double> Flatten(const Eigen::Matrix3d& matrix, double tip_radius,
                            const Eigen::Vector3d& center,
                            const std::vector<Eigen::Vector3d>& offsets) {
  std::vector<double> q;
  for (int e = 0; e < 9; ++e) q.push_back(matrix(e / 3, e % 3));
  q.push_back(tip_radius);
  for (int j = 0; j < 3; ++j) q.push_back(center(j));
  for (std::size_t k = 1; k < offsets.size(); ++k) {
    for (int j = 0; j < 3; ++j) q.push_back(offsets[k](j));
  }
  return q;
}

std::vector<double> Quantities(const CalibrationParameters& p) {
  return Flatten(p.frame().machine_from_probe, p.frame().tip_radius,
                 p.sphere_center, p.offsets);
}

std::vector<double> Sds(const CalibrationUncertainty& u) {
  return Flatten(u.frame().matrix_sd, u.frame().tip_radius_sd,
                 u.sphere_center_sd, u.offsets_sd);
}

std::vector<double> Quantities(const CalibrationResult& r) {
  return Quantities(r.parameters);
}

std::vector<double> Sds(const CalibrationResult& r) {
  return Sds(r.uncertainty);
}

std::string QuantityName(std::size_t q) {
  static const char* const kNames[13] = {
      "A[0][0]",  "A[0][1]",  "A[0][2]", "A[1][0]", "A[1][1]",
      "A[1][2]",  "A[2][0]",  "A[2][1]", "A[2][2]", "tip_radius",
      "centre.x", "centre.y", "centre.z"};
  if (q < 13) return kNames[q];
  return "offsets[" + std::to_string((q - 13) / 3 + 1) + "][" +
         std::to_string((q - 13) % 3) + "]";
}

std::vector<double> Scaled(std::vector<double> v, double factor) {
  for (double& x : v) x *= factor;
  return v;
}

std::vector<double> Sum(std::vector<double> a, const std::vector<double>& b) {
  for (std::size_t q = 0; q < a.size() && q < b.size(); ++q) a[q] += b[q];
  return a;
}

// kSdMultiple bounds at the rounding of exact data of `truth` (file comment).
std::vector<double> DataRoundingTolerance(const Dataset& data,
                                          const CalibrationOptions& options,
                                          const sim::Truth& truth) {
  const double sigma =
      kRoundingUlps * kEps *
      (truth.sphere_center.norm() + truth.sphere_radius + truth.tip_radius);
  std::vector<double> tol =
      Scaled(Sds(BoundOrDie(data, options, truth, sigma)), kSdMultiple);
  // No quantity is closer than its own rounding (a rotation's entry of 1 has
  // a zero first-order sd).
  const std::vector<double> exact =
      Quantities(sim::ParametersAtTruth(truth, core::ModelType::kLinear));
  for (std::size_t q = 0; q < tol.size() && q < exact.size(); ++q) {
    tol[q] += kRoundingUlps * kEps * std::abs(exact[q]);
  }
  return tol;
}

// The cost's evaluation error dC at a solution (file comment), mm^2.
double CostRounding(const CalibrationResult& result) {
  double sum_abs = 0.0, sum_sq = 0.0;
  for (double e : result.point_residuals) {
    sum_abs += std::abs(e);
    sum_sq += e * e;
  }
  const double n = static_cast<double>(result.point_residuals.size());
  return kRoundingUlps * kEps *
             (result.parameters.sphere_radius +
              result.parameters.frame().tip_radius) *
             sum_abs +
         n * kEps * 0.5 * sum_sq;
}

// How far a converged solve can stop from its optimum (file comment).
std::vector<double> SolverTolerance(const Dataset& data,
                                    const CalibrationOptions& options,
                                    const sim::Truth& truth,
                                    const CalibrationResult& result) {
  const double sigma = 2.0 * std::sqrt(CostRounding(result));
  std::vector<double> tol = Sds(BoundOrDie(data, options, truth, sigma));
  const double theta = truth.sphere_center.norm() + truth.sphere_radius +
                       truth.tip_radius + truth.machine_from_probe.norm();
  for (double& t : tol) t += kSolverStepTolerance * theta;
  return tol;
}

// Two solves of one optimum, a and b (the same data, or data whose optima
// coincide), report sds that agree to this, relative. The sds are
// sigma_hat times sqrt(g^T (J^T J)^-1 g) at each solution:
//  - sigma_hat^2 moves with the cost, which two solves of one optimum agree
//    on to the cost resolution dC (relative dC / C each);
//  - J moves with the solution through the normals n_i only (de/dA = n p^T,
//    de/dc = -n, de/dr = -1), by |dn| <= |dv| / (R + r) with
//    |dv| <= |dA|_F max |p| + |dc| + max_k |d offset_k|; a row change of
//    relative size |dn| changes x^T J^T J x by at most 2 cond |dn| relative
//    (cond of the column-scaled J, as the result reports it), so an sd by
//    cond |dn| at first order.
// kSdMultiple over the cost part covers the covariance's own rounding
// (cond^2 eps ~ 1e-12 here).
double SdRelativeTolerance(const CalibrationResult& a,
                           const CalibrationResult& b) {
  auto relative_cost_resolution = [](const CalibrationResult& r) {
    double sum_sq = 0.0;
    for (double e : r.point_residuals) sum_sq += e * e;
    return CostRounding(r) / (0.5 * sum_sq);
  };
  double dv = (a.parameters.frame().machine_from_probe -
               b.parameters.frame().machine_from_probe)
                      .norm() *
                  std::max(a.max_deflection, b.max_deflection) +
              (a.parameters.sphere_center - b.parameters.sphere_center).norm();
  double d_offset = 0.0;
  for (std::size_t k = 1;
       k < a.parameters.offsets.size() && k < b.parameters.offsets.size();
       ++k) {
    d_offset = std::max(
        d_offset, (a.parameters.offsets[k] - b.parameters.offsets[k]).norm());
  }
  dv += d_offset;
  const double dn =
      dv / (a.parameters.sphere_radius + a.parameters.frame().tip_radius);
  return kSdMultiple *
             (relative_cost_resolution(a) + relative_cost_resolution(b)) +
         std::max(a.uncertainty.condition_number,
                  b.uncertainty.condition_number) *
             dn;
}

// Largest |a - b| / tol over the quantities (<= 1 passes); prints the worst.
double WorstRatio(const std::vector<double>& a, const std::vector<double>& b,
                  const std::vector<double>& tol, const std::string& label) {
  EXPECT_EQ(a.size(), b.size()) << label;
  EXPECT_EQ(a.size(), tol.size()) << label;
  double worst = 0.0, worst_abs = 0.0;
  std::size_t worst_q = 0;
  for (std::size_t q = 0; q < a.size() && q < b.size() && q < tol.size(); ++q) {
    const double ratio = std::abs(a[q] - b[q]) / tol[q];
    if (!(ratio <= worst)) {  // NaN counts as the worst
      worst = ratio;
      worst_q = q;
      worst_abs = std::abs(a[q] - b[q]);
    }
  }
  std::printf("%-46s worst %-10s |diff| %.3e = %.3g of its tolerance\n",
              label.c_str(), QuantityName(worst_q).c_str(), worst_abs, worst);
  return worst;
}

// Largest |estimate - truth| / bound; each quantity within kSdMultiple.
double ExpectWithinBound(const CalibrationResult& result,
                         const CalibrationUncertainty& bound,
                         const sim::Truth& truth, const std::string& label) {
  const std::vector<double> b = Sds(bound);
  const std::vector<double> est = Quantities(result);
  const std::vector<double> exact =
      Quantities(sim::ParametersAtTruth(truth, core::ModelType::kLinear));
  double worst = 0.0;
  for (std::size_t q = 0; q < b.size(); ++q) {
    const double error = std::abs(est[q] - exact[q]);
    worst = std::max(worst, error / b[q]);
    EXPECT_LE(error, kSdMultiple * b[q]) << label << " " << QuantityName(q);
  }
  return worst;
}

// Honest flags (docs/physics.md P4): a quantity whose bound, as an effect on a
// point, exceeds the undetermined threshold by kFlagMargin is flagged; one
// below it by kFlagMargin is not. The reported sd is the bound times
// sigma_hat / sigma (relative sd 1 / sqrt(2 (N - p)), 3.8% at N = 360) at
// the estimate instead of the truth (a relative change of the order of the
// estimate's error over the scale of its effect, < 1e-3 here): 1.25 is six
// of those sds.
constexpr double kFlagMargin = 1.25;

void ExpectFlagsFollowTheBound(const CalibrationResult& result,
                               const CalibrationUncertainty& bound,
                               const CalibrationOptions& options,
                               const std::string& label) {
  std::vector<std::pair<std::string, double>> effects;  // name, bound effect
  for (int e = 0; e < 9; ++e) {
    const int i = e / 3, j = e % 3;
    effects.emplace_back(
        "matrix[" + std::to_string(i) + "][" + std::to_string(j) + "]",
        bound.frame().matrix_sd(i, j) * result.max_deflection);
    effects.emplace_back(
        std::string("axes.") + "xyz"[j] + "[" + std::to_string(i) + "]",
        bound.frame().unit_axes_sd(i, j) * result.max_deflection);
  }
  for (int j = 0; j < 3; ++j) {
    effects.emplace_back("sphere_center[" + std::to_string(j) + "]",
                         bound.sphere_center_sd(j));
  }
  effects.emplace_back("tip_radius", bound.frame().tip_radius_sd);
  for (const auto& [name, effect] : effects) {
    bool flagged = false;
    for (const Undetermined& u : result.uncertainty.undetermined) {
      flagged |= u.quantity == name;
    }
    if (effect > kFlagMargin * options.identifiability.undetermined_threshold) {
      EXPECT_TRUE(flagged) << label << ": " << name << " bound effect "
                           << effect * 1e3 << " um, not flagged";
    } else if (effect <
               options.identifiability.undetermined_threshold / kFlagMargin) {
      EXPECT_FALSE(flagged) << label << ": " << name << " bound effect "
                            << effect * 1e3 << " um, flagged";
    }
  }
}

// Exact data of `truth`: recovered to data rounding plus solver resolution,
// determined, full rank. Returns the worst ratio to the tolerance.
double ExpectExactRecovery(const sim::Truth& truth, const sim::ScanPlan& plan,
                           core::ModelType model, const std::string& label) {
  const Dataset data = SimulateOrDie(truth, plan, Exact(11, plan));
  const CalibrationOptions options = Options(truth, model);
  const CalibrationResult result = CalibrateOrDie(data, options);
  const std::vector<double> tol =
      Sum(DataRoundingTolerance(data, options, truth),
          SolverTolerance(data, options, truth, result));
  const double worst = WorstRatio(
      Quantities(result),
      Quantities(sim::ParametersAtTruth(truth, core::ModelType::kLinear)), tol,
      label);
  EXPECT_LE(worst, 1.0) << label;
  EXPECT_TRUE(result.uncertainty.determined) << label;
  EXPECT_EQ(result.uncertainty.rank, result.uncertainty.num_unknowns) << label;
  return worst;
}

// --- A sphere 2 m from the origin -----------------------------------------

TEST(RobustnessFarFromOrigin, ExactDataRecoveredToRounding) {
  // The data's rounding at 2 m is 2000 / 30 times that at the origin; the
  // tolerance grows with it and nothing else may.
  for (const Eigen::Vector3d& center :
       {Eigen::Vector3d::Zero().eval(), kFarCenter}) {
    for (core::ModelType model :
         {core::ModelType::kRigid, core::ModelType::kLinear}) {
      sim::Truth truth = LinearTruth(center);
      if (model == core::ModelType::kRigid) {
        truth.machine_from_probe = sim::PaperTruth().machine_from_probe;
      }
      char label[96];
      std::snprintf(label, sizeof label, "exact, |c| = %.0f mm, %s",
                    center.norm(), core::ModelName(model));
      ExpectExactRecovery(truth, sim::ObservablePlan(), model, label);
    }
  }
}

TEST(RobustnessFarFromOrigin, NoisyCalibrationAsGoodAsAtTheOrigin) {
  // The simulator's draws depend only on the seed (simulate.h), so the far
  // scan is the origin's scan moved by c, up to the rounding of the
  // coordinates at 2 m. The two calibrations agree to that rounding plus
  // the resolution of each solve, lie within kSdMultiple bounds of the
  // truth, and report the same uncertainty.
  const sim::Truth near_truth = LinearTruth(Eigen::Vector3d::Zero());
  const sim::Truth far_truth = LinearTruth(kFarCenter);
  const Dataset near_data =
      SimulateOrDie(near_truth, sim::ObservablePlan(), Noise(2024));
  const Dataset far_data =
      SimulateOrDie(far_truth, sim::ObservablePlan(), Noise(2024));
  const CalibrationOptions options = Options(far_truth);
  const CalibrationResult near_result = CalibrateOrDie(near_data, options);
  CalibrationResult far_result = CalibrateOrDie(far_data, options);

  const double worst_far = ExpectWithinBound(
      far_result, BoundOrDie(far_data, options, far_truth, kNoiseSigma),
      far_truth, "2 m");
  const double worst_near = ExpectWithinBound(
      near_result, BoundOrDie(near_data, options, near_truth, kNoiseSigma),
      near_truth, "origin");
  std::printf(
      "noisy: largest |error| / bound %.3f at 2 m, %.3f at the origin\n",
      worst_far, worst_near);

  const std::vector<double> tol =
      Sum(DataRoundingTolerance(far_data, options, far_truth),
          Sum(SolverTolerance(far_data, options, far_truth, far_result),
              SolverTolerance(near_data, options, near_truth, near_result)));
  far_result.parameters.sphere_center -=
      kFarCenter;  // compare with the origin's
  EXPECT_LE(WorstRatio(Quantities(far_result), Quantities(near_result), tol,
                       "noisy, 2 m vs origin (same draws)"),
            1.0);
  // The same uncertainty.
  const double sd_rel_tol = SdRelativeTolerance(near_result, far_result);
  const std::vector<double> near_sd = Sds(near_result);
  const std::vector<double> far_sd = Sds(far_result);
  for (std::size_t q = 0; q < near_sd.size(); ++q) {
    EXPECT_NEAR(far_sd[q] / near_sd[q], 1.0, sd_rel_tol) << QuantityName(q);
  }
  EXPECT_EQ(far_result.uncertainty.undetermined.size(),
            near_result.uncertainty.undetermined.size());
  EXPECT_EQ(far_result.uncertainty.rank, near_result.uncertainty.rank);
}

// --- Sphere radii and deflections ------------------------------------------

TEST(RobustnessSphereRadius, OneToHundredMillimetres) {
  // Tip radius half the sphere's up to the usual 5 mm (depths 0.05 and 0.3
  // need r > 0.3).
  for (double radius : {1.0, 5.0, 25.0, 100.0}) {
    const double tip = std::min(5.0, 0.5 * radius);
    const sim::Truth truth = LinearTruth(kTableCenter, radius, tip);
    char label[96];
    std::snprintf(label, sizeof label, "exact, R = %g mm, r = %g mm", radius,
                  tip);
    ExpectExactRecovery(truth, sim::ObservablePlan(), core::ModelType::kLinear,
                        label);

    const Dataset data = SimulateOrDie(truth, sim::ObservablePlan(), Noise(31));
    const CalibrationOptions options = Options(truth);
    const CalibrationResult result = CalibrateOrDie(data, options);
    std::snprintf(label, sizeof label, "noisy, R = %g mm", radius);
    const double worst = ExpectWithinBound(
        result, BoundOrDie(data, options, truth, kNoiseSigma), truth, label);
    std::printf("%-46s largest |error| / bound %.3f\n", label, worst);
  }
}

TEST(RobustnessDeflection, TenMicrometresToOneMillimetre) {
  // Depths d / 2 and d. The rotation's bound scales as sigma / (f d sqrt N)
  // (docs/physics.md P2), so the frame's effect on a point, bound times d, hardly
  // depends on d (gains and cross-talk add a weaker dependence): the flags
  // follow the bound, the tolerances follow d.
  for (double depth : {0.01, 0.1, 1.0}) {
    const sim::Truth truth = LinearTruth(kTableCenter);
    sim::ScanPlan plan = sim::ObservablePlan();
    plan.depths_mm = {0.5 * depth, depth};
    char label[96];
    std::snprintf(label, sizeof label, "exact, deflection %g-%g mm",
                  0.5 * depth, depth);
    ExpectExactRecovery(truth, plan, core::ModelType::kLinear, label);

    const Dataset data = SimulateOrDie(truth, plan, Noise(47));
    const CalibrationOptions options = Options(truth);
    const CalibrationResult result = CalibrateOrDie(data, options);
    const CalibrationUncertainty bound =
        BoundOrDie(data, options, truth, kNoiseSigma);
    std::snprintf(label, sizeof label, "noisy, deflection %g mm", depth);
    const double worst = ExpectWithinBound(result, bound, truth, label);
    std::printf(
        "%-46s largest |error| / bound %.3f; matrix bound %.2e, as an "
        "effect on a point %.3f um; %zu quantities flagged (bound: %zu)\n",
        label, worst, bound.frame().matrix_sd.maxCoeff(),
        bound.frame().matrix_sd.maxCoeff() * result.max_deflection * 1e3,
        result.uncertainty.undetermined.size(), bound.undetermined.size());
    EXPECT_EQ(result.uncertainty.rank, result.uncertainty.num_unknowns)
        << label;
    ExpectFlagsFollowTheBound(result, bound, options, label);
  }
}

// --- float32 apply 2 m from the origin -------------------------------------
//
// ProbeCalibration<float> takes the scale reading as float, so at 2 m the
// reading itself is rounded to half a float ulp before anything is computed:
// ulp_f(x) = 2^floor(log2 |x|) eps_f, 1.22e-4 mm = 0.122 um for |x| in
// [1024, 2048) mm. Per machine coordinate j, the float tip centre is off the
// double one by at most
//   ulp_f(s_j) / 2                 rounding s to float
//   + kFloatProductUlps eps_f sum_k |A_jk p_k|
//                                  A and p rounded (1/2 ulp each), the three
//                                  products and two sums (1/2 ulp each):
//                                  2.5 ulps, 4 with a margin
//   + ulp_f(x_j) / 2               rounding s + A p
// and the surface point adds ulp_f(surface_j) / 2 + kFloatProductUlps eps_f
// r (its direction and length in float). 0.1 um is therefore out of reach
// for absolute coordinates beyond 1024 mm however apply is written; the
// test measures how close to the bound the errors come, and that reading
// coordinates relative to a nearby datum (in double, before the cast) gives
// back the precision.
constexpr double kFloatEps = std::numeric_limits<float>::epsilon();
constexpr double kFloatProductUlps = 4.0;
constexpr double kFloatTargetMm = 1e-4;  // 0.1 um, the float apply target

double FloatUlp(double x) {
  const double a = std::abs(x);
  return a == 0.0 ? 0.0 : std::exp2(std::floor(std::log2(a))) * kFloatEps;
}

struct FloatApplyFigures {
  double max_tip_error = 0.0;       // largest coordinate error, mm
  double max_tip_error_3d = 0.0;    // largest |tip_f - tip_d|, mm
  double max_surface_error = 0.0;   // largest coordinate error, mm
  double max_ratio_to_bound = 0.0;  // tip coordinates
  double max_bound = 0.0;           // largest per-coordinate bound, mm
};

// Applies `truth`'s calibration to every point of `data`, its scale readings
// taken relative to `datum` (subtracted in double), in float and in double.
FloatApplyFigures CompareFloatApply(const sim::Truth& truth,
                                    const Dataset& data,
                                    const Eigen::Vector3d& datum) {
  core::ProbeCalibration<double> cal_d;
  core::ProbeCalibration<float> cal_f;
  cal_d.SetIdentity();
  cal_f.SetIdentity();
  cal_d.SetSharedFrame(truth.machine_from_probe, truth.tip_radius);
  cal_f.SetSharedFrame(truth.machine_from_probe.cast<float>(),
                       static_cast<float>(truth.tip_radius));
  FloatApplyFigures f;
  for (std::size_t i = 0; i < data.size(); ++i) {
    const Eigen::Vector3d s = data.scale_in_machine[i] - datum;
    const Eigen::Vector3d& p = data.deflection_in_probe[i];
    Eigen::Vector3d surface_d, tip_d;
    Eigen::Vector3f surface_f, tip_f;
    EXPECT_EQ(cal_d.SurfacePoint(s, p, 0, core::kDefaultMinDeflection,
                                 &surface_d, &tip_d),
              core::CoreStatus::kOk);
    EXPECT_EQ(
        cal_f.SurfacePoint(s.cast<float>(), p.cast<float>(), 0,
                           static_cast<float>(core::kDefaultMinDeflection),
                           &surface_f, &tip_f),
        core::CoreStatus::kOk);
    const Eigen::Vector3d ap =
        truth.machine_from_probe.cwiseAbs() * p.cwiseAbs();
    for (int j = 0; j < 3; ++j) {
      const double tip_bound = 0.5 * FloatUlp(s(j)) +
                               kFloatProductUlps * kFloatEps * ap(j) +
                               0.5 * FloatUlp(tip_d(j));
      const double surface_bound =
          tip_bound + 0.5 * FloatUlp(surface_d(j)) +
          kFloatProductUlps * kFloatEps * truth.tip_radius;
      const double tip_error = std::abs(tip_f(j) - tip_d(j));
      const double surface_error = std::abs(surface_f(j) - surface_d(j));
      EXPECT_LE(tip_error, tip_bound) << "point " << i << " axis " << j;
      EXPECT_LE(surface_error, surface_bound) << "point " << i << " axis " << j;
      f.max_tip_error = std::max(f.max_tip_error, tip_error);
      f.max_surface_error = std::max(f.max_surface_error, surface_error);
      f.max_ratio_to_bound =
          std::max(f.max_ratio_to_bound, tip_error / tip_bound);
      f.max_bound = std::max(f.max_bound, tip_bound);
    }
    f.max_tip_error_3d =
        std::max(f.max_tip_error_3d, (tip_f.cast<double>() - tip_d).norm());
  }
  return f;
}

TEST(RobustnessFloatApply, TwoMetresFromTheOriginIsLimitedByFloatResolution) {
  const sim::Truth truth = LinearTruth(kFarCenter);
  const sim::ScanPlan plan = sim::ObservablePlan();
  const Dataset data = SimulateOrDie(truth, plan, Exact(3, plan));

  const FloatApplyFigures absolute =
      CompareFloatApply(truth, data, Eigen::Vector3d::Zero());
  std::printf(
      "float apply, absolute coordinates at 2 m: tip error up to %.4f um per "
      "coordinate (%.4f um in 3D), surface %.4f um; bound %.4f um; largest "
      "error / bound %.3f\n",
      absolute.max_tip_error * 1e3, absolute.max_tip_error_3d * 1e3,
      absolute.max_surface_error * 1e3, absolute.max_bound * 1e3,
      absolute.max_ratio_to_bound);
  // The bound is reached, not merely respected: the error is the float
  // resolution of the coordinates, and 0.1 um is beyond it at 2 m. (Half a
  // million roundings of two independent half-ulps: the largest sum is
  // within a few percent of one ulp; 0.5 has a wide margin.)
  EXPECT_GE(absolute.max_ratio_to_bound, 0.5);
  EXPECT_GT(absolute.max_bound, kFloatTargetMm);

  // Relative to a datum near the sphere (a workpiece or machine-zone origin,
  // subtracted in double): coordinates within 32 mm, ulp_f 3.8e-6 mm.
  const FloatApplyFigures relative = CompareFloatApply(truth, data, kFarCenter);
  std::printf(
      "float apply, relative to a datum at the sphere: tip error up to %.5f "
      "um per coordinate (%.5f um in 3D), surface %.5f um; bound %.5f um\n",
      relative.max_tip_error * 1e3, relative.max_tip_error_3d * 1e3,
      relative.max_surface_error * 1e3, relative.max_bound * 1e3);
  EXPECT_LT(relative.max_tip_error_3d, kFloatTargetMm);
  EXPECT_LT(relative.max_surface_error, kFloatTargetMm);
}

// --- Order, duplicates, groups ---------------------------------------------

// A seeded Fisher-Yates permutation (std::shuffle's algorithm is not
// specified by the standard; sim::Random's draws are).
std::vector<std::size_t> Permutation(std::size_t n, std::uint64_t seed) {
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), std::size_t{0});
  sim::Random random(seed);
  for (std::size_t i = n; i > 1; --i) {
    std::swap(order[i - 1], order[random.Bits() % i]);
  }
  return order;
}

// Two solves of data with the same optimum: quantities within both solves'
// resolution.
void ExpectSameOptimum(const CalibrationResult& a, const Dataset& data_a,
                       const CalibrationResult& b, const Dataset& data_b,
                       const CalibrationOptions& options,
                       const sim::Truth& truth, const std::string& label) {
  const std::vector<double> tol =
      Sum(SolverTolerance(data_a, options, truth, a),
          SolverTolerance(data_b, options, truth, b));
  EXPECT_LE(WorstRatio(Quantities(a), Quantities(b), tol, label), 1.0) << label;
}

TEST(RobustnessPointOrder, ShuffledDataGiveTheSameCalibration) {
  const sim::Truth truth = LinearTruth(kTableCenter);
  const Dataset data = SimulateOrDie(truth, sim::ObservablePlan(), Noise(5));
  const std::vector<std::size_t> order = Permutation(data.size(), 99);
  const Dataset shuffled = data.Select(order);
  for (ProgressiveOrder progressive :
       {ProgressiveOrder::kNone, ProgressiveOrder::kSpread}) {
    CalibrationOptions options = Options(truth);
    options.progressive = progressive;
    const CalibrationResult a = CalibrateOrDie(data, options);
    const CalibrationResult b = CalibrateOrDie(shuffled, options);
    const std::string label = std::string("shuffled, progressive ") +
                              ProgressiveOrderName(progressive);
    ExpectSameOptimum(a, data, b, shuffled, options, truth, label);
    // The residuals follow their points: |de_i| <= sum_q |de_i/dq| |dq|,
    // with |de/dA_rc| <= max |p|, |de/dc_j| <= 1, |de/dr| = 1.
    const std::vector<double> tol =
        Sum(SolverTolerance(data, options, truth, a),
            SolverTolerance(shuffled, options, truth, b));
    double residual_tol = 0.0;
    for (std::size_t q = 0; q < 13; ++q) {
      residual_tol += (q < 9 ? a.max_deflection : 1.0) * tol[q];
    }
    ASSERT_EQ(b.point_residuals.size(), order.size());
    for (std::size_t j = 0; j < order.size(); ++j) {
      EXPECT_NEAR(b.point_residuals[j], a.point_residuals[order[j]],
                  residual_tol)
          << label << " point " << j;
    }
    const std::vector<double> sd_a = Sds(a), sd_b = Sds(b);
    for (std::size_t q = 0; q < sd_a.size(); ++q) {
      EXPECT_NEAR(sd_b[q] / sd_a[q], 1.0, SdRelativeTolerance(a, b))
          << label << " " << QuantityName(q);
    }
    EXPECT_EQ(a.uncertainty.undetermined.size(),
              b.uncertainty.undetermined.size())
        << label;
  }
}

TEST(RobustnessDuplicatedPoints, SameOptimumAndSdsShrinkAsIfIndependent) {
  // Every point twice. The cost doubles, so the optimum is the same. The
  // library treats the copies as independent measurements: the residual
  // variance sum e^2 / (N - p) becomes 2 sum e^2 / (2N - p) and J^T J
  // doubles, so every sd shrinks by sqrt((N - p) / (2N - p)), about
  // 1 / sqrt(2). That is what the library does (pinned here); it is not
  // honest, copies are not new information, and nothing warns yet.
  const sim::Truth truth = LinearTruth(kTableCenter);
  const Dataset data = SimulateOrDie(truth, sim::ObservablePlan(), Noise(8));
  std::vector<std::size_t> twice;
  for (std::size_t i = 0; i < data.size(); ++i) {
    twice.push_back(i);
    twice.push_back(i);
  }
  const Dataset doubled = data.Select(twice);
  const CalibrationOptions options = Options(truth);
  const CalibrationResult a = CalibrateOrDie(data, options);
  const CalibrationResult b = CalibrateOrDie(doubled, options);
  ExpectSameOptimum(a, data, b, doubled, options, truth, "duplicated");
  const double n = static_cast<double>(data.size());
  const double p = static_cast<double>(a.uncertainty.num_unknowns);
  const double expected = std::sqrt((n - p) / (2.0 * n - p));
  const std::vector<double> sd_a = Sds(a), sd_b = Sds(b);
  double worst = 0.0;
  for (std::size_t q = 0; q < sd_a.size(); ++q) {
    const double ratio = sd_b[q] / sd_a[q];
    worst = std::max(worst, std::abs(ratio / expected - 1.0));
    EXPECT_NEAR(ratio / expected, 1.0, SdRelativeTolerance(a, b))
        << QuantityName(q);
  }
  std::printf(
      "duplicated: sd ratio %.6f expected sqrt((N-p)/(2N-p)) = %.6f (N = %.0f, "
      "p = %.0f), largest relative deviation %.2e; residual sigma %.4f -> "
      "%.4f um; %zu -> %zu quantities flagged\n",
      sd_b[9] / sd_a[9], expected, n, p, worst, a.residuals.sigma * 1e3,
      b.residuals.sigma * 1e3, a.uncertainty.undetermined.size(),
      b.uncertainty.undetermined.size());
}

TEST(RobustnessSingleGroup, OneGroupIdCalibratesLikeMany) {
  // `group` (one scan segment) is used only by the progressive driver;
  // every point in group 0 must give the same optimum, progressive or not
  // (the paper order then takes the first 2^j points of the whole scan: the
  // early stages are one circle, coplanar, and are skipped).
  const sim::Truth truth = LinearTruth(kTableCenter);
  const Dataset data = SimulateOrDie(truth, sim::ObservablePlan(), Noise(13));
  Dataset one_group = data;
  std::fill(one_group.group.begin(), one_group.group.end(), 0);
  for (ProgressiveOrder progressive :
       {ProgressiveOrder::kNone, ProgressiveOrder::kPaper,
        ProgressiveOrder::kSpread}) {
    CalibrationOptions options = Options(truth);
    options.progressive = progressive;
    const CalibrationResult a = CalibrateOrDie(data, options);
    const CalibrationResult b = CalibrateOrDie(one_group, options);
    ExpectSameOptimum(a, data, b, one_group, options, truth,
                      std::string("one group, progressive ") +
                          ProgressiveOrderName(progressive));
  }
}

// Points of `data` whose group is in `keep` (simulate.h numbering).
Dataset KeepGroups(const Dataset& data, const std::vector<int>& keep) {
  std::vector<std::size_t> idx;
  for (std::size_t i = 0; i < data.size(); ++i) {
    if (std::find(keep.begin(), keep.end(), data.group[i]) != keep.end()) {
      idx.push_back(i);
    }
  }
  return data.Select(idx);
}

// Data that may not determine the calibration: the calibration is either
// refused, or every quantity it does not flag is right: within kSdMultiple of
// its reported sd plus the rounding of exact data. Never a silent wrong
// answer. The frame counts as one quantity: a flag on any matrix or axis
// entry says the frame is not determined (a rotation's entries are not
// separately meaningful; at a solution far off the truth the linearised sds
// of the entries of one rotation differ by its derivatives, e.g. a cosine
// entry near 1 has a small sd).
void ExpectRefusedOrHonest(const Dataset& data,
                           const CalibrationOptions& options,
                           const sim::Truth& truth, const std::string& label) {
  CalibrationResult result;
  const Status status = Calibrate(data, options, &result);
  if (!status.ok()) {
    std::printf("%s: refused: %s\n", label.c_str(), status.message().c_str());
    return;
  }
  std::printf(
      "%s: calibrated, rank %d of %d, %zu quantities flagged, tip radius "
      "%.6f (truth %.6f), centre off by %.3g mm, matrix by %.3g\n",
      label.c_str(), result.uncertainty.rank, result.uncertainty.num_unknowns,
      result.uncertainty.undetermined.size(),
      result.parameters.frame().tip_radius, truth.tip_radius,
      (result.parameters.sphere_center - truth.sphere_center).norm(),
      (result.parameters.frame().machine_from_probe - truth.machine_from_probe)
          .cwiseAbs()
          .maxCoeff());
  std::vector<std::string> names;
  for (int e = 0; e < 9; ++e) {
    names.push_back("matrix[" + std::to_string(e / 3) + "][" +
                    std::to_string(e % 3) + "]");
  }
  names.push_back("tip_radius");
  for (int j = 0; j < 3; ++j) {
    names.push_back("sphere_center[" + std::to_string(j) + "]");
  }
  for (std::size_t k = 1; k < result.parameters.offsets.size(); ++k) {
    for (int j = 0; j < 3; ++j) {
      names.push_back("offsets[" + std::to_string(k) + "][" +
                      std::to_string(j) + "]");
    }
  }
  const std::vector<double> est = Quantities(result);
  const std::vector<double> exact =
      Quantities(sim::ParametersAtTruth(truth, core::ModelType::kLinear));
  const std::vector<double> sd = Sds(result);
  const std::vector<double> rounding =
      DataRoundingTolerance(data, options, truth);
  ASSERT_EQ(names.size(), est.size());
  bool frame_flagged = false;
  for (const Undetermined& u : result.uncertainty.undetermined) {
    frame_flagged |= sim::IsFrameQuantity(u.quantity);
  }
  for (std::size_t q = 0; q < names.size(); ++q) {
    bool flagged = q < 9 && frame_flagged;
    for (const Undetermined& u : result.uncertainty.undetermined) {
      flagged |= u.quantity == names[q];
    }
    if (flagged) continue;
    EXPECT_LE(std::abs(est[q] - exact[q]), kSdMultiple * sd[q] + rounding[q])
        << label << ": " << names[q] << " is off and not flagged";
  }
}

// The two frames of the single-circle cases: the paper's (near the machine
// axes) and one turned 90 degrees about machine X, so that the identity
// start tilts the tip centres off the circle's plane and the solve runs.
std::vector<std::pair<std::string, Eigen::Matrix3d>> Frames() {
  Eigen::Matrix3d turned;
  turned << 1, 0, 0,  //
      0, 0, -1,       //
      0, 1, 0;
  return {{"paper frame", sim::PaperTruth().machine_from_probe},
          {"turned 90 deg", turned}};
}

// Calibrates `data` of `truth` with either model, with and without the tip
// radius given, each refused or honest.
void ExpectRefusedOrHonestForAllOptions(const Dataset& data,
                                        const sim::Truth& truth,
                                        const std::string& label) {
  for (core::ModelType model :
       {core::ModelType::kRigid, core::ModelType::kLinear}) {
    for (bool tip_given : {false, true}) {
      CalibrationOptions options = Options(truth, model);
      if (tip_given) options.tip_radius = truth.tip_radius;
      ExpectRefusedOrHonest(data, options, truth,
                            label + ", " + core::ModelName(model) +
                                (tip_given ? ", tip radius given" : ""));
    }
  }
}

TEST(RobustnessSingleGroup, OneCircleIsRefusedOrFlagged) {
  // The equator at two depths: every scale reading in one plane, refused
  // before any solve.
  sim::ScanPlan plan = sim::ObservablePlan();
  plan.great_circles = false;
  plan.latitude_elevations_deg = {0.0};
  const sim::Truth table = LinearTruth(kTableCenter);
  const Dataset equator = SimulateOrDie(table, plan, Noise(17));
  CalibrationResult result;
  const Status status = Calibrate(equator, Options(table), &result);
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(status.message().find("coplanar"), std::string::npos)
      << status.message();
  // A latitude circle at two depths: the readings lie on two parallel
  // circles, (d2 - d1) sin(e) apart, so the input check passes; but the tip
  // centres are one circle, which a sphere of radius R + r fits at any
  // height on its axis with a matching r (with r known, at two heights).
  plan.latitude_elevations_deg = {30.0};
  for (const auto& [frame_name, frame] : Frames()) {
    sim::Truth truth = table;
    truth.machine_from_probe = frame;  // a rotation: both models hold it
    for (bool noisy : {false, true}) {
      const Dataset circle =
          SimulateOrDie(truth, plan, noisy ? Noise(17) : Exact(17, plan));
      ExpectRefusedOrHonestForAllOptions(circle, truth,
                                         "one latitude circle, " + frame_name +
                                             (noisy ? ", noisy" : ", exact"));
    }
  }
}

TEST(RobustnessSingleGroup, SecondOrientationOnOneCircle) {
  // Orientation 0 scans the full plan; orientation 1 (a second head angle)
  // only one circle. Its offset is three unknowns fixed by the circle given
  // R + r from orientation 0: locally determined on a latitude circle (but
  // the sphere mirrored through the circle's plane fits too), not along the
  // axis of a great circle (first order zero there).
  const sim::ScanPlan plan = sim::ObservablePlan();
  const int circles = plan.NumCircles();
  const int depths = static_cast<int>(plan.depths_mm.size());
  for (const auto& [frame_name, frame] : Frames()) {
    sim::Truth truth = LinearTruth(kTableCenter);
    truth.machine_from_probe = frame;
    truth.offset_in_machine.push_back(Eigen::Vector3d(12.0, -7.0, 40.0));
    for (int circle : {0, 3}) {  // about X (great), 30 degrees latitude
      std::vector<int> groups;
      for (int g = 0; g < circles * depths; ++g) groups.push_back(g);
      for (int d = 0; d < depths; ++d) {
        groups.push_back((circles + circle) * depths + d);
      }
      for (bool noisy : {false, true}) {
        const Dataset data = KeepGroups(
            SimulateOrDie(truth, plan, noisy ? Noise(19) : Exact(19, plan)),
            groups);
        ExpectRefusedOrHonestForAllOptions(
            data, truth,
            "orientation 1 on " +
                std::string(circle == 0 ? "a great" : "a latitude") +
                " circle, " + frame_name + (noisy ? ", noisy" : ", exact"));
      }
    }
  }
}

}  // namespace
}  // namespace probecal
