// The XML checker of the SVG tests (tests/support/xml_checker.h).
#include "support/xml_checker.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace probecal::test {
namespace {

TEST(XmlCheckerTest, RejectsWhatIsNotWellFormed) {
  const char* bad[] = {
      "<svg><g></svg>",
      "<svg></g>",
      "<svg a=1/>",
      "<svg a=\"1\" a=\"2\"/>",
      "<svg>&nbsp;</svg>",
      "<svg>a & b</svg>",
      "<svg/><svg/>",
      "<svg a=\"<\"/>",
      "text<svg/>",
      "<svg>\x01</svg>",
      "<svg>\xC3</svg>",
      "<svg><!-- a -- b --></svg>",
      "<svg",
      "<1svg/>",
  };
  for (const char* doc : bad) {
    std::vector<Element> elements;
    EXPECT_NE(XmlChecker(doc).Check(&elements), "") << doc;
  }
  std::vector<Element> elements;
  EXPECT_EQ(XmlChecker("<?xml version=\"1.0\"?>\n<svg a='1'><!-- c -->"
                       "<g b=\"&amp;&#181;\">x &lt; y</g><g/></svg>\n")
                .Check(&elements),
            "");
  ASSERT_EQ(elements.size(), 3u);
  EXPECT_EQ(Attribute(elements[1], "b"), "&?");
  EXPECT_EQ(elements[1].text, "x < y");
  EXPECT_EQ(elements[2].parent, 0);
}

}  // namespace
}  // namespace probecal::test
