// The standard deviations a calibration reports under a robust loss and with
// outliers excluded, against the scatter of the estimates over seeds: data
// with 1% or 5% of the points off the sphere by 20 or 100 um (either sign,
// along the normal) on Gaussian noise, and clean data, with Huber and Cauchy
// at their scale from the data (a first plain fit's 1.4826 MAD) and with
// OutlierOptions::exclude (least squares on the inliers).
//
// The reported sd is the M-estimator sandwich (src/calibration/covariance.h).
//
// Tolerance: the mean reported sd of each quantity within 0.8-1.25 of the
// sample sd of its estimates over kSeeds seeds. The sample sd of n Gaussian
// estimates has a relative sd of 1 / sqrt(2 (n - 1)): 5.0% at 200 seeds, so
// the band is -4.5 / +4.4 sampling sds about 1 (a two-sided 7e-6 chance per
// quantity, 1.3e-3 over the 13 quantities of the 14 cases, were the ratio
// exactly 1); the mean of 200 reported sds varies by well under 1%, and the
// sandwich's own small-sample bias (a few % high) uses part of the upper
// side.
//
// Run time: 640 points a calibration, 2-3 solves with a loss (scale from the
// data, exclusion), on two threads; every seed's data are the same for all
// cases of one contamination (common random numbers).
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <numeric>
#include <string>
#include <thread>
#include <vector>

#include "probecal/calibration/calibration.h"
#include "probecal/simulation/simulate.h"
#include "support/frame_quantities.h"

namespace probecal {
namespace {

constexpr int kSeeds = 200;
constexpr int kThreads = 2;
constexpr double kMinRatio = 0.8;
constexpr double kMaxRatio = 1.25;
constexpr double kNoise = 1e-3;       // per machine axis, mm
constexpr double kCleanNoise = 2e-3;  // clean data: another noise level

constexpr int kNumQuantities = test::kNumFrameQuantities;
using Values = test::FrameValues;
using test::Estimates;
using test::StandardDeviations;

// 640 points: the three great circles and latitude circles at 30 and 60
// degrees, 64 points each, at depths 0.05 and 0.3 mm, friction 0.2.
sim::ScanPlan Plan() {
  sim::ScanPlan plan = sim::ObservablePlan();
  plan.points_per_circle = 64;
  return plan;
}

struct Contamination {
  const char* name;
  double fraction;  // of the points
  double size;      // mm, along the outward normal, either sign
  double noise;     // mm per machine axis
};

// Seed `seed`'s scan with round(fraction N) points, chosen at random, moved
// by +-size along their normal.
Dataset Contaminated(const Contamination& c, std::uint64_t seed) {
  const sim::Truth truth = sim::PaperTruth();
  sim::ErrorModel errors;
  errors.seed = seed;
  errors.scale_noise_mm = c.noise;
  Dataset data;
  EXPECT_TRUE(sim::Simulate(truth, Plan(), errors, &data).ok());
  const std::size_t n = data.size();
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), std::size_t{0});
  sim::Random random(seed ^ 0x5bd1e995u);
  for (std::size_t i = n; i > 1; --i) {  // Fisher-Yates
    std::swap(order[i - 1], order[random.Bits() % i]);
  }
  const auto bad = static_cast<std::size_t>(std::lround(c.fraction * n));
  for (std::size_t j = 0; j < bad; ++j) {
    const std::size_t i = order[j];
    const Eigen::Vector3d normal =
        (data.scale_in_machine[i] - truth.sphere_center).normalized();
    const double sign = random.Uniform() < 0.5 ? -1.0 : 1.0;
    data.scale_in_machine[i] += sign * c.size * normal;
  }
  return data;
}

struct Case {
  const char* name;
  LossType loss;
  bool exclude;
};

struct Ratios {
  Values ratio = Values::Zero();  // mean reported sd / scatter
  int failures = 0;
  std::string first_failure;
};

Ratios Measure(const Contamination& c, const Case& k) {
  std::vector<Values> estimate(kSeeds), sd(kSeeds);
  std::vector<std::string> failure(kSeeds);
  auto work = [&](int first) {
    for (int t = first; t < kSeeds; t += kThreads) {
      const Dataset data =
          Contaminated(c, 1000 + static_cast<std::uint64_t>(t));
      CalibrationOptions options;
      options.model = core::ModelType::kLinear;
      options.sphere_radius = sim::PaperTruth().sphere_radius;
      options.loss = k.loss;
      options.outliers.exclude = k.exclude;
      CalibrationResult result;
      const Status status = Calibrate(data, options, &result);
      if (!status.ok()) {
        failure[t] = status.message();
        continue;
      }
      estimate[t] = Estimates(result.parameters);
      sd[t] = StandardDeviations(result.uncertainty);
    }
  };
  std::vector<std::thread> threads;
  for (int k = 0; k < kThreads; ++k) threads.emplace_back(work, k);
  for (std::thread& thread : threads) thread.join();

  Ratios out;
  Values mean = Values::Zero(), mean_sd = Values::Zero();
  int used = 0;
  for (int t = 0; t < kSeeds; ++t) {
    if (!failure[t].empty()) {
      if (out.failures++ == 0) out.first_failure = failure[t];
      continue;
    }
    mean += estimate[t];
    mean_sd += sd[t];
    ++used;
  }
  if (used < 2) return out;
  mean /= used;
  mean_sd /= used;
  Values scatter = Values::Zero();
  for (int t = 0; t < kSeeds; ++t) {
    if (failure[t].empty()) {
      scatter += (estimate[t] - mean).cwiseAbs2();
    }
  }
  scatter = (scatter / (used - 1)).cwiseSqrt();
  out.ratio = mean_sd.cwiseQuotient(scatter);
  return out;
}

void ExpectReportedSdsMatchTheScatter(const Contamination& c,
                                      const std::vector<Case>& cases) {
  for (const Case& k : cases) {
    const Ratios r = Measure(c, k);
    std::printf("%-14s %-16s sd/scatter %.3f - %.3f (tip %.3f, A00 %.3f)\n",
                c.name, k.name, r.ratio.minCoeff(), r.ratio.maxCoeff(),
                r.ratio(9), r.ratio(0));
    EXPECT_EQ(r.failures, 0) << c.name << " " << k.name << ": "
                             << r.first_failure;
    for (int q = 0; q < kNumQuantities; ++q) {
      EXPECT_GE(r.ratio(q), kMinRatio) << c.name << " " << k.name << " " << q;
      EXPECT_LE(r.ratio(q), kMaxRatio) << c.name << " " << k.name << " " << q;
    }
  }
}

const std::vector<Case>& RobustCases() {
  static const std::vector<Case> cases = {
      {"huber", LossType::kHuber, false},
      {"cauchy", LossType::kCauchy, false},
      {"exclude", LossType::kNone, true},
  };
  return cases;
}

TEST(RobustSdsAgainstTheScatter, OnePercentAt20Um) {
  ExpectReportedSdsMatchTheScatter({"1% at 20 um", 0.01, 0.020, kNoise},
                                   RobustCases());
}

TEST(RobustSdsAgainstTheScatter, OnePercentAt100Um) {
  ExpectReportedSdsMatchTheScatter({"1% at 100 um", 0.01, 0.100, kNoise},
                                   RobustCases());
}

TEST(RobustSdsAgainstTheScatter, FivePercentAt20Um) {
  ExpectReportedSdsMatchTheScatter({"5% at 20 um", 0.05, 0.020, kNoise},
                                   RobustCases());
}

TEST(RobustSdsAgainstTheScatter, FivePercentAt100UmHuberWithExclusion) {
  ExpectReportedSdsMatchTheScatter(
      {"5% at 100 um", 0.05, 0.100, kNoise},
      {{"huber", LossType::kHuber, false},
       {"huber+exclude", LossType::kHuber, true}});
}

TEST(RobustSdsAgainstTheScatter, CleanData) {
  ExpectReportedSdsMatchTheScatter({"clean", 0.0, 0.0, kCleanNoise},
                                   RobustCases());
}

}  // namespace
}  // namespace probecal
