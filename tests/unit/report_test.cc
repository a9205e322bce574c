// The text report (probecal/calibration/report.h) of results filled by hand:
// the loud blocks, the residual breakdowns, the loss and noise as used.
#include "probecal/calibration/report.h"

#include <gtest/gtest.h>

#include <string>

#include "support/calibration_example.h"

namespace probecal {
namespace {

using test::AddAdequacyExample;
using test::Example;

bool Has(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

CalibrationResult Determined() {
  CalibrationResult r = Example(core::ModelType::kLinear, 2);
  r.uncertainty.determined = true;
  r.uncertainty.undetermined.clear();
  r.summary.loss = LossType::kNone;
  return r;
}

TEST(CalibrationReportTest, PlainResultHasNoNewBlocks) {
  CalibrationResult r = Determined();
  r.outliers.clear();
  const std::string text = FormatCalibrationReport(r);
  EXPECT_FALSE(Has(text, "!!")) << text;
  EXPECT_FALSE(Has(text, "model fit")) << text;
  EXPECT_FALSE(Has(text, "mean residual")) << text;
  EXPECT_FALSE(Has(text, "rms without outliers")) << text;
  EXPECT_FALSE(Has(text, "loss ")) << text;
  EXPECT_TRUE(Has(text,
                  "residuals      1234 points  rms 0.1473 um  max |e| "))
      << text;
  EXPECT_TRUE(Has(text, "outliers       0\n")) << text;
  EXPECT_TRUE(Has(text, "determined     yes\n")) << text;
}

TEST(CalibrationReportTest, ModelThatDoesNotFitIsLoudWithEachDetail) {
  CalibrationResult r = Determined();
  AddAdequacyExample(&r);
  const std::string text = FormatCalibrationReport(r);
  EXPECT_EQ(text.rfind("!! WARNING: the model does not fit these data: 1 of 2 "
                       "checks failed (p below 0.0005, docs/adequacy.md).\n",
                       0),
            0u)
      << text;
  EXPECT_TRUE(Has(text,
                  "!!   depth_means        p 1e-200  mean residual per depth "
                  "band differs from 0 by 33 se: the probe is non-linear; use "
                  "a non-linear model or one depth\n"))
      << text;
  // The passed check is counted, not listed.
  EXPECT_FALSE(Has(text, "!!   orientation_means")) << text;
  EXPECT_TRUE(Has(text, "model fit      NO: 1 of 2 checks failed (p below "
                        "0.0005)\n"))
      << text;
}

TEST(CalibrationReportTest, BreakdownsLossNoiseAndBias) {
  CalibrationResult r = Determined();
  AddAdequacyExample(&r);
  const std::string text = FormatCalibrationReport(r);
  EXPECT_TRUE(Has(text, "               rms without outliers 0.1250 um\n"))
      << text;
  EXPECT_TRUE(Has(text, "  orientation 0          mean  +0.0033 um  se "
                        "0.0060 um  rms 0.1400 um  600 points\n"))
      << text;
  EXPECT_TRUE(Has(text, "  orientation 1          mean  -0.0200 um")) << text;
  EXPECT_TRUE(Has(text, "  |p| 0.295-0.305 mm     mean  +0.2700 um  se "
                        "0.0080 um  rms 0.3100 um  434 points\n"))
      << text;
  EXPECT_TRUE(Has(text, "excluded       2 points left out of the fit\n"))
      << text;
  EXPECT_TRUE(Has(text, "loss           huber, scale 0.3700 um (from the "
                        "data: 1.345 robust sigmas)\n"))
      << text;
  EXPECT_TRUE(Has(text, "noise          scale 0.2000 um, probe 0.0000 um"))
      << text;
  EXPECT_TRUE(Has(text, "!! probe-reading noise may bias the matrix by up to "
                        "2.2 sd at this many points: give --probe-noise and "
                        "--scale-noise\n"))
      << text;
}

TEST(CalibrationReportTest, NoiseNotGivenAndUnderflowedPValueAreSaidInWords) {
  CalibrationResult r = Determined();
  AddAdequacyExample(&r);
  r.summary.noise.probe.reset();
  r.adequacy.inadequacies[0].p_value = 0.0;
  const std::string text = FormatCalibrationReport(r);
  EXPECT_TRUE(Has(text, "noise          scale 0.2000 um, probe not given "
                        "(1 sigma per axis): residuals weighted"))
      << text;
  EXPECT_TRUE(Has(text, "!!   depth_means        p < 1e-307  mean residual"))
      << text;
  EXPECT_FALSE(Has(text, " p 0 ")) << text;
}

TEST(CalibrationReportTest, NoiseWeightedCostIsHalfAChiSquareNotMm2) {
  CalibrationResult r = Determined();
  r.summary.noise_weighted = true;
  EXPECT_NE(r.summary.BriefReport().find("(half chi-square)"),
            std::string::npos)
      << r.summary.BriefReport();
  EXPECT_EQ(r.summary.BriefReport().find("mm^2"), std::string::npos);
  r.summary.noise_weighted = false;
  EXPECT_NE(r.summary.BriefReport().find("mm^2"), std::string::npos);
}

TEST(CalibrationReportTest, OneOrientationHasNoOrientationBreakdown) {
  CalibrationResult r = Determined();
  AddAdequacyExample(&r);
  r.adequacy.by_orientation.resize(1);
  const std::string text = FormatCalibrationReport(r);
  EXPECT_FALSE(Has(text, "orientation 0")) << text;
  EXPECT_TRUE(Has(text, "|p| 0.095-0.105 mm")) << text;
}

TEST(CalibrationReportTest, GivenLossScaleAndNoBias) {
  CalibrationResult r = Determined();
  r.summary.loss = LossType::kCauchy;
  r.summary.loss_scale = 1e-3;
  r.probe_noise_bias_sd = 0.9;
  const std::string text = FormatCalibrationReport(r);
  EXPECT_TRUE(Has(text, "loss           cauchy, scale 1.0000 um (given)\n"))
      << text;
  EXPECT_FALSE(Has(text, "probe-reading noise")) << text;
}

// Outliers left in a plain fit inflate sigma: the block names them, not the
// plan.
TEST(CalibrationReportTest, UndeterminedByOutliersBlamesTheOutliers) {
  CalibrationResult r = Example(core::ModelType::kLinear, 2);  // undetermined
  r.summary.loss = LossType::kNone;
  const std::string text = FormatCalibrationReport(r);
  EXPECT_TRUE(Has(text, "!! WARNING: 2 quantities are NOT DETERMINED by these "
                        "data (docs/physics.md P1-P4).\n"
                        "!! 2 outliers (0.16%) inflate the residual sigma: use "
                        "--loss huber or --exclude-outliers.\n"))
      << text;
  EXPECT_FALSE(Has(text, "scan plan")) << text;
  r.outliers = {5};
  EXPECT_TRUE(Has(FormatCalibrationReport(r),
                  "!! 1 outlier (0.081%) inflates the residual sigma"));
}

TEST(CalibrationReportTest, UndeterminedWithRobustLossOrNoOutliersBlamesPlan) {
  const std::string plan =
      "!! Do not use them: the scan plan cannot fix them at this noise "
      "level.\n";
  CalibrationResult r = Example(core::ModelType::kLinear, 2);
  r.summary.loss = LossType::kHuber;
  EXPECT_TRUE(Has(FormatCalibrationReport(r), plan));
  r.summary.loss = LossType::kNone;
  r.summary.excluded_points = 2;  // the outliers were left out
  EXPECT_TRUE(Has(FormatCalibrationReport(r), plan));
  r.summary.excluded_points = 0;
  r.outliers.clear();
  EXPECT_TRUE(Has(FormatCalibrationReport(r), plan));
}

// A frame per orientation: orientation 0 on the top lines, the others below
// with their matrices (and tip radii when each has its own).
TEST(CalibrationReportTest, FramePerOrientation) {
  CalibrationResult r = Determined();
  r.parameters.orientation_model = OrientationModel::kTip;
  r.parameters.frames.push_back(r.parameters.frame());
  r.parameters.frames[1].tip_radius = 1.5;
  r.parameters.frames[1].machine_from_probe(0, 1) = 0.125;
  r.uncertainty.frames.push_back(r.uncertainty.frame());
  r.uncertainty.frames[1].tip_radius_sd = 2e-6;
  std::string text = FormatCalibrationReport(r);
  EXPECT_TRUE(Has(text, "orientations   tip: each its own frame, tip radius "
                        "and offset; the lines below up to the offsets are "
                        "orientation 0's\n"))
      << text;
  EXPECT_TRUE(Has(text, "orientation 1\n  tip radius   1.500000 mm  sd 0.002 "
                        "um\n  matrix A      sd\n  [  1.01000000   "
                        "0.12500000"))
      << text;
  r.parameters.orientation_model = OrientationModel::kFrame;
  text = FormatCalibrationReport(r);
  EXPECT_TRUE(Has(text, "orientation 1\n  matrix A")) << text;
  EXPECT_TRUE(Has(text, "each its own frame and offset, one tip radius"))
      << text;
  // One shared frame: no orientation blocks.
  EXPECT_FALSE(Has(FormatCalibrationReport(Determined()), "orientation 1\n"));
}

// Q's largest effect |Q m(p)| at |p| = d: for Q with one entry q at (x, px^2)
// it is q d^2, along the probe's X axis.
TEST(CalibrationReportTest, LargestQuadraticEffect) {
  ProbeFrame frame;
  EXPECT_EQ(LargestQuadraticEffect(frame, 0.5), 0.0);
  frame.quadratic(0, 0) = 0.01;
  // The lattice's nearest direction to X is within 2 degrees: cos^2 of that.
  EXPECT_NEAR(LargestQuadraticEffect(frame, 0.5), 0.01 * 0.25,
              0.01 * 0.25 * 1e-3);
  // A cross term px.py peaks at 45 degrees in the XY plane: q d^2 / 2.
  frame.quadratic.setZero();
  frame.quadratic(2, 3) = -0.02;
  EXPECT_NEAR(LargestQuadraticEffect(frame, 0.5), 0.02 * 0.25 / 2,
              0.02 * 0.25 / 2 * 1e-3);
}

TEST(CalibrationReportTest, QuadraticTermsAndTheirEffect) {
  CalibrationResult r = Determined();
  r.parameters.model = core::ModelType::kQuadratic;
  r.parameters.frame().quadratic(0, 0) = 0.01;
  r.uncertainty.frame().quadratic_sd(0, 0) = 1e-4;
  r.max_deflection = 0.5;
  const std::string text = FormatCalibrationReport(r);
  EXPECT_TRUE(Has(text, "quadratic Q (mm^-1; columns px^2 py^2 pz^2 px.py "
                        "px.pz py.pz), largest effect 2.499"))
      << text;
  EXPECT_TRUE(Has(text, "  +1.000e-02 +0.000e+00")) << text;
  EXPECT_TRUE(Has(text, "   sd 1.0e-04 0.0e+00")) << text;
  EXPECT_FALSE(Has(FormatCalibrationReport(Determined()), "quadratic Q"));
}

TEST(CalibrationReportTest, ModelSelectionTable) {
  CalibrationResult r = Determined();
  ModelSelection& s = r.model_selection;
  s.used = true;
  s.criterion = "least BIC";
  ModelCandidate rigid;
  rigid.model = core::ModelType::kRigid;
  rigid.unknowns = 7;
  rigid.sigma = 4e-4;
  rigid.criterion = -5000.25;
  rigid.solved = true;
  rigid.determined = true;
  ModelCandidate linear = rigid;
  linear.model = core::ModelType::kLinear;
  linear.unknowns = 13;
  linear.sigma = 2e-4;
  linear.criterion = -6000.0;
  linear.adequate = true;
  ModelCandidate quadratic;
  quadratic.model = core::ModelType::kQuadratic;
  quadratic.orientations = OrientationModel::kFrame;
  quadratic.message = "too few depths";
  s.candidates = {rigid, linear, quadratic};
  s.chosen = 1;
  const std::string text = FormatCalibrationReport(r);
  EXPECT_TRUE(Has(text, "model selection  least BIC\n")) << text;
  EXPECT_TRUE(Has(text, "    rigid/offset              7    0.4000     "
                        "-5000.2  NO        yes\n"))
      << text;
  EXPECT_TRUE(Has(text, "  * linear/offset            13    0.2000     "
                        "-6000.0  yes       yes\n"))
      << text;
  EXPECT_TRUE(Has(text, "    quadratic/frame    not solved: too few depths\n"))
      << text;
  EXPECT_FALSE(Has(FormatCalibrationReport(Determined()), "model selection"));
}

}  // namespace
}  // namespace probecal
