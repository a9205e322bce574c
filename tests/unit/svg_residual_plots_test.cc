// The SVG report's residual panels (src/io/svg_residual_plots.h) on a
// hand-made set of residuals: one trace per group, outliers in and beyond
// the range, the legend (also for many groups); the residual against depth
// with the depth bands' means, the orientations' means; the histogram's bins,
// notes and outlier ticks.
#include "io/svg_residual_plots.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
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

// Past the rows beside the plot, every group is still named, in columns
// under it, and no two traces share a colour.
TEST(DrawResidualAnglePlotTest, ManyGroupsLegendUnderThePlot) {
  Dataset data;
  CalibrationResult r;
  std::vector<double> angles;
  std::vector<ResidualGroup> groups;
  constexpr int kGroups = 40;
  for (int g = 0; g < kGroups; ++g) {
    ResidualGroup group;
    group.id = 100 + g;
    for (int j = 0; j < 4; ++j) {
      group.points.push_back(data.size());
      data.Add(Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), group.id);
      angles.push_back(-180.0 + 90.0 * j);
      r.point_residuals.push_back(1e-4);
    }
    group.rms = 1e-4;
    groups.push_back(group);
  }
  const std::vector<bool> is_outlier(data.size(), false);
  Svg svg;
  const double bottom = DrawResidualAnglePlot(&svg, data, r, angles, groups,
                                              is_outlier, 0.5, 0.2, 0.0);
  const std::vector<Element> elements = AsDocument(svg);
  std::set<std::string> named, colours;
  for (std::size_t i = 0; i < elements.size(); ++i) {
    const Element& e = elements[i];
    if (Attribute(e, "class") == "trace") {
      colours.insert(Attribute(e, "stroke"));
    }
    if (e.parent >= 0 && Attribute(elements[e.parent], "class") == "legend" &&
        e.name == "text") {
      named.insert(e.text.substr(0, e.text.find(' ')));
    }
  }
  EXPECT_EQ(named.size(), static_cast<std::size_t>(kGroups));
  EXPECT_EQ(named.count("100"), 1u);
  EXPECT_EQ(named.count("139"), 1u);
  EXPECT_EQ(colours.size(), static_cast<std::size_t>(kGroups));
  EXPECT_EQ(colours.count(kRed), 0u);
  // 40 groups in 7 columns: 6 rows under the plot.
  EXPECT_GT(bottom, 30.0 + 320.0 + 6 * 15.0);
}

TEST(TraceColorTest, ThreeHundredDistinctNoneRed) {
  std::set<std::string> seen;
  for (std::size_t i = 0; i < 300; ++i) {
    const std::string c = TraceColor(i);
    ASSERT_EQ(c.size(), 7u) << i;
    seen.insert(c);
    // Red keeps its meaning (outliers): no generated colour (past the 12
    // chosen by hand) has a saturated hue within 20 degrees of red's.
    EXPECT_NE(c, kRed);
    if (i < 12) continue;
    const double red = std::stoi(c.substr(1, 2), nullptr, 16);
    const double green = std::stoi(c.substr(3, 2), nullptr, 16);
    const double blue = std::stoi(c.substr(5, 2), nullptr, 16);
    const double high = std::max({red, green, blue});
    const double low = std::min({red, green, blue});
    if (high == red && high - low > 40.0) {
      const double hue = 60.0 * (green - blue) / (high - low);  // (-60, 60)
      EXPECT_GE(std::abs(hue), 20.0) << i << " " << c;
    }
  }
  EXPECT_EQ(seen.size(), 300u);
}

// Three depth bands, their means drawn with bars; the points as dots, the
// outliers left out.
TEST(DrawResidualDepthPlotTest, BandsAndPoints) {
  Residuals in;
  for (std::size_t i = 0; i < in.data.size(); ++i) {
    in.data.deflection_in_probe[i] = Eigen::Vector3d(0.0, 0.0, 0.1 + 0.01 * i);
  }
  for (int b = 0; b < 3; ++b) {
    ResidualBreakdown band;
    band.id = b;
    band.depth_min = 0.1 + 0.05 * b;
    band.depth_max = 0.14 + 0.05 * b;
    band.count = 5;
    band.mean = 1e-4 * (b - 1);
    band.se = 1e-5;
    in.r.adequacy.by_depth.push_back(band);
  }
  Svg svg;
  const double bottom = DrawResidualDepthPlot(&svg, in.data, in.r,
                                              in.is_outlier, 0.5, 0.2, 10.0);
  EXPECT_GT(bottom, 10.0 + 240.0);
  const std::vector<Element> elements = AsDocument(svg);
  std::set<std::string> bands;
  std::size_t dots = 0;
  for (const Element& e : elements) {
    if (Attribute(e, "class") == "depth-band") {
      bands.insert(Attribute(e, "data-band"));
    }
    if (e.name == "circle" && e.parent >= 0 &&
        Attribute(elements[e.parent], "class") == "depth-points") {
      ++dots;
    }
  }
  EXPECT_EQ(bands, (std::set<std::string>{"0", "1", "2"}));
  EXPECT_EQ(dots, in.data.size() - 2);  // two outliers
}

TEST(DrawOrientationMeansTest, OneMarkPerOrientationNothingWithout) {
  CalibrationResult r;
  Svg empty;
  EXPECT_EQ(DrawOrientationMeans(&empty, r, 50.0), 50.0);
  EXPECT_TRUE(empty.str().empty());
  for (int k = 0; k < 3; ++k) {
    ResidualBreakdown o;
    o.id = k;
    o.count = 10;
    o.mean = 1e-5 * k;
    o.se = 2e-6;
    r.adequacy.by_orientation.push_back(o);
  }
  Svg svg;
  EXPECT_GT(DrawOrientationMeans(&svg, r, 50.0), 50.0 + 140.0);
  std::set<std::string> marks;
  for (const Element& e : AsDocument(svg)) {
    if (Attribute(e, "class") == "orientation-mean") {
      marks.insert(Attribute(e, "data-orientation"));
    }
  }
  EXPECT_EQ(marks, (std::set<std::string>{"0", "1", "2"}));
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
