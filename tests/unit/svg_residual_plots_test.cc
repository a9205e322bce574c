// The SVG report's residual panels (src/io/svg_residual_plots.h) on a
// hand-made set of residuals: one trace per group, outliers in and beyond
// the range, the legend; the histogram's bins, notes and outlier ticks.
#include "io/svg_residual_plots.h"

#include <gtest/gtest.h>

#include <cstddef>
#include <set>
#include <string>
#include <vector>

#include "io/svg_report_style.h"
#include "io/svg_writer.h"
#include "support/xml_checker.h"

namespace probecal::internal {
namespace {

using test::AnyContains;
using test::Attribute;
using test::Element;
using test::TextsFilled;

// Two groups (ids 3 and 7) of 8 points each, 45 degrees apart; residuals of
// 0.1 um but for two outliers: point 2 at 5 um (beyond the +-0.5 um range)
// and point 9 at 0.2 um.
struct Residuals {
  Residuals() {
    for (int g = 0; g < 2; ++g) {
      ResidualGroup group;
      group.id = g == 0 ? 3 : 7;
      for (int j = 0; j < 8; ++j) {
        group.points.push_back(data.size());
        data.Add(Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), group.id);
        angles.push_back(-180.0 + 45.0 * j);
        r.point_residuals.push_back(1e-4);
      }
      group.rms = 1e-4;
      groups.push_back(group);
    }
    r.point_residuals[2] = 5e-3;
    r.point_residuals[9] = 2e-4;
    r.outliers = {2, 9};
    is_outlier.assign(data.size(), false);
    is_outlier[2] = is_outlier[9] = true;
  }

  Dataset data;
  CalibrationResult r;
  std::vector<double> angles;
  std::vector<ResidualGroup> groups;
  std::vector<bool> is_outlier;
};

std::vector<Element> AsDocument(const Svg& svg) {
  return test::ParseXmlOrFail("<svg>" + svg.str() + "</svg>");
}

TEST(DrawResidualAnglePlotTest, TracesOutliersAndLegend) {
  const Residuals in;
  Svg svg;
  const double bottom =
      DrawResidualAnglePlot(&svg, in.data, in.r, in.angles, in.groups,
                            in.is_outlier, 0.5, 0.2, 100.0);
  EXPECT_GT(bottom, 100.0 + 320.0);
  const std::vector<Element> elements = AsDocument(svg);
  std::set<std::string> traces;
  std::set<std::string> rings, triangles;
  for (const Element& e : elements) {
    if (Attribute(e, "class") == "trace") {
      traces.insert(Attribute(e, "data-group"));
    }
    if (Attribute(e, "class") == "outlier") {
      (e.name == "circle" ? rings : triangles)
          .insert(Attribute(e, "data-point"));
    }
  }
  EXPECT_EQ(traces, (std::set<std::string>{"3", "7"}));
  EXPECT_EQ(rings, std::set<std::string>{"9"});
  EXPECT_EQ(triangles, std::set<std::string>{"2"});
  const std::vector<std::string> red = TextsFilled(elements, kRed);
  EXPECT_TRUE(AnyContains(red, "outlier (2)"));
  EXPECT_TRUE(AnyContains(red, "5"));  // The value beyond the range, um.
  bool legend = false;
  for (const Element& e : elements) legend |= e.text == "3          8    0.100";
  EXPECT_TRUE(legend);
}

TEST(DrawResidualHistogramTest, BinsNotesAndOutlierTicks) {
  const Residuals in;
  Svg svg;
  DrawResidualHistogram(&svg, in.r, in.is_outlier, 0.5, 0.2, 0.0);
  const std::vector<Element> elements = AsDocument(svg);
  std::size_t bars = 0, ticks = 0;
  for (std::size_t i = 0; i < elements.size(); ++i) {
    const Element& e = elements[i];
    if (e.parent < 0) continue;
    const Element& parent = elements[e.parent];
    bars += e.name == "rect" && Attribute(parent, "class") == "histogram";
    ticks += e.name == "line" && Attribute(parent, "stroke") == kRed;
  }
  EXPECT_EQ(bars, 2u);  // 0.1 and 0.2 um; 5 um is beyond the range.
  EXPECT_EQ(ticks, 2u);
  bool notes = false;
  for (const Element& e : elements) notes |= e.text == "16 points, 8 bins";
  EXPECT_TRUE(notes);
  const std::vector<std::string> red = TextsFilled(elements, kRed);
  EXPECT_TRUE(AnyContains(red, "red ticks: 2 outliers"));
  EXPECT_TRUE(AnyContains(red, "(1 beyond the range)"));
}

}  // namespace
}  // namespace probecal::internal
