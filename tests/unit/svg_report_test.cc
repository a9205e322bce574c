// The SVG report (io/svg_report.h): a report that is well-formed XML,
// self-contained, with one trace per group, the outliers marked and
// undetermined quantities in red. The residuals and angles it draws are
// evaluate.h's (evaluate_test.cc).
#include "probecal/io/svg_report.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "probecal/calibration/calibration.h"
#include "probecal/io/atomic_file.h"
#include "probecal/simulation/simulate.h"

namespace probecal {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr const char* kRed = "#c62828";  // the report's red

// --- A minimal XML 1.0 checker --------------------------------------------
//
// Enough of the grammar to prove a document well-formed: one root element,
// balanced and properly nested tags, names of the allowed characters,
// attributes quoted and not repeated, no raw '<' in attribute values, every
// '&' one of the five predefined entities or a character reference, valid
// UTF-8, and nothing but comments, processing instructions and white space
// outside the root. No DTDs or CDATA (the report uses neither).
struct Element {
  std::string name;
  std::map<std::string, std::string> attributes;
  std::string text;  // character data directly inside, entities decoded
  int parent = -1;   // index in the element list
};

bool IsNameStart(char c) {
  return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || c == '_' ||
         c == ':';
}
bool IsNameChar(char c) {
  return IsNameStart(c) || (c >= '0' && c <= '9') || c == '-' || c == '.';
}
bool IsSpace(char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r'; }

bool ValidUtf8(const std::string& s, std::size_t* bad) {
  for (std::size_t i = 0; i < s.size();) {
    const unsigned char c = static_cast<unsigned char>(s[i]);
    const int extra = c < 0x80           ? 0
                      : (c >> 5) == 0x6  ? 1
                      : (c >> 4) == 0xE  ? 2
                      : (c >> 3) == 0x1E ? 3
                                         : -1;
    if (extra < 0 || i + static_cast<std::size_t>(extra) >= s.size() + 1 ||
        (extra > 0 && i + static_cast<std::size_t>(extra) >= s.size())) {
      *bad = i;
      return false;
    }
    for (int k = 1; k <= extra; ++k) {
      if ((static_cast<unsigned char>(s[i + k]) & 0xC0) != 0x80) {
        *bad = i;
        return false;
      }
    }
    if (extra == 0 && c < 0x20 && c != '\t' && c != '\n' && c != '\r') {
      *bad = i;  // control characters are not XML characters
      return false;
    }
    i += extra + 1;
  }
  return true;
}

class XmlChecker {
 public:
  explicit XmlChecker(const std::string& doc) : doc_(doc) {}

  // "" if well-formed, else what is wrong and where.
  std::string Check(std::vector<Element>* elements) {
    std::size_t bad = 0;
    if (!ValidUtf8(doc_, &bad)) return At(bad, "invalid UTF-8 or control");
    std::vector<int> open;
    int roots = 0;
    while (pos_ < doc_.size()) {
      if (doc_[pos_] != '<') {
        const std::size_t next = doc_.find('<', pos_);
        const std::size_t end = next == std::string::npos ? doc_.size() : next;
        std::string text;
        std::string error = Decode(pos_, end, &text);
        if (!error.empty()) return error;
        if (open.empty()) {
          for (char c : text) {
            if (!IsSpace(c)) return At(pos_, "text outside the root element");
          }
        } else {
          (*elements)[open.back()].text += text;
        }
        pos_ = end;
        continue;
      }
      if (doc_.compare(pos_, 4, "<!--") == 0) {
        const std::size_t end = doc_.find("-->", pos_ + 4);
        if (end == std::string::npos) return At(pos_, "unclosed comment");
        if (doc_.substr(pos_ + 4, end - pos_ - 4).find("--") !=
            std::string::npos) {
          return At(pos_, "'--' inside a comment");
        }
        pos_ = end + 3;
        continue;
      }
      if (doc_.compare(pos_, 2, "<?") == 0) {
        if (pos_ != 0 && doc_.compare(pos_, 5, "<?xml") == 0 &&
            IsSpace(doc_[pos_ + 5])) {
          return At(pos_, "XML declaration not at the start");
        }
        const std::size_t end = doc_.find("?>", pos_ + 2);
        if (end == std::string::npos) return At(pos_, "unclosed <?");
        pos_ = end + 2;
        continue;
      }
      if (doc_.compare(pos_, 2, "<!") == 0) {
        return At(pos_, "DTD or CDATA (not expected)");
      }
      if (doc_.compare(pos_, 2, "</") == 0) {
        pos_ += 2;
        std::string name;
        std::string error = Name(&name);
        if (!error.empty()) return error;
        SkipSpace();
        if (pos_ >= doc_.size() || doc_[pos_] != '>') {
          return At(pos_, "expected '>' in end tag");
        }
        ++pos_;
        if (open.empty() || (*elements)[open.back()].name != name) {
          return At(
              pos_,
              "end tag </" + name + "> does not match " +
                  (open.empty() ? std::string("any open tag")
                                : "<" + (*elements)[open.back()].name + ">"));
        }
        open.pop_back();
        continue;
      }
      // A start tag.
      ++pos_;
      Element element;
      element.parent = open.empty() ? -1 : open.back();
      std::string error = Name(&element.name);
      if (!error.empty()) return error;
      bool self_closing = false;
      while (true) {
        const std::size_t before = pos_;
        SkipSpace();
        if (pos_ >= doc_.size()) return At(pos_, "unclosed start tag");
        if (doc_[pos_] == '>') {
          ++pos_;
          break;
        }
        if (doc_.compare(pos_, 2, "/>") == 0) {
          pos_ += 2;
          self_closing = true;
          break;
        }
        if (pos_ == before) return At(pos_, "expected space before attribute");
        std::string attribute;
        error = Name(&attribute);
        if (!error.empty()) return error;
        SkipSpace();
        if (pos_ >= doc_.size() || doc_[pos_] != '=') {
          return At(pos_, "expected '=' after attribute " + attribute);
        }
        ++pos_;
        SkipSpace();
        if (pos_ >= doc_.size() || (doc_[pos_] != '"' && doc_[pos_] != '\'')) {
          return At(pos_, "unquoted value of attribute " + attribute);
        }
        const char quote = doc_[pos_++];
        const std::size_t end = doc_.find(quote, pos_);
        if (end == std::string::npos) return At(pos_, "unclosed value");
        if (doc_.substr(pos_, end - pos_).find('<') != std::string::npos) {
          return At(pos_, "'<' in the value of attribute " + attribute);
        }
        std::string value;
        error = Decode(pos_, end, &value);
        if (!error.empty()) return error;
        if (!element.attributes.emplace(attribute, value).second) {
          return At(pos_, "attribute " + attribute + " repeated");
        }
        pos_ = end + 1;
      }
      if (open.empty()) {
        if (++roots > 1) return At(pos_, "a second root element");
      }
      elements->push_back(element);
      if (!self_closing) open.push_back(static_cast<int>(elements->size()) - 1);
    }
    if (!open.empty()) {
      return "unclosed element <" + (*elements)[open.back()].name + ">";
    }
    if (roots != 1) return "no root element";
    return "";
  }

 private:
  std::string At(std::size_t where, const std::string& what) const {
    return what + " at byte " + std::to_string(where) + ": '" +
           doc_.substr(where, 40) + "'";
  }
  void SkipSpace() {
    while (pos_ < doc_.size() && IsSpace(doc_[pos_])) ++pos_;
  }
  std::string Name(std::string* name) {
    if (pos_ >= doc_.size() || !IsNameStart(doc_[pos_])) {
      return At(pos_, "expected a name");
    }
    const std::size_t begin = pos_;
    while (pos_ < doc_.size() && IsNameChar(doc_[pos_])) ++pos_;
    *name = doc_.substr(begin, pos_ - begin);
    return "";
  }
  // Character data [begin, end) with entities decoded (as '?' for
  // character references, which the checks here do not need).
  std::string Decode(std::size_t begin, std::size_t end, std::string* out) {
    for (std::size_t i = begin; i < end; ++i) {
      if (doc_[i] == '>' && i >= 2 && doc_.compare(i - 2, 3, "]]>") == 0) {
        return At(i, "']]>' in character data");
      }
      if (doc_[i] != '&') {
        *out += doc_[i];
        continue;
      }
      const std::size_t semi = doc_.find(';', i);
      if (semi == std::string::npos || semi >= end) {
        return At(i, "'&' not starting an entity");
      }
      const std::string entity = doc_.substr(i + 1, semi - i - 1);
      static const std::map<std::string, char> kEntities = {{"amp", '&'},
                                                            {"lt", '<'},
                                                            {"gt", '>'},
                                                            {"quot", '"'},
                                                            {"apos", '\''}};
      const auto it = kEntities.find(entity);
      bool numeric = entity.size() > 1 && entity[0] == '#';
      if (numeric) {
        const bool hex = entity[1] == 'x';
        const std::string digits = entity.substr(hex ? 2 : 1);
        numeric =
            !digits.empty() &&
            digits.find_first_not_of(hex ? "0123456789abcdefABCDEF"
                                         : "0123456789") == std::string::npos;
      }
      if (it == kEntities.end() && !numeric) {
        return At(i, "unknown entity &" + entity + ";");
      }
      *out += it != kEntities.end() ? it->second : '?';
      i = semi;
    }
    return "";
  }

  const std::string& doc_;
  std::size_t pos_ = 0;
};

std::vector<Element> ParseOrFail(const std::string& svg) {
  std::vector<Element> elements;
  const std::string error = XmlChecker(svg).Check(&elements);
  EXPECT_EQ(error, "") << "not well-formed XML";
  return elements;
}

std::string Attribute(const Element& e, const std::string& name) {
  const auto it = e.attributes.find(name);
  return it == e.attributes.end() ? std::string() : it->second;
}

// The fill an element is drawn with: its own, else its nearest ancestor's.
std::string EffectiveFill(const std::vector<Element>& elements, int i) {
  for (; i >= 0; i = elements[i].parent) {
    const std::string fill = Attribute(elements[i], "fill");
    if (!fill.empty()) return fill;
  }
  return "";
}

// Texts drawn in the report's red.
std::vector<std::string> RedTexts(const std::vector<Element>& elements) {
  std::vector<std::string> red;
  for (std::size_t i = 0; i < elements.size(); ++i) {
    if (elements[i].name == "text" &&
        EffectiveFill(elements, static_cast<int>(i)) == kRed) {
      red.push_back(elements[i].text);
    }
  }
  return red;
}

bool Contains(const std::vector<std::string>& texts, const std::string& s) {
  for (const std::string& t : texts) {
    if (t.find(s) != std::string::npos) return true;
  }
  return false;
}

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

// --- Data ---------------------------------------------------------------

// Five circles at two depths and two head orientations: 20 groups, every
// unknown of the linear model determined.
sim::ScanPlan SmallPlan() {
  sim::ScanPlan plan;
  plan.points_per_circle = 24;
  plan.latitude_elevations_deg = {30.0, 60.0};
  plan.depths_mm = {0.05, 0.3};
  plan.friction_ratio = 0.2;
  return plan;
}

sim::Truth SmallTruth() {
  sim::Truth truth;
  truth.sphere_center = Eigen::Vector3d(250.0, -120.0, -380.0);
  truth.machine_from_probe << 1.01, 0.02, -0.01, -0.015, 0.99, 0.03, 0.01,
      -0.02, 1.005;
  truth.offset_in_machine.push_back(Eigen::Vector3d(12.0, -3.0, 40.0));
  return truth;
}

Dataset Simulated(std::uint64_t seed, double noise_mm) {
  sim::ErrorModel errors;
  errors.seed = seed;
  errors.scale_noise_mm = noise_mm;
  Dataset data;
  const Status status = sim::Simulate(SmallTruth(), SmallPlan(), errors, &data);
  EXPECT_TRUE(status.ok()) << status.message();
  return data;
}

CalibrationResult CalibrateOrFail(const Dataset& data) {
  CalibrationOptions options;
  options.sphere_radius = SmallTruth().sphere_radius;
  CalibrationResult result;
  const Status status = Calibrate(data, options, &result);
  EXPECT_TRUE(status.ok()) << status.message();
  return result;
}

std::set<int> GroupIds(const Dataset& data) {
  return std::set<int>(data.group.begin(), data.group.end());
}

// --- The report -----------------------------------------------------------

TEST(CalibrationReportSvgTest, WellFormedSelfContainedOneTracePerGroup) {
  const Dataset data = Simulated(3, 0.5e-3);
  const CalibrationResult result = CalibrateOrFail(data);
  ASSERT_TRUE(result.determined);
  const std::string svg = CalibrationReportSvg(data, result, "scan.csv");
  const std::vector<Element> elements = ParseOrFail(svg);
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
  EXPECT_EQ(RedTexts(elements), std::vector<std::string>{});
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
      ParseOrFail(CalibrationReportSvg(data, result));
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
  const std::vector<std::string> red = RedTexts(elements);
  EXPECT_TRUE(Contains(red, "outlier (2)"));
  char value[32];
  std::snprintf(value, sizeof value, "%.3g", result.point_residuals[77] * 1e3);
  EXPECT_TRUE(Contains(red, value)) << value;
}

TEST(CalibrationReportSvgTest, UndeterminedQuantitiesInRed) {
  const Dataset data = Simulated(3, 0.5e-3);
  CalibrationResult result = CalibrateOrFail(data);
  result.determined = false;
  result.undetermined.push_back({"matrix[0][1]", "sd 4.27 um exceeds 1 um"});
  result.undetermined.push_back({"tip_radius", "rank-deficient direction"});
  result.undetermined.push_back({"offsets[1][2]", "sd 2 um exceeds 1 um"});
  const std::vector<Element> elements =
      ParseOrFail(CalibrationReportSvg(data, result));
  const std::vector<std::string> red = RedTexts(elements);
  char buffer[64];
  // The quantities' values in the table...
  std::snprintf(buffer, sizeof buffer, "%.8f", result.machine_from_probe(0, 1));
  EXPECT_TRUE(Contains(red, buffer)) << buffer;
  std::snprintf(buffer, sizeof buffer, "%.6f", result.tip_radius);
  EXPECT_TRUE(Contains(red, buffer)) << buffer;
  std::snprintf(buffer, sizeof buffer, "%.6f", result.offsets[1](2));
  EXPECT_TRUE(Contains(red, buffer)) << buffer;
  // ...and not a determined one beside them.
  std::snprintf(buffer, sizeof buffer, "%.8f", result.machine_from_probe(0, 0));
  EXPECT_FALSE(Contains(red, buffer)) << buffer;
  // The list with the reasons, and "determined NO".
  for (const char* s :
       {"matrix[0][1]", "tip_radius", "offsets[1][2]",
        "rank-deficient direction", "NOT DETERMINED by these", "NO"}) {
    EXPECT_TRUE(Contains(red, s)) << s;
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

TEST(CalibrationReportSvgTest, TitleIsEscaped) {
  const Dataset data = Simulated(3, 0.5e-3);
  const CalibrationResult result = CalibrateOrFail(data);
  const std::string title = "a<b>&\"c'.csv";
  const std::vector<Element> elements =
      ParseOrFail(CalibrationReportSvg(data, result, title));
  bool found = false;
  for (const Element& e : elements) found |= e.text == title;
  EXPECT_TRUE(found);
}

TEST(CalibrationReportSvgTest, WithoutResidualsOnlyTheHeader) {
  const Dataset data = Simulated(3, 0.5e-3);
  CalibrationResult result = CalibrateOrFail(data);
  result.point_residuals.clear();
  const std::vector<Element> elements =
      ParseOrFail(CalibrationReportSvg(data, result));
  for (const Element& e : elements) EXPECT_NE(Attribute(e, "class"), "trace");
  EXPECT_TRUE(Contains(RedTexts(elements), "no plots"));
  // An empty dataset too.
  ParseOrFail(CalibrationReportSvg(Dataset(), CalibrationResult()));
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
  cal.sphere_radius = 25.0;
  cal.tip_radius = 0.0;
  ASSERT_TRUE(EvaluateCalibration(data, CalibrationOptions(), &cal).ok());
  const std::string svg = CalibrationReportSvg(data, cal);
  const std::vector<Element> elements = ParseOrFail(svg);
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
