// The SVG report's header (src/io/svg_report_header.h): the calibration
// table, the statistics, the verdict, and every undetermined quantity in red.
#include "io/svg_report_header.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <string>
#include <vector>

#include "io/svg_report_style.h"
#include "io/svg_writer.h"
#include "support/calibration_example.h"
#include "support/small_scan.h"
#include "support/xml_checker.h"

namespace probecal::internal {
namespace {

using test::AnyContains;
using test::Attribute;
using test::CalibrateOrFail;
using test::Element;
using test::Simulated;
using test::TextsFilled;

// The header of `r` as a document of its own.
std::vector<Element> Header(const Dataset& data, const CalibrationResult& r,
                            double* bottom = nullptr) {
  Svg svg;
  const double y = DrawReportHeader(&svg, data, r, 20, "scan.csv", 10.0);
  if (bottom != nullptr) *bottom = y;
  return test::ParseXmlOrFail("<svg>" + svg.str() + "</svg>");
}

TEST(DrawReportHeaderTest, DeterminedHasNoRed) {
  const Dataset data = Simulated(3, 0.5e-3);
  const CalibrationResult result = CalibrateOrFail(data);
  ASSERT_TRUE(result.uncertainty.determined);
  double bottom = 0.0;
  const std::vector<Element> elements = Header(data, result, &bottom);
  EXPECT_GT(bottom, 10.0);
  EXPECT_EQ(TextsFilled(elements, kRed), std::vector<std::string>{});
  bool verdict = false, title = false, points = false;
  for (const Element& e : elements) {
    verdict |= e.text == "DETERMINED";
    title |= e.text == "scan.csv";
    points |= e.text == "480 in 20 groups";
  }
  EXPECT_TRUE(verdict);
  EXPECT_TRUE(title);
  EXPECT_TRUE(points);
}

TEST(DrawReportHeaderTest, ModelThatDoesNotFitInRedWithEachDetail) {
  const Dataset data = Simulated(3, 0.5e-3);
  CalibrationResult result = CalibrateOrFail(data);
  test::AddAdequacyExample(&result);
  // Another failed check whose detail is too long, a two-byte character
  // where it is cut (at 115 bytes, "p 1e-200  " included).
  AdequacyCheck long_detail = result.adequacy.inadequacies[0];
  long_detail.check = "serial_correlation";
  long_detail.detail =
      std::string(104, 'x') + "\xC2\xB5" + std::string(20, 'y');
  result.adequacy.inadequacies.push_back(long_detail);
  result.adequacy.checks.push_back(long_detail);
  const std::vector<Element> elements = Header(data, result);
  const std::vector<std::string> red = TextsFilled(elements, kRed);
  EXPECT_TRUE(AnyContains(red, "The model does not fit these data: 2 of 3 "
                               "checks failed (p below 0.0005"));
  // The verdict badge (white text on the rect drawn before it) is red too:
  // determined, but the model does not fit.
  bool red_badge = false;
  for (std::size_t i = 1; i < elements.size(); ++i) {
    red_badge |= elements[i].text == "DETERMINED, MODEL DOES NOT FIT" &&
                 elements[i - 1].name == "rect" &&
                 test::Attribute(elements[i - 1], "fill") == kRed;
  }
  EXPECT_TRUE(red_badge);
  EXPECT_TRUE(AnyContains(red, "depth_means"));
  EXPECT_TRUE(AnyContains(red, "p 1e-200  mean residual per depth band"));
  EXPECT_FALSE(AnyContains(red, "orientation_means"));
  // The long detail is cut, with "...", on a character boundary (the
  // document parsed as UTF-8).
  EXPECT_TRUE(AnyContains(red, std::string(104, 'x') + "..."));
  EXPECT_FALSE(AnyContains(red, "yy"));
}

TEST(DrawReportHeaderTest, UndeterminedQuantitiesInRed) {
  const Dataset data = Simulated(3, 0.5e-3);
  CalibrationResult result = CalibrateOrFail(data);
  result.uncertainty.determined = false;
  result.uncertainty.undetermined.push_back(
      {"matrix[0][1]", "sd 4.27 um exceeds 1 um"});
  result.uncertainty.undetermined.push_back(
      {"tip_radius", "rank-deficient direction"});
  result.uncertainty.undetermined.push_back(
      {"offsets[1][2]", "sd 2 um exceeds 1 um"});
  const std::vector<Element> elements = Header(data, result);
  const std::vector<std::string> red = TextsFilled(elements, kRed);
  char buffer[64];
  // The quantities' values in the table...
  std::snprintf(buffer, sizeof buffer, "%.8f",
                result.parameters.frame().machine_from_probe(0, 1));
  EXPECT_TRUE(AnyContains(red, buffer)) << buffer;
  std::snprintf(buffer, sizeof buffer, "%.6f",
                result.parameters.frame().tip_radius);
  EXPECT_TRUE(AnyContains(red, buffer)) << buffer;
  std::snprintf(buffer, sizeof buffer, "%.6f", result.parameters.offsets[1](2));
  EXPECT_TRUE(AnyContains(red, buffer)) << buffer;
  // ...and not a determined one beside them.
  std::snprintf(buffer, sizeof buffer, "%.8f",
                result.parameters.frame().machine_from_probe(0, 0));
  EXPECT_FALSE(AnyContains(red, buffer)) << buffer;
  // The list with the reasons, and "determined NO".
  for (const char* s :
       {"matrix[0][1]", "tip_radius", "offsets[1][2]",
        "rank-deficient direction", "NOT DETERMINED by these", "NO"}) {
    EXPECT_TRUE(AnyContains(red, s)) << s;
  }
  // The verdict: white on a red badge.
  bool badge = false, verdict = false;
  for (const Element& e : elements) {
    badge |= e.name == "rect" && Attribute(e, "fill") == kRed;
    verdict |= e.text == "NOT DETERMINED: 3 quantities";
  }
  EXPECT_TRUE(badge);
  EXPECT_TRUE(verdict);
}

TEST(DrawReportHeaderTest, AtMostTwelveOffsetsListed) {
  const Dataset data = Simulated(3, 0.5e-3);
  CalibrationResult result = CalibrateOrFail(data);
  result.parameters.offsets.resize(15, Eigen::Vector3d(1, 2, 3));
  const std::vector<Element> elements = Header(data, result);
  bool twelve = false, thirteen = false, more = false;
  for (const Element& e : elements) {
    twelve |= e.text == "offset 12";
    thirteen |= e.text == "offset 13";
    more |= e.text == "... and 2 more head offsets (see the JSON)";
  }
  EXPECT_TRUE(twelve);
  EXPECT_FALSE(thirteen);
  EXPECT_TRUE(more);
}

// With a frame per orientation each orientation's matrix (and tip radius,
// each its own) is a row block of its own; its undetermined entries are red.
TEST(DrawReportHeaderTest, FramePerOrientationRows) {
  const Dataset data = Simulated(3, 0.5e-3);
  CalibrationResult result = CalibrateOrFail(data);
  CalibrationParameters& p = result.parameters;
  p.orientation_model = OrientationModel::kTip;
  p.offsets.resize(3, Eigen::Vector3d(1, 2, 3));
  result.uncertainty.offsets_sd.resize(3, Eigen::Vector3d::Zero());
  p.frames.resize(3, p.frame());
  p.frames[2].machine_from_probe(1, 2) = 0.0625;
  p.frames[2].tip_radius = 1.75;
  result.uncertainty.frames.resize(3, result.uncertainty.frame());
  result.uncertainty.determined = false;
  result.uncertainty.undetermined.push_back(
      {"orientations[2].matrix[1][2]", "sd 3 um exceeds 1 um", 2});
  result.uncertainty.undetermined.push_back(
      {"orientations[0].matrix[0][0]", "sd 3 um exceeds 1 um", 0});
  const std::vector<Element> elements = Header(data, result);
  bool mode = false, block = false, tip = false;
  for (const Element& e : elements) {
    mode |= e.text == "tip";
    block |= e.text == "orientation 2 A";
    tip |= e.text == "1.750000";
  }
  EXPECT_TRUE(mode);
  EXPECT_TRUE(block);
  EXPECT_TRUE(tip);
  const std::vector<std::string> red = TextsFilled(elements, kRed);
  EXPECT_TRUE(AnyContains(red, "0.06250000"));
  // Orientation 0's entries are the top rows, named with their prefix.
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.8f",
                p.frame().machine_from_probe(0, 0));
  EXPECT_TRUE(AnyContains(red, buffer)) << buffer;
}

TEST(DrawReportHeaderTest, QuadraticRowsAndModelSelection) {
  const Dataset data = Simulated(3, 0.5e-3);
  CalibrationResult result = CalibrateOrFail(data);
  result.parameters.model = core::ModelType::kQuadratic;
  result.parameters.frame().quadratic(1, 4) = 0.015625;
  result.max_deflection = 0.5;
  ModelSelection& s = result.model_selection;
  s.used = true;
  s.criterion = "least BIC";
  ModelCandidate linear;
  linear.solved = true;
  linear.unknowns = 13;
  ModelCandidate quadratic;
  quadratic.model = core::ModelType::kQuadratic;
  quadratic.message = "too few depths";
  s.candidates = {linear, quadratic};
  s.chosen = 0;
  const std::vector<Element> elements = Header(data, result);
  bool entry = false, effect = false, heading = false, chosen = false,
       failed = false;
  for (const Element& e : elements) {
    entry |= e.text == "1.562e-02";
    effect |= e.text == "Q largest effect";
    heading |= e.text == "model selection: least BIC";
    chosen |= e.text.rfind("* linear/offset", 0) == 0 &&
              Attribute(e, "font-weight") == "bold";
    failed |= e.text == "  quadratic/offset  not solved: too few depths";
  }
  EXPECT_TRUE(entry);
  EXPECT_TRUE(effect);
  EXPECT_TRUE(heading);
  EXPECT_TRUE(chosen);
  EXPECT_TRUE(failed);
}

}  // namespace
}  // namespace probecal::internal
