// Accuracy against the physical limit (docs/physics.md P2, P4): Monte Carlo
// trials of measurement noise (docs/physics.md P3 reading 2: scale and probe
// noise, truth fixed), each calibrated from scratch, compared with the
// Cramer-Rao bound at the truth and with the standard deviations the
// calibration reports; the one place where least squares is not efficient
// (probe noise in the linear model) measured against its predicted bias;
// and a plan that leaves the frame unobservable flagged in every trial.
//
// Noise along the normal: the residual e = |s + A p - c| - (R + r) moves by
// n . (ds + A dp) to first order, so Gaussian noise sigma_s per machine axis
// on s and sigma_p per probe axis on p give sigma^2 = sigma_s^2 + sigma_p^2
// |A^T n|^2 (simulation/design_study.h NoiseAlongNormal): for a rotation A
// the same at every point; for the linear truth below (gains within 0.4%,
// cross-talk within 0.2%) |A^T n|^2 stays within 1% of 1, which moves the
// bound by under 0.3%, so the bound takes the constant sigma of a rotation.
//
// Errors in variables. The probe reading p is also the regressor of the
// frame: de/dA_rc = n_r p_c. Its noise correlates with the residual's
// noise, E[(n^T A dp) n_r dp_c] = sigma_p^2 n_r (A^T n)_c, so least squares
// is biased by
//   E[theta_hat - theta] = -sigma_p^2 (J^T J)^-1 sum_i g_i,
//   g_i = (n_i (A^T n_i)^T row-major, 0 (centre), 0 (tip radius)),
// which relative to the bound grows as sigma_p^2 sqrt(N) / (sigma d_t), d_t
// the tangential deflection: with the paper's 2 um probe noise and sub-mm
// depths it is 0.35-0.65 of the bound for the linear model's entries
// (measured below). A rotation is immune: n . (w x A dp) is uncorrelated
// with n . A dp for isotropic A dp. So the rigid designs use the paper's
// 2 um + 2 um, and the linear designs a probe quieter than the scales
// (2 um + 0.5 um: bias about 0.04 of the bound; scanning probes resolve far
// below 0.5 um), where the estimator is efficient; the paper's noise on the
// linear model is a test of its own.
//
// Tolerances (every figure is printed by the test):
//  - kBoundRelTol = 0.10: the RMS error of each quantity within 10% of its
//    bound (efficiency bound / RMS at least 0.9). The RMS of n Gaussian
//    errors has a relative sd of 1 / sqrt(2 n); 200 trials give 5%, so 10%
//    would be two sds and some of the 13 quantities of each design would
//    fail by chance. With kTrials = 2000 the sd is 1.6% and 10% is six of
//    them. The rest of the budget covers what makes the estimator not exactly efficient: second-
//    order terms of the rotation (a rotation entry's error has a -|w|^2 / 2
//    part: under 1% on the diagonal entries at the rotation bounds of these
//    designs, 2-5e-3 rad), the errors-in-variables bias above (0.2% in the
//    RMS of the linear designs), the non-constant noise of the linear truth
//    (0.3%).
//  - kReportedSdRelTol = 0.20: the mean reported sd within 20% of the
//    scatter (sample sd) of the estimates: the scatter has the same 1.6%
//    statistical uncertainty; the reported sd (residual sigma from ~500
//    points, at the estimate) varies by ~3% from trial to trial.
//  - kBiasSeMultiple = 5: the measured mean error agrees with the predicted
//    bias within five standard errors of the mean (sd / sqrt(n), 0.02 of the
//    bound) plus kBiasRelTol = 10% of the bias (its O(sigma^3) remainder).
//
// Run time: a calibration takes a few ms (32-48 points per circle, not fewer
// trials); trials run on two std::threads, trial t seeded by its index, so
// the results do not depend on the scheduling.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "probecal/calibration/calibration.h"
#include "probecal/core/probe_model.h"
#include "probecal/simulation/design_study.h"
#include "probecal/simulation/simulate.h"
#include "support/frame_quantities.h"
#include "support/sim_support.h"

namespace probecal {
namespace {

constexpr int kTrials = 2000;
constexpr int kFlagTrials = 200;
constexpr int kThreads = 2;
constexpr double kBoundRelTol = 0.10;
constexpr double kReportedSdRelTol = 0.20;
constexpr double kBiasSeMultiple = 5.0;
constexpr double kBiasRelTol = 0.10;
// The paper's errors (docs/method.md M8), mm per axis.
constexpr double kPaperScaleNoise = 0.002;
constexpr double kPaperProbeNoise = 0.002;
// A probe quieter than the scales (see the errors-in-variables note).
constexpr double kQuietProbeNoise = 0.0005;

// The quantities compared: matrix entries (row-major), tip radius, centre.
constexpr int kNumQuantities = test::kNumFrameQuantities;
const char* const kQuantityNames[kNumQuantities] = {
    "A[0][0]",  "A[0][1]",  "A[0][2]", "A[1][0]", "A[1][1]",
    "A[1][2]",  "A[2][0]",  "A[2][1]", "A[2][2]", "tip_radius",
    "centre.x", "centre.y", "centre.z"};

using Values = test::FrameValues;
using test::Estimates;
using test::StandardDeviations;

struct Design {
  std::string name;
  core::ModelType model;
  sim::Truth truth;
  sim::ScanPlan plan;
  double scale_noise = kPaperScaleNoise;
  double probe_noise = kPaperProbeNoise;

  double Sigma() const {
    return sim::NoiseAlongNormal(scale_noise, probe_noise);
  }
};

struct Trial {
  StatusCode code = StatusCode::kOk;
  std::string message;
  Values estimate = Values::Zero();
  Values reported_sd = Values::Zero();
  bool determined = false;
  bool frame_flagged = false;
};

// Calibrates `count` noisy scans of the design, trial t seeded by
// seed_base + t, on kThreads threads (trial t on thread t % kThreads).
std::vector<Trial> RunTrials(const Design& design, int count,
                             std::uint64_t seed_base) {
  std::vector<Trial> trials(count);
  auto work = [&](int first) {
    for (int t = first; t < count; t += kThreads) {
      sim::ErrorModel errors;
      errors.seed = seed_base + static_cast<std::uint64_t>(t);
      errors.scale_noise_mm = design.scale_noise;
      errors.probe_noise_mm = design.probe_noise;
      Dataset data;
      Trial& trial = trials[t];
      Status status = sim::Simulate(design.truth, design.plan, errors, &data);
      if (status.ok()) {
        CalibrationOptions options;
        options.model = design.model;
        options.sphere_radius = design.truth.sphere_radius;
        CalibrationResult result;
        status = Calibrate(data, options, &result);
        if (status.ok()) {
          trial.estimate = Estimates(result.parameters);
          trial.reported_sd = StandardDeviations(result.uncertainty);
          trial.determined = result.uncertainty.determined;
          for (const Undetermined& u : result.uncertainty.undetermined) {
            trial.frame_flagged |= sim::IsFrameQuantity(u.quantity);
          }
        }
      }
      trial.code = status.code();
      trial.message = status.message();
    }
  };
  std::vector<std::thread> threads;
  for (int k = 0; k < kThreads; ++k) threads.emplace_back(work, k);
  for (std::thread& thread : threads) thread.join();
  return trials;
}

Dataset NoiseFree(const Design& design) {
  Dataset data;
  const Status status =
      sim::Simulate(design.truth, design.plan, sim::ErrorModel(), &data);
  EXPECT_TRUE(status.ok()) << status.message();
  return data;
}

CalibrationUncertainty BoundAtTruth(const Design& design) {
  CalibrationOptions options;
  options.model = design.model;
  options.sphere_radius = design.truth.sphere_radius;
  CalibrationUncertainty bound;
  const Status status =
      CramerRaoBound(NoiseFree(design), options,
                     sim::ParametersAtTruth(design.truth, design.model),
                     design.Sigma(), &bound);
  EXPECT_TRUE(status.ok()) << status.message();
  return bound;
}

// Per-quantity statistics of the trials about the truth.
struct Statistics {
  Values rms = Values::Zero();  // about the truth
  Values mean_error = Values::Zero();
  Values scatter = Values::Zero();   // sample sd about the mean
  Values reported = Values::Zero();  // mean reported sd
};

Statistics Summarize(const std::vector<Trial>& trials, const Values& truth) {
  Statistics s;
  const double n = static_cast<double>(trials.size());
  for (const Trial& t : trials) {
    const Values e = t.estimate - truth;
    s.rms += e.cwiseAbs2();
    s.mean_error += e;
    s.reported += t.reported_sd;
  }
  s.rms = (s.rms / n).cwiseSqrt();
  s.mean_error /= n;
  s.reported /= n;
  for (const Trial& t : trials) {
    s.scatter += (t.estimate - truth - s.mean_error).cwiseAbs2();
  }
  s.scatter = (s.scatter / (n - 1.0)).cwiseSqrt();
  return s;
}

void PrintTable(const Design& design, const CalibrationUncertainty& bound,
                const Values& truth, const Statistics& s, double seconds) {
  const Values b = StandardDeviations(bound);
  std::printf(
      "\n%s (%s): %d trials in %.1f s; noise %.2f um scale + %.2f um probe "
      "per axis, sigma %.3f um along the normal; %zu points, rank %d/%d\n"
      "| quantity | truth | RMS error | bound | RMS / bound | efficiency "
      "(bound/RMS)^2 | mean error / bound | scatter sd | mean reported sd | "
      "reported / scatter |\n|---|---|---|---|---|---|---|---|---|---|\n",
      design.name.c_str(), core::ModelName(design.model), kTrials, seconds,
      design.scale_noise * 1e3, design.probe_noise * 1e3, design.Sigma() * 1e3,
      NoiseFree(design).size(), bound.rank, bound.num_unknowns);
  for (int q = 0; q < kNumQuantities; ++q) {
    std::printf(
        "| %s | %.6f | %.3e | %.3e | %.3f | %.3f | %+.3f | %.3e | %.3e | "
        "%.3f |\n",
        kQuantityNames[q], truth(q), s.rms(q), b(q), s.rms(q) / b(q),
        (b(q) / s.rms(q)) * (b(q) / s.rms(q)), s.mean_error(q) / b(q),
        s.scatter(q), s.reported(q), s.reported(q) / s.scatter(q));
  }
}

// Runs the trials of a design; all must calibrate.
std::vector<Trial> RunAll(const Design& design, std::uint64_t seed_base,
                          double* seconds) {
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<Trial> trials = RunTrials(design, kTrials, seed_base);
  *seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0)
          .count();
  for (const Trial& t : trials) {
    EXPECT_EQ(t.code, StatusCode::kOk) << design.name << ": " << t.message;
  }
  return trials;
}

// A truth off the machine origin, the paper's probe frame (docs/method.md M8).
sim::Truth RigidTruth() {
  sim::Truth truth = sim::PaperTruth();
  truth.sphere_center = Eigen::Vector3d(120.0, -80.0, -250.0);
  return truth;
}

// The paper's frame with gains within 0.4% and cross-talk within 0.2%.
sim::Truth LinearTruth() {
  sim::Truth truth = RigidTruth();
  Eigen::Matrix3d gains;
  gains << 1.004, 0.002, -0.001,  //
      -0.0015, 0.997, 0.002,      //
      0.001, -0.002, 1.002;
  truth.machine_from_probe = truth.machine_from_probe * gains;
  return truth;
}

// Identifiable designs (docs/physics.md P1): several depths, a tangential
// deflection and latitude circles (the linear model needs them).
std::vector<Design> IdentifiableDesigns() {
  sim::ScanPlan two_depths = sim::ObservablePlan();
  two_depths.friction_ratio = 0.4;
  two_depths.points_per_circle = 48;
  sim::ScanPlan three_depths = sim::ObservablePlan();
  three_depths.depths_mm = {0.1, 0.2, 0.3};
  three_depths.friction_ratio = 0.3;
  three_depths.latitude_elevations_deg = {-30.0, 30.0, 60.0};
  three_depths.points_per_circle = 32;
  return {
      {"rigid_2depths", core::ModelType::kRigid, RigidTruth(), two_depths},
      {"rigid_3depths", core::ModelType::kRigid, RigidTruth(), three_depths},
      {"linear_2depths", core::ModelType::kLinear, LinearTruth(), two_depths,
       kPaperScaleNoise, kQuietProbeNoise},
      {"linear_3depths", core::ModelType::kLinear, LinearTruth(), three_depths,
       kPaperScaleNoise, kQuietProbeNoise},
  };
}

class Efficiency : public ::testing::TestWithParam<int> {};

TEST_P(Efficiency, RmsErrorMeetsTheBoundAndReportedSdsTheScatter) {
  const Design design = IdentifiableDesigns()[GetParam()];
  const CalibrationUncertainty bound = BoundAtTruth(design);
  ASSERT_EQ(bound.rank, bound.num_unknowns) << design.name;
  const Values b = StandardDeviations(bound);
  const Values truth =
      Estimates(sim::ParametersAtTruth(design.truth, design.model));
  double seconds = 0.0;
  const std::vector<Trial> trials =
      RunAll(design, 1'000'000ull * (GetParam() + 1), &seconds);
  const Statistics s = Summarize(trials, truth);
  PrintTable(design, bound, truth, s, seconds);
  for (int q = 0; q < kNumQuantities; ++q) {
    EXPECT_NEAR(s.rms(q) / b(q), 1.0, kBoundRelTol)
        << design.name << " " << kQuantityNames[q];
    EXPECT_NEAR(s.reported(q) / s.scatter(q), 1.0, kReportedSdRelTol)
        << design.name << " " << kQuantityNames[q];
  }
}

INSTANTIATE_TEST_SUITE_P(Designs, Efficiency, ::testing::Range(0, 4),
                         [](const ::testing::TestParamInfo<int>& info) {
                           return IdentifiableDesigns()[info.param].name;
                         });

// J^T J of the linear model at the truth, built here from the residual's
// derivatives (de/dA_rc = n_r p_c, de/dc = -n, de/dr = -1; parameters
// A row-major, c, r), and the errors-in-variables sum of g_i.
void LinearNormalEquations(const Design& design,
                           Eigen::Matrix<double, 13, 13>* jtj, Values* g_sum) {
  const Dataset data = NoiseFree(design);
  const Eigen::Matrix3d& a = design.truth.machine_from_probe;
  jtj->setZero();
  g_sum->setZero();
  for (std::size_t i = 0; i < data.size(); ++i) {
    const Eigen::Vector3d& p = data.deflection_in_probe[i];
    const Eigen::Vector3d n =
        (data.scale_in_machine[i] + a * p - design.truth.sphere_center)
            .normalized();
    const Eigen::Vector3d atn = a.transpose() * n;
    Values j, g = Values::Zero();
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) {
        j(3 * r + c) = n(r) * p(c);
        g(3 * r + c) = n(r) * atn(c);
      }
    }
    j(9) = -1.0;
    j.tail<3>() = -n;
    *jtj += j * j.transpose();
    *g_sum += g;
  }
}

TEST(ErrorsInVariables, PaperProbeNoiseBiasesTheLinearModelAsPredicted) {
  // The linear model with the paper's 2 um + 2 um: the scatter still meets
  // the bound and the reported sds, but the estimate is biased by the
  // probe noise in the regressor, by the predicted amount.
  Design design = IdentifiableDesigns()[3];
  design.name = "linear_3depths_paper_noise";
  design.probe_noise = kPaperProbeNoise;
  const CalibrationUncertainty bound = BoundAtTruth(design);
  const Values b = StandardDeviations(bound);
  const Values truth =
      Estimates(sim::ParametersAtTruth(design.truth, design.model));

  Eigen::Matrix<double, 13, 13> jtj;
  Values g_sum;
  LinearNormalEquations(design, &jtj, &g_sum);
  const Eigen::Matrix<double, 13, 13> inverse = jtj.inverse();
  const Values predicted_bias =
      -design.probe_noise * design.probe_noise * (inverse * g_sum);
  // The hand-built J^T J reproduces the bound (an independent check of
  // CramerRaoBound for the linear model: rounding of two inversions).
  for (int q = 0; q < kNumQuantities; ++q) {
    EXPECT_NEAR(design.Sigma() * std::sqrt(inverse(q, q)), b(q), 1e-8 * b(q))
        << kQuantityNames[q];
  }

  double seconds = 0.0;
  const std::vector<Trial> trials = RunAll(design, 9'000'000ull, &seconds);
  const Statistics s = Summarize(trials, truth);
  PrintTable(design, bound, truth, s, seconds);
  std::printf(
      "| quantity | mean error / bound | predicted bias / bound | "
      "sqrt(RMS^2 - bias^2) / bound |\n|---|---|---|---|\n");
  double largest = 0.0;
  for (int q = 0; q < kNumQuantities; ++q) {
    const double debiased =
        std::sqrt(s.rms(q) * s.rms(q) - predicted_bias(q) * predicted_bias(q));
    std::printf("| %s | %+.3f | %+.3f | %.3f |\n", kQuantityNames[q],
                s.mean_error(q) / b(q), predicted_bias(q) / b(q),
                debiased / b(q));
    largest = std::max(largest, std::abs(predicted_bias(q) / b(q)));
    const double se = s.scatter(q) / std::sqrt(static_cast<double>(kTrials));
    EXPECT_NEAR(
        s.mean_error(q), predicted_bias(q),
        kBiasSeMultiple * se + kBiasRelTol * std::abs(predicted_bias(q)))
        << kQuantityNames[q];
    // Less the bias, the estimator meets the bound; the reported sds
    // describe the scatter, not the bias.
    EXPECT_NEAR(debiased / b(q), 1.0, kBoundRelTol) << kQuantityNames[q];
    EXPECT_NEAR(s.reported(q) / s.scatter(q), 1.0, kReportedSdRelTol)
        << kQuantityNames[q];
  }
  // The effect is real at the paper's noise: a third of the bound or more.
  EXPECT_GT(largest, 0.3);
}

TEST(Unobservable, PaperPlanFlagsTheFrameInEveryTrial) {
  // docs/physics.md P1, P3 reading 2: one depth, radial deflection, the paper's
  // 2 um + 2 um. The rotation is invisible; every trial must say so, or
  // refuse the solve. (32 points per circle: the flag does not depend on N.)
  // The rigid model flags the frame in every trial. The linear and paper5
  // models mostly end at the collapsed optimum (gains -> 0, r -> r - d:
  // with one radial depth the readings p carry only noise, so dropping
  // them lowers the cost), which the calibration refuses as non-physical.
  for (core::ModelType model :
       {core::ModelType::kRigid, core::ModelType::kPaper5,
        core::ModelType::kLinear}) {
    Design design{"paper", model, sim::PaperTruth(), sim::PaperPlan()};
    design.plan.points_per_circle = 32;
    const auto t0 = std::chrono::steady_clock::now();
    const std::vector<Trial> trials =
        RunTrials(design, kFlagTrials, 7'000'000ull);
    int flagged = 0, refused = 0;
    for (std::size_t t = 0; t < trials.size(); ++t) {
      const Trial& trial = trials[t];
      if (trial.code == StatusCode::kNumericalError &&
          trial.message.find("non-physical") != std::string::npos) {
        ++refused;
        continue;
      }
      ASSERT_EQ(trial.code, StatusCode::kOk) << trial.message;
      flagged += trial.frame_flagged ? 1 : 0;
      EXPECT_TRUE(trial.frame_flagged)
          << core::ModelName(model) << " trial " << t;
      EXPECT_FALSE(trial.determined);
    }
    std::printf(
        "paper plan, %-6s: %d trials in %.1f s: frame flagged in %d, "
        "refused as non-physical in %d, reported determined in %d\n",
        core::ModelName(model), kFlagTrials,
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0)
            .count(),
        flagged, refused, kFlagTrials - flagged - refused);
    EXPECT_EQ(flagged + refused, kFlagTrials);
    if (model == core::ModelType::kRigid) EXPECT_EQ(flagged, kFlagTrials);
  }
}

}  // namespace
}  // namespace probecal
