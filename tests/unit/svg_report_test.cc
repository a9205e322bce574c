// The SVG report (io/svg_report.h) end to end: well-formed XML,
// self-contained, one trace per group, outliers marked, the title escaped,
// bounded for dense groups, written whole or not at all.
#include "probecal/io/svg_report.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <set>
#include <string>
#include <vector>

#include "probecal/calibration/calibration.h"
#include "probecal/io/atomic_file.h"
#include "support/small_scan.h"
#include "support/xml_checker.h"

namespace probecal {
namespace {

using test::AnyContains;
using test::Attribute;
using test::CalibrateOrFail;
using test::Element;
using test::ParseXmlOrFail;
using test::Simulated;
using test::SmallTruth;
using test::TextsFilled;

constexpr double kPi = 3.14159265358979323846;
constexpr const char* kRed = "#c62828";  // the report's red

std::set<int> GroupIds(const Dataset& data) {
  return std::set<int>(data.group.begin(), data.group.end());
}

TEST(CalibrationReportSvgTest, WellFormedSelfContainedOneTracePerGroup) {
  const Dataset data = Simulated(3, 0.5e-3);
  const CalibrationResult result = CalibrateOrFail(data);
  ASSERT_TRUE(result.uncertainty.determined);
  const std::string svg = CalibrationReportSvg(data, result, "scan.csv");
  const std::vector<Element> elements = ParseXmlOrFail(svg);
  ASSERT_FALSE(elements.empty());
  EXPECT_EQ(elements[0].name, "svg");
  EXPECT_EQ(Attribute(elements[0], "xmlns"), "http://www.w3.org/2000/svg");
  EXPECT_FALSE(Attribute(elements[0], "viewBox").empty());

  std::set<int> traced;
  std::size_t traces = 0;
  for (const Element& e : elements) {
    if (Attribute(e, "class") == "trace") {
      ++traces;
      traced.insert(std::stoi(Attribute(e, "data-group")));
    }
    // Self-contained: no links, scripts, images or embedded documents.
    EXPECT_NE(e.name, "script");
    EXPECT_NE(e.name, "image");
    EXPECT_NE(e.name, "foreignObject");
    EXPECT_NE(e.name, "style");
    for (const auto& [name, value] : e.attributes) {
      EXPECT_EQ(name.find("href"), std::string::npos) << name;
      EXPECT_EQ(name.rfind("on", 0), std::string::npos) << name;  // onload...
      if (value.find("url(") != std::string::npos) {
        EXPECT_EQ(value.rfind("url(#", 0), 0u) << name << "=" << value;
      }
      if (name == "font-family") {
        EXPECT_TRUE(value == "sans-serif" || value == "monospace") << value;
      }
    }
  }
  EXPECT_EQ(traces, GroupIds(data).size());
  EXPECT_EQ(traced, GroupIds(data));
  EXPECT_EQ(svg.find("@import"), std::string::npos);

  // Determined, no outliers: nothing is red; the verdict says so.
  EXPECT_TRUE(result.outliers.empty());
  EXPECT_EQ(TextsFilled(elements, kRed), std::vector<std::string>{});
  bool verdict = false;
  for (const Element& e : elements) verdict |= e.text == "DETERMINED";
  EXPECT_TRUE(verdict);
}

TEST(CalibrationReportSvgTest, OutliersAreMarked) {
  Dataset data = Simulated(3, 0.5e-3);
  // Push two points 20 um outward, radially (40 times the noise).
  const Eigen::Vector3d c = SmallTruth().sphere_center;
  for (std::size_t i : {std::size_t{5}, std::size_t{77}}) {
    const Eigen::Vector3d radial = (data.scale_in_machine[i] - c).normalized();
    data.scale_in_machine[i] += 0.020 * radial;
  }
  const CalibrationResult result = CalibrateOrFail(data);
  ASSERT_EQ(result.outliers, (std::vector<std::size_t>{5, 77}));
  const std::vector<Element> elements =
      ParseXmlOrFail(CalibrationReportSvg(data, result));
  std::set<std::size_t> marked;
  for (const Element& e : elements) {
    if (Attribute(e, "class") == "outlier") {
      marked.insert(std::stoul(Attribute(e, "data-point")));
      // A red triangle, or a ring in its group's red stroke.
      EXPECT_TRUE(Attribute(e, "fill") == kRed ||
                  Attribute(elements[e.parent], "stroke") == kRed);
    }
  }
  EXPECT_EQ(marked, (std::set<std::size_t>{5, 77}));
  // Beyond the plotted range of the other residuals, they are labelled with
  // their values (um) in red.
  const std::vector<std::string> red = TextsFilled(elements, kRed);
  EXPECT_TRUE(AnyContains(red, "outlier (2)"));
  char value[32];
  std::snprintf(value, sizeof value, "%.3g", result.point_residuals[77] * 1e3);
  EXPECT_TRUE(AnyContains(red, value)) << value;
}

TEST(CalibrationReportSvgTest, TitleIsEscaped) {
  const Dataset data = Simulated(3, 0.5e-3);
  const CalibrationResult result = CalibrateOrFail(data);
  const std::string title = "a<b>&\"c'.csv";
  const std::vector<Element> elements =
      ParseXmlOrFail(CalibrationReportSvg(data, result, title));
  bool found = false;
  for (const Element& e : elements) found |= e.text == title;
  EXPECT_TRUE(found);
}

TEST(CalibrationReportSvgTest, WithoutResidualsOnlyTheHeader) {
  const Dataset data = Simulated(3, 0.5e-3);
  CalibrationResult result = CalibrateOrFail(data);
  result.point_residuals.clear();
  const std::vector<Element> elements =
      ParseXmlOrFail(CalibrationReportSvg(data, result));
  for (const Element& e : elements) EXPECT_NE(Attribute(e, "class"), "trace");
  EXPECT_TRUE(AnyContains(TextsFilled(elements, kRed), "no plots"));
  // An empty dataset too.
  ParseXmlOrFail(CalibrationReportSvg(Dataset(), CalibrationResult()));
}

// A dense group is drawn as its per-pixel envelope: bounded vertices.
TEST(CalibrationReportSvgTest, DenseGroupsStayBounded) {
  Dataset data;
  const Eigen::Vector3d c(0.0, 0.0, 0.0);
  const int n = 20000;
  for (int j = 0; j < n; ++j) {
    const double t = 2.0 * kPi * j / n;
    const double r = 25.0 + 1e-3 * std::sin(7 * t);
    data.Add(c + r * Eigen::Vector3d(std::cos(t), std::sin(t), 0.0),
             Eigen::Vector3d::Zero(), 0);
  }
  CalibrationResult cal;
  cal.parameters.sphere_radius = 25.0;
  cal.parameters.frame().tip_radius = 0.0;
  ASSERT_TRUE(EvaluateCalibration(data, CalibrationOptions(), &cal).ok());
  const std::string svg = CalibrationReportSvg(data, cal);
  const std::vector<Element> elements = ParseXmlOrFail(svg);
  std::size_t vertices = 0;
  for (const Element& e : elements) {
    if (e.name == "polyline" &&
        Attribute(elements[e.parent], "class") == "trace") {
      const std::string points = Attribute(e, "points");
      vertices += std::count(points.begin(), points.end(), ',');
    }
  }
  EXPECT_GT(vertices, 100u);
  EXPECT_LE(vertices, 2u * 800u);
  EXPECT_LT(svg.size(), 400000u);
}

TEST(WriteCalibrationReportSvgTest, WholeOrNotAtAll) {
  const Dataset data = Simulated(3, 0.5e-3);
  const CalibrationResult result = CalibrateOrFail(data);
  const std::string dir = ::testing::TempDir();
  const std::string path =
      dir + "/svg_report_test_" + std::to_string(::getpid()) + ".svg";
  ASSERT_TRUE(WriteCalibrationReportSvg(path, data, result, "t").ok());
  std::string content;
  ASSERT_TRUE(ReadFile(path, &content).ok());
  EXPECT_EQ(content, CalibrationReportSvg(data, result, "t"));
  std::remove(path.c_str());

  const std::string missing = dir + "/no_such_dir_svg_report/r.svg";
  const Status status = WriteCalibrationReportSvg(missing, data, result);
  EXPECT_EQ(status.code(), StatusCode::kIoError);
  EXPECT_NE(status.message().find("no_such_dir_svg_report"), std::string::npos);
  EXPECT_FALSE(std::filesystem::exists(missing));
}

}  // namespace
}  // namespace probecal
