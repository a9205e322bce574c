// Errors in variables (docs/adequacy.md): probe-reading noise on a large
// plan. Plain least squares shrinks the matrix (the probe noise's share of
// each residual, probe^2 |A^T u_i|^2, grows with A) by a bias that does not
// fall with N while the sds do; CalibrationResult::probe_noise_bias_sd
// predicts it. Given the noise (NoiseOptions), the residuals are weighted by
// their predicted sds and the fit is at the Cramer-Rao bound of the weighted
// problem, with sds that match the scatter.
//
// Design: the linear model (gains within 0.4%, cross-talk within 0.2%), the
// three great circles and latitude circles at 30 and 60 degrees, depths 0.05
// and 0.3 mm, friction 0.2, kPointsPerCircle points a circle (10,000 points),
// probe noise only (kProbeNoise per probe axis), so that "all the residual
// noise is the probe's" holds and the prediction is exact to first order.
// kSeeds = 120 seeds, seed t = kSeedBase + t; both fits on each seed's data.
//
// Tolerances (every figure is printed):
//  - The plain fit's bias: for each frame quantity (matrix entries, tip
//    radius) the mean error over the seeds in units of its mean reported sd,
//    whose standard error is the scatter over the sd (up to 1.16) over
//    sqrt(kSeeds): 0.11. The largest of them must match the mean predicted
//    probe_noise_bias_sd within kBiasSeMultiple = 4 standard errors (a
//    false alarm of 6e-5 for a Gaussian mean) plus kBiasRelTol = 5% of the
//    prediction: it is first order in the noise, and the remainder is of
//    relative order (probe / tangential deflection)^2, 4% here.
//  - The weighted fit's bias: every quantity's mean error within
//    kBiasSeMultiple standard errors of zero (the weighting removes it).
//  - Efficiency: the pooled RMSE over the seeds / CRLB, sqrt of the mean of
//    RMSE^2 / CRLB^2 over the 13 quantities, <= kEfficiencyLimit = 1.15
//    (the brief's bound). The CRLB is CramerRaoBound's for the noise as
//    given, first order in the noise; at 2 um against the 10 um tangential
//    deflection of the shallow depth the scatter of the matrix entries
//    exceeds it by up to 12%, plain and weighted alike. Measured over 240
//    seeds: 1.04, and 0.98-1.10 in blocks of 60, i.e. a spread of 0.05 at
//    60 seeds, 0.035 at 120: 1.15 is 3 of those above 1.04 (false alarm
//    about 1e-3).
//  - Reported sds: each quantity's mean reported sd within kReportedSdRelTol
//    = 30% of the sample sd of its estimates: the sample sd of 120 draws has
//    a relative sd of 6.5% (3 of them: 20%), plus the up-to-12% excess of
//    the scatter over the first-order sd above.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>
#include <thread>
#include <vector>

#include "probecal/calibration/calibration.h"
#include "probecal/core/probe_model.h"
#include "probecal/simulation/design_study.h"
#include "probecal/simulation/simulate.h"

namespace probecal {
namespace {

constexpr int kSeeds = 120;
constexpr std::uint64_t kSeedBase = 1600;
constexpr int kThreads = 2;
constexpr int kPointsPerCircle = 1000;
constexpr double kProbeNoise = 0.002;  // mm per probe axis
constexpr double kBiasSeMultiple = 4.0;
constexpr double kBiasRelTol = 0.05;
constexpr double kEfficiencyLimit = 1.15;
constexpr double kReportedSdRelTol = 0.30;

// Matrix entries (row-major), tip radius, center.
constexpr int kNumQuantities = 13;
constexpr int kNumFrameQuantities = 10;
const char* const kNames[kNumQuantities] = {
    "A[0][0]", "A[0][1]", "A[0][2]", "A[1][0]",  "A[1][1]",
    "A[1][2]", "A[2][0]", "A[2][1]", "A[2][2]",  "tip_radius",
    "center.x", "center.y", "center.z"};
using Values = Eigen::Matrix<double, kNumQuantities, 1>;

Values Estimates(const CalibrationParameters& p) {
  Values out;
  for (int e = 0; e < 9; ++e) out(e) = p.frame().machine_from_probe(e / 3, e % 3);
  out(9) = p.frame().tip_radius;
  out.tail<3>() = p.sphere_center;
  return out;
}

Values Sds(const CalibrationUncertainty& u) {
  Values out;
  for (int e = 0; e < 9; ++e) out(e) = u.frame().matrix_sd(e / 3, e % 3);
  out(9) = u.frame().tip_radius_sd;
  out.tail<3>() = u.sphere_center_sd;
  return out;
}

sim::Truth LinearTruth() {
  sim::Truth truth = sim::PaperTruth();
  truth.sphere_center = Eigen::Vector3d(120.0, -80.0, -250.0);
  Eigen::Matrix3d gains;
  gains << 1.004, 0.002, -0.001,  //
      -0.0015, 0.997, 0.002,      //
      0.001, -0.002, 1.002;
  truth.machine_from_probe = truth.machine_from_probe * gains;
  return truth;
}

sim::ScanPlan LargePlan() {
  sim::ScanPlan plan = sim::ObservablePlan();
  plan.points_per_circle = kPointsPerCircle;
  return plan;
}

CalibrationOptions Options(bool weighted) {
  CalibrationOptions options;
  options.model = core::ModelType::kLinear;
  options.sphere_radius = LinearTruth().sphere_radius;
  if (weighted) options.noise.probe = kProbeNoise;
  return options;
}

struct Fit {
  Values error = Values::Zero();  // estimate - truth
  Values sd = Values::Zero();     // reported
  double bias_sd = 0.0;           // probe_noise_bias_sd
  bool ok = false;
  std::string message;
};

struct Seed {
  Fit plain, weighted;
};

Fit Run(const Dataset& data, bool weighted, const Values& truth) {
  Fit fit;
  CalibrationResult result;
  const Status status = Calibrate(data, Options(weighted), &result);
  fit.ok = status.ok();
  fit.message = status.message();
  if (!fit.ok) return fit;
  fit.error = Estimates(result.parameters) - truth;
  fit.sd = Sds(result.uncertainty);
  fit.bias_sd = result.probe_noise_bias_sd;
  EXPECT_EQ(result.summary.noise_weighted, weighted);
  return fit;
}

std::vector<Seed> RunSeeds() {
  const sim::Truth truth = LinearTruth();
  const Values truth_values =
      Estimates(sim::ParametersAtTruth(truth, core::ModelType::kLinear));
  std::vector<Seed> seeds(kSeeds);
  auto work = [&](int first) {
    for (int t = first; t < kSeeds; t += kThreads) {
      sim::ErrorModel errors;
      errors.seed = kSeedBase + static_cast<std::uint64_t>(t);
      errors.probe_noise_mm = kProbeNoise;
      Dataset data;
      if (!sim::Simulate(truth, LargePlan(), errors, &data).ok()) continue;
      seeds[t].plain = Run(data, false, truth_values);
      seeds[t].weighted = Run(data, true, truth_values);
    }
  };
  std::vector<std::thread> threads;
  for (int k = 0; k < kThreads; ++k) threads.emplace_back(work, k);
  for (std::thread& thread : threads) thread.join();
  return seeds;
}

struct Stats {
  Values mean_error = Values::Zero();
  Values rmse = Values::Zero();
  Values scatter = Values::Zero();  // sample sd of the estimates
  Values mean_sd = Values::Zero();
  double mean_bias_sd = 0.0;
};

Stats Summarise(const std::vector<Seed>& seeds, bool weighted) {
  Stats s;
  for (const Seed& seed : seeds) {
    const Fit& f = weighted ? seed.weighted : seed.plain;
    s.mean_error += f.error / kSeeds;
    s.rmse += f.error.cwiseAbs2() / kSeeds;
    s.mean_sd += f.sd / kSeeds;
    s.mean_bias_sd += f.bias_sd / kSeeds;
  }
  for (const Seed& seed : seeds) {
    const Fit& f = weighted ? seed.weighted : seed.plain;
    s.scatter += (f.error - s.mean_error).cwiseAbs2() / (kSeeds - 1);
  }
  s.rmse = s.rmse.cwiseSqrt();
  s.scatter = s.scatter.cwiseSqrt();
  return s;
}

TEST(ErrorsInVariablesTest, PlainBiasAsPredictedAndWeightedFitAtTheBound) {
  const std::vector<Seed> seeds = RunSeeds();
  for (const Seed& seed : seeds) {
    ASSERT_TRUE(seed.plain.ok) << seed.plain.message;
    ASSERT_TRUE(seed.weighted.ok) << seed.weighted.message;
  }
  const Stats plain = Summarise(seeds, false);
  const Stats weighted = Summarise(seeds, true);

  // The bound of the weighted problem at the truth, for the noise as given.
  const sim::Truth truth = LinearTruth();
  sim::ErrorModel errors;
  Dataset nominal;
  ASSERT_TRUE(sim::Simulate(truth, LargePlan(), errors, &nominal).ok());
  CalibrationUncertainty bound;
  const Status status = CramerRaoBound(
      nominal, Options(true),
      sim::ParametersAtTruth(truth, core::ModelType::kLinear), 1.0, &bound);
  ASSERT_TRUE(status.ok()) << status.message();
  const Values crlb = Sds(bound);

  std::printf("%d points, %d seeds, probe noise %.3g um\n",
              static_cast<int>(nominal.size()), kSeeds, kProbeNoise * 1e3);
  std::printf("%-10s %12s %12s %12s %12s %12s\n", "quantity", "plain bias/sd",
              "wtd bias/sd", "wtd rmse/crlb", "wtd sd/scat", "plain rmse/crlb");
  double largest_plain_bias = 0.0;
  double pooled = 0.0;
  const double se = 1.0 / std::sqrt(static_cast<double>(kSeeds));
  for (int q = 0; q < kNumQuantities; ++q) {
    const double plain_bias = plain.mean_error(q) / plain.mean_sd(q);
    const double weighted_bias = weighted.mean_error(q) / weighted.mean_sd(q);
    const double efficiency = weighted.rmse(q) / crlb(q);
    const double sd_ratio = weighted.mean_sd(q) / weighted.scatter(q);
    std::printf("%-10s %12.3f %12.3f %12.3f %12.3f %12.3f\n", kNames[q],
                plain_bias, weighted_bias, efficiency, sd_ratio,
                plain.rmse(q) / crlb(q));
    std::printf("%-10s weighted sd/crlb %.3f, scatter/crlb %.3f; plain "
                "scatter/crlb %.3f\n",
                "", weighted.mean_sd(q) / crlb(q),
                weighted.scatter(q) / crlb(q), plain.scatter(q) / crlb(q));
    if (q < kNumFrameQuantities) {
      largest_plain_bias = std::max(largest_plain_bias, std::abs(plain_bias));
    }
    pooled += efficiency * efficiency / kNumQuantities;
    EXPECT_LT(std::abs(weighted_bias), kBiasSeMultiple * se) << kNames[q];
    EXPECT_NEAR(sd_ratio, 1.0, kReportedSdRelTol) << kNames[q];
  }
  std::printf("plain: largest bias %.3f sd, predicted %.3f sd; weighted: "
              "pooled rmse/crlb %.3f\n",
              largest_plain_bias, plain.mean_bias_sd, std::sqrt(pooled));
  EXPECT_NEAR(largest_plain_bias, plain.mean_bias_sd,
              kBiasSeMultiple * se + kBiasRelTol * plain.mean_bias_sd);
  EXPECT_LE(std::sqrt(pooled), kEfficiencyLimit);
  EXPECT_EQ(weighted.mean_bias_sd, 0.0);
}

}  // namespace
}  // namespace probecal
