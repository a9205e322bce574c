// The drivers around the fit (calibration/robust_fit.h): the loss scale from
// a plain fit's MAD, the scale as given, the refit without the outliers
// (estimates of the inliers alone, every point's residual, the outliers and
// the count recorded), with one solve and with the progressive driver, and
// exclusion that would leave too few points.
#include "calibration/robust_fit.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

#include "calibration/calibrate_once.h"
#include "probecal/calibration/evaluate.h"
#include "probecal/simulation/simulate.h"
#include "support/sim_support.h"

namespace probecal::internal {
namespace {

constexpr double kNoise = 1e-3;  // per machine axis, mm
constexpr double kOutlier = 0.03;  // mm, along the normal

// A linear-model scan with 1 um noise and every 50th point 30 um off the
// sphere (alternating sign); `bad` receives their indices.
Dataset Contaminated(std::vector<std::size_t>* bad) {
  const sim::Truth truth = sim::PaperTruth();
  sim::ErrorModel errors;
  errors.seed = 11;
  errors.scale_noise_mm = kNoise;
  Dataset data =
      test::SimulateOrDie(truth, test::ObservablePlanWithStem(36), errors);
  bad->clear();
  for (std::size_t i = 7; i < data.size(); i += 50) {
    const Eigen::Vector3d normal =
        (data.scale_in_machine[i] - truth.sphere_center).normalized();
    data.scale_in_machine[i] += (bad->size() % 2 == 0 ? 1.0 : -1.0) *
                                kOutlier * normal;
    bad->push_back(i);
  }
  return data;
}

// 0..n-1 less `bad` (sorted).
std::vector<std::size_t> Inliers(std::size_t n,
                                 const std::vector<std::size_t>& bad) {
  std::vector<std::size_t> inliers;
  for (std::size_t i = 0; i < n; ++i) {
    if (!std::binary_search(bad.begin(), bad.end(), i)) inliers.push_back(i);
  }
  return inliers;
}

CalibrationOptions Options(LossType loss) {
  CalibrationOptions options;
  options.model = core::ModelType::kLinear;
  options.sphere_radius = sim::PaperTruth().sphere_radius;
  options.loss = loss;
  return options;
}

TEST(LossScaleFromResiduals, TuningTimesTheRobustSigma) {
  // Residuals -2..2 um in 1 um steps: median 0, MAD 1 um.
  const std::vector<double> e = {-2e-3, -1e-3, 0.0, 1e-3, 2e-3};
  EXPECT_DOUBLE_EQ(LossScaleFromResiduals(LossType::kHuber, e),
                   1.345 * 1.4826e-3);
  EXPECT_DOUBLE_EQ(LossScaleFromResiduals(LossType::kCauchy, e),
                   2.385 * 1.4826e-3);
  // An outlier moves neither the median nor the MAD.
  std::vector<double> with_outlier = e;
  with_outlier.push_back(1.0);
  with_outlier.push_back(-1e-3);
  EXPECT_DOUBLE_EQ(LossScaleFromResiduals(LossType::kHuber, with_outlier),
                   1.345 * 1.4826e-3);
  // Exact data: the floor, not zero.
  EXPECT_EQ(LossScaleFromResiduals(LossType::kHuber, {0.0, 0.0, 0.0}),
            kMinLossScale);
}

TEST(CalibrateRobust, LossScaleFromAPlainFitsResiduals) {
  std::vector<std::size_t> bad;
  const Dataset data = Contaminated(&bad);
  for (LossType loss : {LossType::kHuber, LossType::kCauchy}) {
    CalibrationResult result;
    ASSERT_TRUE(CalibrateRobust(data, Options(loss), &result).ok());
    EXPECT_EQ(result.summary.loss, loss);
    EXPECT_TRUE(result.summary.loss_scale_from_data);
    // The scale is the plain fit's, exactly.
    CalibrationOptions plain = Options(LossType::kNone);
    CalibrationResult first;
    ASSERT_TRUE(CalibrateOnce(data, plain, &first).ok());
    EXPECT_EQ(result.summary.loss_scale,
              LossScaleFromResiduals(loss, first.point_residuals));
    // It follows the inliers' residuals, not the 30 um outliers: 7 of 338
    // points move the MAD by about their share, 7 / 338 of the quantile
    // spacing near the median (~2%); 5% allows twice that. (Least squares
    // spreads part of the outliers over the other residuals, so the plain
    // fit's inlier residuals are wider than the 1 um noise.)
    std::vector<double> inlier_residuals;
    for (std::size_t i : Inliers(data.size(), bad)) {
      inlier_residuals.push_back(first.point_residuals[i]);
    }
    const double tuning = loss == LossType::kHuber ? 1.345 : 2.385;
    const double inlier_scale =
        tuning * ComputeRobustSpread(inlier_residuals).sigma;
    EXPECT_NEAR(result.summary.loss_scale, inlier_scale, 0.05 * inlier_scale);
    // Each outlier lies past three scales (Huber's weight rho' below 1/3,
    // Cauchy's below 1/10).
    EXPECT_LT(result.summary.loss_scale, kOutlier / 3.0);
  }
}

TEST(CalibrateRobust, LossScaleAsGivenAndNoneWithoutALoss) {
  std::vector<std::size_t> bad;
  const Dataset data = Contaminated(&bad);
  CalibrationOptions options = Options(LossType::kCauchy);
  options.loss_scale = 2e-3;
  CalibrationResult result;
  ASSERT_TRUE(CalibrateRobust(data, options, &result).ok());
  EXPECT_EQ(result.summary.loss_scale, 2e-3);
  EXPECT_FALSE(result.summary.loss_scale_from_data);
  // The same as one solve with that scale, to the bit.
  CalibrationResult once;
  ASSERT_TRUE(CalibrateOnce(data, options, &once).ok());
  EXPECT_EQ(result.parameters.frame().machine_from_probe,
            once.parameters.frame().machine_from_probe);
  EXPECT_EQ(result.uncertainty.frame().tip_radius_sd,
            once.uncertainty.frame().tip_radius_sd);

  ASSERT_TRUE(CalibrateRobust(data, Options(LossType::kNone), &result).ok());
  EXPECT_EQ(result.summary.loss, LossType::kNone);
  EXPECT_EQ(result.summary.loss_scale, 0.0);
  EXPECT_FALSE(result.summary.loss_scale_from_data);
  EXPECT_EQ(result.summary.excluded_points, 0u);
}

void ExpectExcluded(const Dataset& data, const std::vector<std::size_t>& bad,
                    CalibrationOptions options) {
  options.outliers.exclude = true;
  CalibrationResult result;
  ASSERT_TRUE(CalibrateRobust(data, options, &result).ok());
  EXPECT_EQ(result.outliers, bad);
  EXPECT_EQ(result.summary.excluded_points, bad.size());
  // The estimates and sds are those of a fit of the inliers alone, to the
  // bit.
  const std::vector<std::size_t> inliers = Inliers(data.size(), bad);
  options.outliers.exclude = false;
  // The same loss scale (from all points' plain fit).
  if (options.loss != LossType::kNone) {
    options.loss_scale = result.summary.loss_scale;
  }
  CalibrationResult alone;
  ASSERT_TRUE(CalibrateRobust(data.Select(inliers), options, &alone).ok());
  EXPECT_EQ(result.parameters.frame().machine_from_probe,
            alone.parameters.frame().machine_from_probe);
  EXPECT_EQ(result.parameters.frame().tip_radius,
            alone.parameters.frame().tip_radius);
  EXPECT_EQ(result.uncertainty.frame().matrix_sd,
            alone.uncertainty.frame().matrix_sd);
  EXPECT_EQ(result.residuals.sigma, alone.residuals.sigma);
  // Every point keeps its residual, under the refit.
  std::vector<double> e;
  ASSERT_TRUE(ComputePointResiduals(data, result.parameters, &e).ok());
  EXPECT_EQ(result.point_residuals, e);
  EXPECT_EQ(result.residuals.count, data.size());
  EXPECT_EQ(result.residuals.rms_inliers, RmsExcluding(e, bad));
  // The outliers show in the rms of all points, not in that of the inliers
  // (1 um noise: the inliers' rms within 10% of it, ~800 points).
  EXPECT_NEAR(result.residuals.rms_inliers, kNoise, 0.1 * kNoise);
  EXPECT_GT(result.residuals.rms, 3.0 * kNoise);
}

TEST(CalibrateRobust, ExcludeRefitsOnTheInliers) {
  std::vector<std::size_t> bad;
  const Dataset data = Contaminated(&bad);
  ExpectExcluded(data, bad, Options(LossType::kNone));
  ExpectExcluded(data, bad, Options(LossType::kHuber));
}

TEST(CalibrateRobust, ExcludeWithTheProgressiveDriver) {
  std::vector<std::size_t> bad;
  const Dataset data = Contaminated(&bad);
  CalibrationOptions options = Options(LossType::kNone);
  options.progressive = ProgressiveOrder::kSpread;
  ExpectExcluded(data, bad, options);
  options.outliers.exclude = true;
  CalibrationResult result;
  ASSERT_TRUE(CalibrateRobust(data, options, &result).ok());
  EXPECT_EQ(result.summary.progressive, ProgressiveOrder::kSpread);
  EXPECT_FALSE(result.summary.stages.empty());
}

TEST(CalibrateRobust, NothingFlaggedNothingRefit) {
  const Dataset data = test::SimulateOrDie(
      sim::PaperTruth(), test::ObservablePlanWithStem(36), [] {
        sim::ErrorModel errors;
        errors.seed = 3;
        errors.scale_noise_mm = kNoise;
        return errors;
      }());
  CalibrationOptions options = Options(LossType::kNone);
  options.outliers.exclude = true;
  CalibrationResult result, once;
  ASSERT_TRUE(CalibrateRobust(data, options, &result).ok());
  ASSERT_TRUE(CalibrateOnce(data, options, &once).ok());
  ASSERT_TRUE(result.outliers.empty());
  EXPECT_EQ(result.summary.excluded_points, 0u);
  EXPECT_EQ(result.parameters.frame().machine_from_probe,
            once.parameters.frame().machine_from_probe);
  EXPECT_EQ(result.residuals.rms_inliers, result.residuals.rms);
}

TEST(CalibrateRobust, ExclusionThatLeavesTooFewPointsIsRefused) {
  // Orientation 1 has 5 points, 2 of them 30 um off: 3 would be left.
  const sim::Truth truth = test::TwoOrientationTruth();
  sim::ErrorModel errors;
  errors.seed = 5;
  errors.scale_noise_mm = kNoise;
  const Dataset full =
      test::SimulateOrDie(truth, test::ObservablePlanWithStem(36), errors);
  // Orientation 1 keeps 5 points spread over its circles.
  std::vector<std::size_t> second;
  for (std::size_t i = 0; i < full.size(); ++i) {
    if (full.orientation[i] == 1) second.push_back(i);
  }
  std::vector<std::size_t> keep;
  for (std::size_t i = 0; i < full.size(); ++i) {
    if (full.orientation[i] == 0) keep.push_back(i);
  }
  for (int j = 0; j < 5; ++j) keep.push_back(second[j * second.size() / 5]);
  Dataset data = full.Select(keep);
  int moved = 0;
  for (std::size_t i = 0; i < data.size() && moved < 2; ++i) {
    if (data.orientation[i] != 1) continue;
    const Eigen::Vector3d normal =
        (data.scale_in_machine[i] + truth.offset_in_machine[1] -
         truth.sphere_center)
            .normalized();
    data.scale_in_machine[i] += 0.05 * normal;
    ++moved;
  }
  CalibrationOptions options = Options(LossType::kNone);
  options.sphere_radius = truth.sphere_radius;
  options.outliers.exclude = true;
  CalibrationResult result;
  const Status status = CalibrateRobust(data, options, &result);
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(status.message().find("excluding the"), std::string::npos)
      << status.message();
  EXPECT_NE(status.message().find("orientation 1"), std::string::npos)
      << status.message();
}

}  // namespace
}  // namespace probecal::internal
