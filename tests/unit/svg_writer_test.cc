// Writing SVG text (src/io/svg_writer.h): the exact element text, escaping.
#include "io/svg_writer.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace probecal::internal {
namespace {

TEST(StringPrintfTest, FormatsAndCutsAt511Bytes) {
  EXPECT_EQ(StringPrintf("%.1f,%zu,%s", 1.25, std::size_t{7}, "x"), "1.2,7,x");
  EXPECT_EQ(StringPrintf("%s", std::string(600, 'a').c_str()),
            std::string(511, 'a'));
}

TEST(EscapeXmlTest, EntitiesAndControlCharacters) {
  EXPECT_EQ(EscapeXml("a<b>&\"c'"), "a&lt;b&gt;&amp;&quot;c&apos;");
  EXPECT_EQ(EscapeXml("tab\there\nCR\r\x01\x1F \xC2\xB5m"),
            "tab\there\nCR\r?? \xC2\xB5m");
}

TEST(SvgTest, ElementsAsText) {
  Svg svg;
  svg.Text(1.25, 2, "a<b");
  svg.Text(3, 4, "t", R"(fill="red")");
  svg.Line(0, 0.04, 10, 20.06, R"(stroke="#888888")");
  svg.Rect(1, 2, 3, 4, R"(fill="none")");
  svg.Polyline({Eigen::Vector2d(0, 1), Eigen::Vector2d(2.25, 3)},
               R"(stroke="blue")");
  svg.Polyline({Eigen::Vector2d(5, 5)}, "");  // One point: nothing.
  svg.Raw("<g/>\n");
  EXPECT_EQ(svg.str(),
            "<text x=\"1.2\" y=\"2.0\">a&lt;b</text>\n"
            "<text x=\"3.0\" y=\"4.0\" fill=\"red\">t</text>\n"
            "<line x1=\"0.0\" y1=\"0.0\" x2=\"10.0\" y2=\"20.1\" "
            "stroke=\"#888888\"/>\n"
            "<rect x=\"1.0\" y=\"2.0\" width=\"3.0\" height=\"4.0\" "
            "fill=\"none\"/>\n"
            "<polyline fill=\"none\" stroke=\"blue\" points=\"0.0,1.0 "
            "2.2,3.0\"/>\n"
            "<g/>\n");
}

}  // namespace
}  // namespace probecal::internal
