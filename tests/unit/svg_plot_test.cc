// A plot's frame (src/io/svg_plot.h): steps, tick labels, the mapping to
// pixels, grid lines.
#include "io/svg_plot.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <string>

#include "io/svg_writer.h"

namespace probecal::internal {
namespace {

TEST(NiceStepTest, OneTwoOrFiveTimesAPowerOfTen) {
  EXPECT_DOUBLE_EQ(NiceStep(1.0), 1.0);
  EXPECT_DOUBLE_EQ(NiceStep(1.1), 2.0);
  EXPECT_DOUBLE_EQ(NiceStep(2.1), 5.0);
  EXPECT_DOUBLE_EQ(NiceStep(5.1), 10.0);
  EXPECT_DOUBLE_EQ(NiceStep(0.03), 0.05);
  EXPECT_DOUBLE_EQ(NiceStep(340.0), 500.0);
}

TEST(TickLabelTest, DecimalsOfTheStep) {
  EXPECT_EQ(TickLabel(1.5, 0.5), "1.5");
  EXPECT_EQ(TickLabel(-0.1, 0.05), "-0.10");
  EXPECT_EQ(TickLabel(90.0, 45.0), "90");
  EXPECT_EQ(TickLabel(-1e-12, 0.5), "0.0");  // No "-0.0".
  EXPECT_EQ(TickLabel(2e-5, 1e-5), "2e-05");
  EXPECT_EQ(TickLabel(3e6, 1e6), "3e+06");
}

TEST(PlotTest, DataToPixels) {
  const Plot p{80.0, 100.0, 720.0, 200.0, -180.0, 180.0, -2.0, 2.0};
  EXPECT_DOUBLE_EQ(p.X(-180.0), 80.0);
  EXPECT_DOUBLE_EQ(p.X(0.0), 440.0);
  EXPECT_DOUBLE_EQ(p.Y(2.0), 100.0);  // y grows upwards.
  EXPECT_DOUBLE_EQ(p.Y(-2.0), 300.0);
  EXPECT_DOUBLE_EQ(p.ClampY(5.0), 2.0);
  EXPECT_DOUBLE_EQ(p.ClampY(-5.0), -2.0);
}

TEST(PlotTest, FrameAndTicks) {
  const Plot p{0.0, 0.0, 100.0, 100.0, 0.0, 100.0, -1.0, 1.0};
  Svg svg;
  DrawFrame(&svg, p);
  EXPECT_EQ(svg.str(),
            "<rect x=\"0.0\" y=\"0.0\" width=\"100.0\" height=\"100.0\" "
            "fill=\"#fafafa\" stroke=\"#999999\"/>\n");
  Svg y_ticks;
  DrawYTicks(&y_ticks, p, 0.5);  // -1, -0.5, 0, 0.5, 1
  const std::string& y = y_ticks.str();
  EXPECT_EQ(std::count(y.begin(), y.end(), '\n'), 10);
  EXPECT_NE(y.find(">-0.5</text>"), std::string::npos) << y;
  // The zero line is darker.
  EXPECT_NE(y.find("y1=\"50.0\" x2=\"100.0\" y2=\"50.0\" stroke=\"#888888\""),
            std::string::npos)
      << y;
  Svg x_ticks;
  DrawXTicks(&x_ticks, p, 25.0,
             50.0);  // Lines at 0..100, labels at 0, 50, 100.
  const std::string& x = x_ticks.str();
  EXPECT_EQ(std::count(x.begin(), x.end(), '\n'), 5 + 3);
  EXPECT_NE(x.find(">50</text>"), std::string::npos) << x;
  EXPECT_EQ(x.find(">25</text>"), std::string::npos) << x;
}

}  // namespace
}  // namespace probecal::internal
