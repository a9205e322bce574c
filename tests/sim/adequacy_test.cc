// The model-adequacy checks (calibration/adequacy.h, docs/adequacy.md) on
// simulated scans: how often they fail on data that fit the model (the
// false-alarm rate, against the family-wise alpha = 1e-3 the threshold
// targets) and whether they flag probes the model does not describe: an
// articulating head that rotates the probe frame between orientations, a
// non-linear probe, noise larger than stated.
//
// Statistics. The false-alarm rate is measured over kSeedsPerPlan seeds of
// each of five plans (several depths, orientations with offsets, latitude
// circles only, a dense scan; noise given and not): the test allows 1%, 10
// of the 1000 trials; at the targeted rate alpha = 0.1% (Poisson mean 1)
// more than 10 fail with a chance of 1e-8, and a true rate of 2% would pass
// with a chance of 1%. The per-check p-values below 0.05 and 0.01 are
// printed: uniform p-values give 5% and 1%, fewer say the check is
// conservative. Detection: the cases the checks were built for (5 deg head
// rotation, 0.5% non-linearity at 0.5 mm, noise twice the stated) are
// flagged in each of 10 seeds; they are 12, 2 and 1.5 times the detection
// limits, which are measured over 20 seeds and printed (docs/adequacy.md
// quotes them); the test asserts only that the limits lie below those
// cases.
//
// Trials run on two std::threads, trial t seeded by its index, so the
// results do not depend on the scheduling.
#include "probecal/calibration/adequacy.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <map>
#include <string>
#include <thread>
#include <vector>

#include "probecal/calibration/calibration.h"
#include "probecal/simulation/simulate.h"

namespace probecal {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr int kThreads = 2;
constexpr int kSeedsPerPlan = 200;
constexpr double kMaxFalseAlarmRate = 0.01;
// The noise of the detection cases: 0.3 um per axis on the scales.
constexpr double kScaleNoise = 3e-4;
// The cases the checks were built for.
constexpr double kHeadRotationDeg = 5.0;
constexpr double kNonLinearity = 0.005;  // relative, at kNonLinearDepth
constexpr double kNonLinearDepth = 0.5;  // mm
constexpr double kNoiseFactor = 2.0;     // real noise / stated

// A scan and its noise; `stated`: the noise is given to the calibration.
struct Plan {
  std::string name;
  sim::Truth truth = sim::PaperTruth();
  sim::ScanPlan plan = sim::ObservablePlan();
  double scale_noise = kScaleNoise;
  double probe_noise = 0.0;
  bool stated = false;
};

// What the simulated probe does that the model does not describe.
struct Distortion {
  // Orientations 1 and 2 rotate the probe frame by this, degrees.
  double head_rotation_deg = 0.0;
  // The reading is p (1 + b |p|), b |p| = this at kNonLinearDepth.
  double non_linearity = 0.0;
  // The real noise is this many times the stated.
  double noise_factor = 1.0;
  // Smooth form error of the sphere (ErrorModel lobing), mm.
  double lobing = 0.0;
};

sim::Truth ThreeOrientations() {
  sim::Truth truth = sim::PaperTruth();
  truth.sphere_center = Eigen::Vector3d(250, -120, -380);
  truth.offset_in_machine = {Eigen::Vector3d::Zero(),
                             Eigen::Vector3d(10, -5, 30),
                             Eigen::Vector3d(-20, 15, 40)};
  return truth;
}

sim::ScanPlan ThreeDepths() {
  sim::ScanPlan plan = sim::ObservablePlan();
  plan.depths_mm = {0.1, 0.3, 0.5};
  return plan;
}

// Simulates `plan` distorted by `d` with seed `seed`: each orientation from
// its own (rotated) frame, in the simulator's point order.
bool SimulateCase(const Plan& plan, const Distortion& d, std::uint64_t seed,
                  Dataset* data) {
  sim::ErrorModel errors;
  errors.seed = seed;
  errors.scale_noise_mm = plan.scale_noise * d.noise_factor;
  errors.probe_noise_mm = plan.probe_noise * d.noise_factor;
  errors.lobing_amplitude_mm = d.lobing;
  const Eigen::Vector3d axes[] = {Eigen::Vector3d::UnitZ(),
                                  Eigen::Vector3d(1, 1, 1).normalized(),
                                  Eigen::Vector3d(1, -1, 0.5).normalized()};
  data->Clear();
  for (int k = 0; k < plan.truth.NumOrientations(); ++k) {
    sim::Truth truth = plan.truth;
    if (k > 0) {
      const double angle = d.head_rotation_deg * kPi / 180.0;
      truth.machine_from_probe =
          Eigen::AngleAxisd(angle, axes[k % 3]).toRotationMatrix() *
          truth.machine_from_probe;
    }
    Dataset all;
    if (!sim::Simulate(truth, plan.plan, errors, &all).ok()) return false;
    for (std::size_t i = 0; i < all.size(); ++i) {
      if (all.orientation[i] == k) data->AddPointOf(all, i);
    }
  }
  const double b = d.non_linearity / kNonLinearDepth;
  for (Eigen::Vector3d& p : data->deflection_in_probe) {
    p *= 1.0 + b * p.norm();
  }
  return true;
}

struct Outcome {
  bool ok = false;
  bool adequate = true;
  std::vector<std::string> failed;  // the checks that failed
  std::string details;
  std::map<std::string, double> p_values;  // of every check run
};

Outcome Calibrated(const Plan& plan, const Distortion& d,
                   std::uint64_t seed) {
  Outcome out;
  Dataset data;
  if (!SimulateCase(plan, d, seed, &data)) return out;
  CalibrationOptions options;
  options.model = core::ModelType::kLinear;
  options.sphere_radius = plan.truth.sphere_radius;
  if (plan.stated) {
    options.noise.scale = plan.scale_noise;
    if (plan.probe_noise > 0.0) options.noise.probe = plan.probe_noise;
  }
  CalibrationResult result;
  if (!Calibrate(data, options, &result).ok()) return out;
  out.ok = true;
  out.adequate = result.adequacy.adequate;
  for (const AdequacyCheck& check : result.adequacy.checks) {
    out.p_values[check.check] = check.p_value;
  }
  for (const AdequacyCheck& check : result.adequacy.inadequacies) {
    out.failed.push_back(check.check);
    out.details += check.detail + "\n";
  }
  return out;
}

// `count` trials of the plan, trial t seeded by seed_base + t.
std::vector<Outcome> RunTrials(const Plan& plan, const Distortion& d,
                               int count, std::uint64_t seed_base) {
  std::vector<Outcome> outcomes(count);
  auto work = [&](int first) {
    for (int t = first; t < count; t += kThreads) {
      outcomes[t] =
          Calibrated(plan, d, seed_base + static_cast<std::uint64_t>(t));
    }
  };
  std::vector<std::thread> threads;
  for (int k = 0; k < kThreads; ++k) threads.emplace_back(work, k);
  for (std::thread& thread : threads) thread.join();
  return outcomes;
}

// The fraction of the trials flagged; every trial must calibrate.
double FlaggedFraction(const std::vector<Outcome>& outcomes,
                       std::map<std::string, int>* by_check = nullptr) {
  int flagged = 0;
  for (const Outcome& o : outcomes) {
    EXPECT_TRUE(o.ok);
    if (!o.adequate) ++flagged;
    if (by_check != nullptr) {
      for (const std::string& check : o.failed) ++(*by_check)[check];
    }
  }
  return static_cast<double>(flagged) / static_cast<double>(outcomes.size());
}

std::vector<Plan> NullPlans() {
  std::vector<Plan> plans(5);
  plans[0].name = "two depths, noise not given";
  plans[0].probe_noise = 1e-4;
  plans[1].name = "three depths, noise given";
  plans[1].plan = ThreeDepths();
  plans[1].probe_noise = 1e-4;
  plans[1].stated = true;
  plans[2].name = "three orientations with offsets, noise given";
  plans[2].truth = ThreeOrientations();
  plans[2].plan.points_per_circle = 24;
  plans[2].stated = true;
  plans[3].name = "latitude circles, probe noise, not given";
  plans[3].plan.great_circles = false;
  plans[3].plan.latitude_elevations_deg = {-30.0, 0.0, 30.0, 60.0};
  plans[3].scale_noise = 1e-4;
  plans[3].probe_noise = 3e-4;
  plans[4].name = "three depths, 128 points a circle, probe noise, given";
  plans[4].plan = ThreeDepths();
  plans[4].plan.points_per_circle = 128;
  plans[4].probe_noise = 3e-4;
  plans[4].stated = true;
  return plans;
}

TEST(AdequacySimTest, FalseAlarmRateOnDataThatFitTheModel) {
  int trials = 0;
  int flagged = 0;
  std::map<std::string, int> by_check;
  // Per check: trials run, p below 0.05 and below 0.01 (uniform p-values
  // give 5% and 1%; fewer: the check is conservative).
  std::map<std::string, std::array<int, 3>> p_counts;
  for (const Plan& plan : NullPlans()) {
    const std::vector<Outcome> outcomes =
        RunTrials(plan, Distortion(), kSeedsPerPlan, 1000);
    const double rate = FlaggedFraction(outcomes, &by_check);
    std::printf("false alarms, %s: %.1f%% of %d seeds\n", plan.name.c_str(),
                100.0 * rate, kSeedsPerPlan);
    for (const Outcome& o : outcomes) {
      if (!o.adequate) std::printf("  %s", o.details.c_str());
      for (const auto& [check, p] : o.p_values) {
        std::array<int, 3>& c = p_counts[check];
        ++c[0];
        c[1] += p < 0.05 ? 1 : 0;
        c[2] += p < 0.01 ? 1 : 0;
      }
    }
    trials += kSeedsPerPlan;
    flagged += static_cast<int>(std::lround(rate * kSeedsPerPlan));
  }
  const double rate = static_cast<double>(flagged) / trials;
  std::printf("false alarms overall: %d of %d trials (%.2f%%)\n", flagged,
              trials, 100.0 * rate);
  for (const auto& [check, c] : p_counts) {
    std::printf("  %s: run %d times, p < 0.05 in %.1f%%, p < 0.01 in %.1f%%, "
                "failed %d times\n",
                check.c_str(), c[0], 100.0 * c[1] / c[0], 100.0 * c[2] / c[0],
                by_check[check]);
  }
  EXPECT_GE(trials, 200);
  EXPECT_LE(rate, kMaxFalseAlarmRate);
}

TEST(AdequacySimTest, AGoodSpheresFormErrorIsNotFlagged) {
  // 0.1 um lobing of order 3 (a good reference sphere's form error) under
  // 0.3 um noise, 128 points a circle: below the effect floors.
  Plan plan;
  plan.plan = ThreeDepths();
  plan.plan.points_per_circle = 128;
  plan.stated = true;
  Distortion d;
  d.lobing = 1e-4;
  const double rate = FlaggedFraction(RunTrials(plan, d, 40, 1));
  std::printf("0.1 um lobing flagged in %.1f%% of 40 seeds\n", 100.0 * rate);
  EXPECT_LE(rate, 0.05);
}

Plan HeadPlan() {
  Plan plan;
  plan.name = "three orientations";
  plan.truth = ThreeOrientations();
  plan.stated = true;
  return plan;
}

Plan NonLinearPlan() {
  Plan plan;
  plan.name = "depths 0.1, 0.3, 0.5 mm";
  plan.plan = ThreeDepths();
  plan.stated = true;
  return plan;
}

bool Failed(const Outcome& o, const std::string& check) {
  for (const std::string& c : o.failed) {
    if (c == check) return true;
  }
  return false;
}

// Every one of 10 seeds of `plan` distorted by `d` fails one of `checks`;
// prints the first seed's failed checks.
void ExpectFlagged(const Plan& plan, const Distortion& d,
                   const std::vector<std::string>& checks) {
  for (const Outcome& o : RunTrials(plan, d, 10, 1)) {
    ASSERT_TRUE(o.ok);
    EXPECT_FALSE(o.adequate);
    bool named = false;
    for (const std::string& check : checks) named |= Failed(o, check);
    EXPECT_TRUE(named) << o.details;
  }
  std::printf("%s", Calibrated(plan, d, 1).details.c_str());
}

TEST(AdequacySimTest, FlagsAHeadThatRotatesTheProbeFrame) {
  Distortion d;
  d.head_rotation_deg = kHeadRotationDeg;
  ExpectFlagged(HeadPlan(), d, {"orientation_means", "serial_correlation"});
}

TEST(AdequacySimTest, FlagsANonLinearProbe) {
  Distortion d;
  d.non_linearity = kNonLinearity;
  ExpectFlagged(NonLinearPlan(), d, {"depth_means"});
}

TEST(AdequacySimTest, FlagsNoiseLargerThanStated) {
  Distortion d;
  d.noise_factor = kNoiseFactor;
  ExpectFlagged(NonLinearPlan(), d, {"noise"});
}

// The smallest effect flagged in at least 90% of the seeds, at 0.3 um scale
// noise with the plans above; printed for docs/adequacy.md.
template <typename Set>
double DetectionLimit(const Plan& plan, const std::vector<double>& effects,
                      Set set, const char* what) {
  constexpr int kSeeds = 20;
  double limit = -1.0;
  for (auto it = effects.rbegin(); it != effects.rend(); ++it) {
    Distortion d;
    set(*it, &d);
    const double rate = FlaggedFraction(RunTrials(plan, d, kSeeds, 5000));
    std::printf("%s %g: flagged in %.0f%% of %d seeds\n", what, *it,
                100.0 * rate, kSeeds);
    if (rate < 0.9) break;
    limit = *it;
  }
  return limit;
}

TEST(AdequacySimTest, MeasuresTheDetectionLimits) {
  const double rotation = DetectionLimit(
      HeadPlan(), {0.2, 0.3, 0.4, 0.5, 1.0, 2.0, 5.0},
      [](double v, Distortion* d) { d->head_rotation_deg = v; },
      "head rotation, deg,");
  const double non_linearity = DetectionLimit(
      NonLinearPlan(), {0.001, 0.0015, 0.002, 0.0025, 0.003, 0.005},
      [](double v, Distortion* d) { d->non_linearity = v; },
      "non-linearity at 0.5 mm,");
  const double noise = DetectionLimit(
      NonLinearPlan(), {1.2, 1.25, 1.3, 1.4, 1.5, 2.0},
      [](double v, Distortion* d) { d->noise_factor = v; },
      "noise / stated,");
  std::printf(
      "detection limits (90%% of seeds): head rotation %g deg, "
      "non-linearity %g at 0.5 mm, noise %g x stated\n",
      rotation, non_linearity, noise);
  EXPECT_GT(rotation, 0.0);
  EXPECT_LT(rotation, kHeadRotationDeg);
  EXPECT_GT(non_linearity, 0.0);
  EXPECT_LT(non_linearity, kNonLinearity);
  EXPECT_GT(noise, 0.0);
  EXPECT_LT(noise, kNoiseFactor);
}

}  // namespace
}  // namespace probecal
