#include "probecal/io/csv.h"

#include <gtest/gtest.h>
#include <time.h>
#include <sys/stat.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <limits>
#include <ostream>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "csv_test_support.h"
#include "probecal/io/atomic_file.h"

namespace probecal {
namespace {

// The lines of `lines`, point by point.
std::vector<std::size_t> AllLines(const DatasetLines& lines) {
  std::vector<std::size_t> all;
  for (std::size_t i = 0; i < lines.size(); ++i) all.push_back(lines[i]);
  return all;
}

using test::Pieces;
using test::TempDir;

namespace fs = std::filesystem;

constexpr char kHeader[] = "sx,sy,sz,px,py,pz\n";
constexpr char kHeaderIds[] = "sx,sy,sz,px,py,pz,group,orientation\n";

// A dataset the parser must leave alone when it fails.
Dataset Sentinel() {
  Dataset dataset;
  dataset.Add({9, 9, 9}, {8, 8, 8}, 7, 6);
  return dataset;
}

bool SameContent(const Dataset& a, const Dataset& b) {
  return a.scale_in_machine == b.scale_in_machine &&
         a.deflection_in_probe == b.deflection_in_probe && a.group == b.group &&
         a.orientation == b.orientation;
}

// --- Bad input: each case names where the error is and what it says. ------

struct BadCase {
  const char* name;
  std::string text;
  int line;
  int column;
  const char* message;  // A substring of the message after "FILE:LINE:COL: ".
};

std::string H(const std::string& rows) { return kHeader + rows; }
std::string HI(const std::string& rows) { return kHeaderIds + rows; }

std::vector<BadCase> BadCases() {
  using std::string;
  return {
      // Header.
      {"MissingRequiredColumn", "sx,sy,sz,px,py\n1,2,3,4,5\n", 1, 1,
       "lacks required column(s) pz"},
      {"MissingSeveralColumns", "py,sx,group\n1,2,3\n", 1, 1,
       "lacks required column(s) sy, sz, px, pz"},
      {"DuplicatedColumn", "sx,sy,sz,px,py,pz, sx\n", 1, 20,
       "duplicated column 'sx' (first at column 1)"},
      {"DuplicatedOptionalColumn", "group,sx,sy,sz,px,py,pz,group\n", 1, 25,
       "duplicated column 'group' (first at column 1)"},
      {"UnknownColumn", "sx,sy,sz,px,py,pz,temp\n1,2,3,4,5,6,7\n", 1, 19,
       "unknown column 'temp'; expected one of sx, sy, sz, px, py, pz, group, "
       "orientation"},
      {"UpperCaseColumn", "SX,sy,sz,px,py,pz\n", 1, 1,
       "unknown column 'SX'; expected one of sx, sy, sz, px, py, pz, group, "
       "orientation (column names are lower case)"},
      {"NoHeaderRow", "1,2,3,4,5,6\n", 1, 1,
       "unknown column '1'; expected one of sx, sy, sz, px, py, pz, group, "
       "orientation (is the header row missing?)"},
      {"EmptyColumnName", "sx,sy,,sz,px,py,pz\n", 1, 7, "empty column name"},
      {"BlankColumnName", "sx,sy, \t ,sz,px,py,pz\n", 1, 7,
       "empty column name"},
      {"TrailingCommaInHeader", "sx,sy,sz,px,py,pz,\n", 1, 19,
       "empty column name"},
      // Field counts.
      {"TooFewFields", H("1,2,3,4,5\n"), 2, 10,
       "too few fields: expected 6 as in the header on line 1, found 5"},
      {"TooManyFields", H("1,2,3,4,5,6,7,8\n"), 2, 13,
       "too many fields: expected 6 as in the header on line 1, found 8"},
      {"TrailingCommaInRow", H("1,2,3,4,5,6,\n"), 2, 13,
       "too many fields: expected 6 as in the header on line 1, found 7"},
      // Doubles.
      {"NonNumeric", H("1,2,abc,4,5,6\n"), 2, 5,
       "expected a number in column sz, got 'abc'"},
      {"TrailingGarbage", H("1,2,3,1.5x,5,6\n"), 2, 7,
       "expected a number in column px, got '1.5x'"},
      {"InnerSpace", H("1,2,3,4,5 5,6\n"), 2, 9,
       "expected a number in column py, got '5 5'"},
      {"PlusMinus", H("+-1,2,3,4,5,6\n"), 2, 1,
       "expected a number in column sx, got '+-1'"},
      {"HexNumber", H("0x10,2,3,4,5,6\n"), 2, 1,
       "expected a number in column sx, got '0x10'"},
      {"QuotedNumber", H("\"1\",2,3,4,5,6\n"), 2, 1,
       "expected a number in column sx, got '\"1\"'"},
      {"EmptyField", H("1,2,,4,5,6\n"), 2, 5,
       "empty field in column sz; expected a number"},
      {"BlankField", H("1,2, \t ,4,5,6\n"), 2, 5,
       "empty field in column sz; expected a number"},
      {"EmptyLastField", H("1,2,3,4,5,\n"), 2, 11, "empty field in column pz"},
      {"NaN", H("1,2,3,4,NaN,6\n"), 2, 9,
       "non-finite value 'NaN' in column py; expected a finite number"},
      {"LowerCaseNan", H("1,2,3,4,5,nan\n"), 2, 11,
       "non-finite value 'nan' in column pz"},
      {"NanWithPayload", H("1,2,3,4,5,nan(1)\n"), 2, 11,
       "non-finite value 'nan(1)'"},
      {"Inf", H("Inf,2,3,4,5,6\n"), 2, 1, "non-finite value 'Inf'"},
      {"LowerCaseInf", H("1,inf,3,4,5,6\n"), 2, 3, "non-finite value 'inf'"},
      {"NegativeInfinity", H("1,2,-infinity,4,5,6\n"), 2, 5,
       "non-finite value '-infinity'"},
      {"Overflow", H("1,2,3,1e999,5,6\n"), 2, 7,
       "number '1e999' in column px is out of the range of a double"},
      {"NegativeOverflow", H("1,2,3,4,5,-1e999\n"), 2, 11,
       "number '-1e999' in column pz is out of the range of a double"},
      {"Underflow", H("1,2,3,4,1e-400,6\n"), 2, 9,
       "number '1e-400' in column py is out of the range of a double"},
      // Integer ids.
      {"NegativeGroup", HI("1,2,3,4,5,6,-1,0\n"), 2, 13,
       "negative value '-1' in column group; expected a non-negative integer"},
      {"NonIntegerGroup", HI("1,2,3,4,5,6,1.5,0\n"), 2, 13,
       "expected a non-negative integer in column group, got '1.5'"},
      {"NonNumericGroup", HI("1,2,3,4,5,6,a,0\n"), 2, 13,
       "expected a non-negative integer in column group, got 'a'"},
      {"EmptyGroup", HI("1,2,3,4,5,6,,0\n"), 2, 13,
       "empty field in column group; expected a non-negative integer"},
      {"GroupOverflow", HI("1,2,3,4,5,6,2147483648,0\n"), 2, 13,
       "integer '2147483648' in column group is out of range (at most "
       "2147483647)"},
      {"GroupHugeOverflow", HI("1,2,3,4,5,6,99999999999999999999,0\n"), 2, 13,
       "integer '99999999999999999999' in column group is out of range"},
      {"GroupNegativeOverflow", HI("1,2,3,4,5,6,-2147483649,0\n"), 2, 13,
       "negative value '-2147483649' in column group; expected a "
       "non-negative integer"},
      {"NegativeOrientation", HI("1,2,3,4,5,6,0,-2\n"), 2, 15,
       "negative value '-2' in column orientation; expected a non-negative "
       "integer"},
      {"NonIntegerOrientation", HI("1,2,3,4,5,6,0,2.0\n"), 2, 15,
       "expected a non-negative integer in column orientation, got '2.0'"},
      {"OrientationExponent", HI("1,2,3,4,5,6,0,1e3\n"), 2, 15,
       "expected a non-negative integer in column orientation, got '1e3'"},
      {"OrientationTooLarge", HI("1,2,3,4,5,6,0,1024\n"), 2, 15,
       "orientation 1024 is out of range: head orientations are numbered 0 "
       "to 1023"},
      // No data.
      {"EmptyFile", "", 1, 1,
       "empty file; expected a header row naming the columns (sx, sy, sz, px, "
       "py, pz, group, orientation)"},
      {"HeaderOnly", "sx,sy,sz,px,py,pz\n", 2, 1,
       "no data rows after the header on line 1"},
      {"HeaderOnlyNoNewline", "sx,sy,sz,px,py,pz", 1, 18,
       "no data rows after the header on line 1"},
      {"HeaderThenComments", "# c\nsx,sy,sz,px,py,pz\r\n# none\r\n\r\n", 5, 1,
       "no data rows after the header on line 2"},
      {"OnlyComments", "# probecal\n\n# nothing here\n", 4, 1,
       "only comments and blank lines; expected a header row"},
      {"OnlyBlankLines", "\n \t\n\r\n", 4, 1, "only comments and blank lines"},
      // Not text.
      {"NulByte", H(string("1,2,\0,4,5,6\n", 12)), 2, 5,
       "not a text file: control byte 0x00 (NUL)"},
      {"NulInHeader", string("sx,s\0y", 6), 1, 5,
       "not a text file: control byte 0x00 (NUL)"},
      {"ControlByteInComment", "# ok\n# bad \x01 byte\n" + H("1,2,3,4,5,6\n"),
       2, 7, "not a text file: control byte 0x01 (SOH)"},
      {"EscapeByte", H("1,2,3\x1b,4,5,6\n"), 2, 6, "control byte 0x1B (ESC)"},
      {"DeleteByte", H("1,2,3,4,5,6\x7f\n"), 2, 12, "control byte 0x7F (DEL)"},
      {"FormFeed", H("\f\n"), 2, 1, "control byte 0x0C (FF)"},
      {"StrayCarriageReturn", H("1,2\r,3,4,5,6\n"), 2, 4,
       "carriage return inside a line; expected LF or CRLF line endings"},
      {"CarriageReturnLineEndings", "sx,sy,sz,px,py,pz\r1,2,3,4,5,6\r", 1, 18,
       "carriage return inside a line"},
      // Line numbers count comments, blank lines and CRLF lines.
      {"ErrorAfterCommentsCrlf",
       "# a\r\n\r\nsx,sy,sz,px,py,pz\r\n1,2,3,4,5,6\r\n# b\r\n1,2,3,4,5,x\r\n",
       6, 11, "expected a number in column pz, got 'x'"},
  };
}

// Shows the case's name, not its bytes, in test listings.
void PrintTo(const BadCase& c, std::ostream* os) { *os << c.name; }

class BadInputTest : public ::testing::TestWithParam<BadCase> {};

TEST_P(BadInputTest, ReportsFileLineColumnAndLeavesOutputAlone) {
  const BadCase& c = GetParam();
  Dataset dataset = Sentinel();
  const Status status = ParseDatasetCsv(c.text, "in.csv", &dataset);
  ASSERT_FALSE(status.ok());
  EXPECT_EQ(status.code(), StatusCode::kParseError) << status.message();
  const std::string prefix = "in.csv:" + std::to_string(c.line) + ":" +
                             std::to_string(c.column) + ": ";
  EXPECT_EQ(status.message().substr(0, prefix.size()), prefix)
      << status.message();
  EXPECT_NE(status.message().find(c.message), std::string::npos)
      << status.message();
  EXPECT_TRUE(SameContent(dataset, Sentinel()));
}

// Read in pieces (as ReadDatasetCsv reads a file), every case gives the same
// message: lines split across reads are put together again.
TEST_P(BadInputTest, StreamedInPiecesGivesTheSameMessage) {
  const BadCase& c = GetParam();
  Dataset whole;
  const Status expected = ParseDatasetCsv(c.text, "in.csv", &whole);
  for (const std::size_t piece : {std::size_t{1}, std::size_t{7}}) {
    Dataset dataset = Sentinel();
    const Status status =
        ReadDatasetCsvStream(Pieces(c.text, piece), "in.csv", &dataset);
    EXPECT_EQ(status.message(), expected.message()) << "pieces of " << piece;
    EXPECT_TRUE(SameContent(dataset, Sentinel()));
  }
}

INSTANTIATE_TEST_SUITE_P(Csv, BadInputTest, ::testing::ValuesIn(BadCases()),
                         [](const ::testing::TestParamInfo<BadCase>& info) {
                           return std::string(info.param.name);
                         });

// An error after many good rows still leaves the output alone.
TEST(ParseDatasetCsvTest, LateErrorLeavesOutputAlone) {
  std::string text = kHeader;
  for (int i = 0; i < 1000; ++i) text += "1,2,3,4,5,6\n";
  text += "1,2,3,4,5\n";
  Dataset dataset = Sentinel();
  const Status status = ParseDatasetCsv(text, "late.csv", &dataset);
  EXPECT_EQ(status.code(), StatusCode::kParseError);
  EXPECT_EQ(status.message().rfind("late.csv:1002:10: too few fields", 0), 0u)
      << status.message();
  EXPECT_TRUE(SameContent(dataset, Sentinel()));
}

TEST(ParseDatasetCsvTest, LongFieldIsShortenedInMessage) {
  const std::string junk(200, 'x');
  Dataset dataset;
  const Status status =
      ParseDatasetCsv(H(junk + ",2,3,4,5,6\n"), "long.csv", &dataset);
  EXPECT_EQ(status.code(), StatusCode::kParseError);
  EXPECT_LT(status.message().size(), 150u) << status.message();
  EXPECT_NE(status.message().find("xxx...'"), std::string::npos);
}

TEST(ParseDatasetCsvTest, NullOutputIsInvalidArgument) {
  EXPECT_EQ(ParseDatasetCsv(H("1,2,3,4,5,6\n"), "x", nullptr).code(),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(ReadDatasetCsv("x", nullptr).code(), StatusCode::kInvalidArgument);
}

// --- Good input. ------------------------------------------------------------

TEST(ParseDatasetCsvTest, MinimalFileDefaultsIds) {
  Dataset dataset = Sentinel();
  ASSERT_TRUE(ParseDatasetCsv(H("1,2,3,0.1,-0.2,0.3\n-4.5,5e2,6E-3,0,-0,1\n"),
                              "m.csv", &dataset)
                  .ok());
  ASSERT_EQ(dataset.size(), 2u);  // Replaced, not appended to.
  EXPECT_EQ(dataset.scale_in_machine[0], Eigen::Vector3d(1, 2, 3));
  EXPECT_EQ(dataset.deflection_in_probe[0], Eigen::Vector3d(0.1, -0.2, 0.3));
  EXPECT_EQ(dataset.scale_in_machine[1], Eigen::Vector3d(-4.5, 500, 0.006));
  EXPECT_EQ(dataset.deflection_in_probe[1], Eigen::Vector3d(0, 0, 1));
  EXPECT_TRUE(std::signbit(dataset.deflection_in_probe[1].y()));
  EXPECT_EQ(dataset.group, (std::vector<int>{0, 0}));
  EXPECT_EQ(dataset.orientation, (std::vector<int>{0, 0}));
}

TEST(ParseDatasetCsvTest, ColumnsInAnyOrderCommentsCrlfAndBlanks) {
  const std::string text =
      "\xEF\xBB\xBF# exported by a spreadsheet, with a BOM\r\n"
      "\r\n"
      "  # indented comment\r\n"
      " orientation ,\tpz, py,px ,group,sz,sy,sx\r\n"
      "1, 6 ,5,4,\t2\t,3,2,1\r\n"
      "\r\n"
      "# between rows\r\n"
      "0,+0.5,-.25,1.,7,3.5,+2,1e1";  // No final newline.
  Dataset dataset;
  const Status status = ParseDatasetCsv(text, "any.csv", &dataset);
  ASSERT_TRUE(status.ok()) << status.message();
  ASSERT_EQ(dataset.size(), 2u);
  EXPECT_EQ(dataset.scale_in_machine[0], Eigen::Vector3d(1, 2, 3));
  EXPECT_EQ(dataset.deflection_in_probe[0], Eigen::Vector3d(4, 5, 6));
  EXPECT_EQ(dataset.scale_in_machine[1], Eigen::Vector3d(10, 2, 3.5));
  EXPECT_EQ(dataset.deflection_in_probe[1], Eigen::Vector3d(1, -0.25, 0.5));
  EXPECT_EQ(dataset.group, (std::vector<int>{2, 7}));
  EXPECT_EQ(dataset.orientation, (std::vector<int>{1, 0}));
}

TEST(ParseDatasetCsvTest, LineNumbersCountCommentsAndBlankLines) {
  const std::string text =
      "# comment\r\n"
      "sx,sy,sz,px,py,pz\r\n"
      "1,2,3,4,5,6\r\n"
      "\r\n"
      "# between rows\n"
      "7,8,9,1,2,3\n"
      "4,5,6,7,8,9";  // No final newline.
  Dataset dataset;
  DatasetLines lines;
  lines.Append(99);
  const Status status =
      ParseDatasetCsv(text, "any.csv", &dataset, CsvReadLimits(), &lines);
  ASSERT_TRUE(status.ok()) << status.message();
  ASSERT_EQ(dataset.size(), 3u);
  EXPECT_EQ(AllLines(lines), (std::vector<std::size_t>{3, 6, 7}));
}

TEST(DatasetLinesTest, RunsOfConsecutiveLines) {
  DatasetLines lines;
  EXPECT_TRUE(lines.empty());
  const std::vector<std::size_t> given = {2, 3, 4, 7, 8, 20, 22, 23, 24, 25};
  for (const std::size_t line : given) lines.Append(line);
  EXPECT_EQ(lines.size(), given.size());
  EXPECT_EQ(AllLines(lines), given);
}

TEST(ParseDatasetCsvTest, LineNumbersLeftAloneOnError) {
  Dataset dataset = Sentinel();
  DatasetLines lines;
  lines.Append(99);
  const Status status =
      ParseDatasetCsv("sx,sy,sz,px,py,pz\n1,2,3,4,5,6\n1,2,x,4,5,6\n",
                      "bad.csv", &dataset, CsvReadLimits(), &lines);
  EXPECT_EQ(status.code(), StatusCode::kParseError);
  EXPECT_EQ(AllLines(lines), (std::vector<std::size_t>{99}));
  EXPECT_TRUE(SameContent(dataset, Sentinel()));
}

TEST(ParseDatasetCsvTest, OnlyGroupColumn) {
  Dataset dataset;
  ASSERT_TRUE(ParseDatasetCsv("group,sx,sy,sz,px,py,pz\n2147483647,1,2,3,4,5,6",
                              "g.csv", &dataset)
                  .ok());
  EXPECT_EQ(dataset.group, (std::vector<int>{2147483647}));
  EXPECT_EQ(dataset.orientation, (std::vector<int>{0}));
}

TEST(ReadDatasetCsvTest, ReadsDataFile) {
  const std::string path =
      std::string(PROBECAL_SOURCE_DIR) + "/tests/data/csv/two_orientations.csv";
  Dataset dataset;
  DatasetLines lines;
  const Status status =
      ReadDatasetCsv(path, &dataset, CsvReadLimits(), &lines);
  ASSERT_TRUE(status.ok()) << status.message();
  ASSERT_EQ(dataset.size(), 4u);
  EXPECT_EQ(AllLines(lines), (std::vector<std::size_t>{3, 4, 6, 7}));
  EXPECT_EQ(dataset.scale_in_machine[3], Eigen::Vector3d(100, 200.5, -30.25));
  EXPECT_EQ(dataset.deflection_in_probe[3], Eigen::Vector3d(0, 0, -0.3));
  EXPECT_EQ(dataset.group, (std::vector<int>{0, 0, 1, 1}));
  EXPECT_EQ(dataset.orientation, (std::vector<int>{0, 0, 1, 1}));
}

TEST(ReadDatasetCsvTest, BadDataFileNamesThePath) {
  const std::string path =
      std::string(PROBECAL_SOURCE_DIR) + "/tests/data/csv/bad_group.csv";
  Dataset dataset = Sentinel();
  const Status status = ReadDatasetCsv(path, &dataset);
  EXPECT_EQ(status.code(), StatusCode::kParseError);
  EXPECT_EQ(status.message().rfind(path + ":4:15: negative value '-3'", 0), 0u)
      << status.message();
  EXPECT_TRUE(SameContent(dataset, Sentinel()));
}

TEST(ReadDatasetCsvTest, MissingFileIsIoErrorNamingThePath) {
  TempDir dir;
  const std::string path = dir.path() + "/no_such_file.csv";
  Dataset dataset = Sentinel();
  const Status status = ReadDatasetCsv(path, &dataset);
  EXPECT_EQ(status.code(), StatusCode::kIoError);
  EXPECT_NE(status.message().find(path), std::string::npos) << status.message();
  EXPECT_NE(status.message().find("No such file"), std::string::npos)
      << status.message();
  EXPECT_TRUE(SameContent(dataset, Sentinel()));
}

TEST(ReadDatasetCsvTest, DirectoryIsIoError) {
  TempDir dir;
  Dataset dataset = Sentinel();
  const Status status = ReadDatasetCsv(dir.path(), &dataset);
  EXPECT_EQ(status.code(), StatusCode::kIoError);
  EXPECT_NE(status.message().find(dir.path()), std::string::npos);
  EXPECT_TRUE(SameContent(dataset, Sentinel()));
}

// --- Formatting and the round trip. -----------------------------------------

TEST(FormatDatasetCsvTest, ShortestForm) {
  Dataset dataset;
  EXPECT_EQ(FormatDatasetCsv(dataset), "sx,sy,sz,px,py,pz,group,orientation\n");
  dataset.Add({1.5, -2, 0.1}, {0, -0.0, 1e-300}, 3, 12);
  dataset.Add({1e21, 123456.789, -5e-324}, {0.3, 2.5e-5, 1}, 0, 0);
  EXPECT_EQ(FormatDatasetCsv(dataset),
            "sx,sy,sz,px,py,pz,group,orientation\n"
            "1.5,-2,0.1,0,-0,1e-300,3,12\n"
            "1e+21,123456.789,-5e-324,0.3,2.5e-05,1,0,0\n");
}

bool SameBits(double a, double b) { return std::memcmp(&a, &b, 8) == 0; }

TEST(FormatDatasetCsvTest, RoundTripKeepsEveryBit) {
  std::mt19937_64 rng(42);
  std::uniform_int_distribution<int> id(0, std::numeric_limits<int>::max());
  std::uniform_int_distribution<int> orientation_id(0, kMaxOrientationId);
  // Random bit patterns cover every exponent, subnormals and both signs.
  auto random_double = [&rng] {
    while (true) {
      const std::uint64_t bits = rng();
      double value;
      std::memcpy(&value, &bits, sizeof(value));
      if (std::isfinite(value)) return value;
    }
  };
  std::normal_distribution<double> normal(0.0, 100.0);
  const double specials[] = {0.0,
                             -0.0,
                             std::numeric_limits<double>::denorm_min(),
                             -std::numeric_limits<double>::denorm_min(),
                             std::numeric_limits<double>::min(),
                             std::nextafter(std::numeric_limits<double>::min(),
                                            0.0),  // Largest subnormal.
                             std::numeric_limits<double>::max(),
                             -std::numeric_limits<double>::max(),
                             std::numeric_limits<double>::epsilon(),
                             0.1,
                             1.0 / 3.0,
                             -123456.789e-3};
  Dataset dataset;
  for (const double s : specials) dataset.Add({s, -s, s}, {s, s, -s}, 0, 0);
  for (int i = 0; i < 5000; ++i) {
    // Half arbitrary bit patterns, half plausible machine readings.
    if (i % 2 == 0) {
      dataset.Add({random_double(), random_double(), random_double()},
                  {random_double(), random_double(), random_double()}, id(rng),
                  orientation_id(rng));
    } else {
      dataset.Add({normal(rng), normal(rng), normal(rng)},
                  {normal(rng) * 1e-3, normal(rng) * 1e-3, normal(rng) * 1e-3},
                  i % 10, i % 3);
    }
  }

  Dataset read;
  const Status status =
      ParseDatasetCsv(FormatDatasetCsv(dataset), "round.csv", &read);
  ASSERT_TRUE(status.ok()) << status.message();
  ASSERT_EQ(read.size(), dataset.size());
  for (std::size_t i = 0; i < dataset.size(); ++i) {
    for (int k = 0; k < 3; ++k) {
      ASSERT_TRUE(
          SameBits(read.scale_in_machine[i][k], dataset.scale_in_machine[i][k]))
          << "point " << i << " axis " << k;
      ASSERT_TRUE(SameBits(read.deflection_in_probe[i][k],
                           dataset.deflection_in_probe[i][k]))
          << "point " << i << " axis " << k;
    }
  }
  EXPECT_EQ(read.group, dataset.group);
  EXPECT_EQ(read.orientation, dataset.orientation);
}

TEST(WriteDatasetCsvTest, WritesAFileThatReadsBack) {
  TempDir dir;
  const std::string path = dir.path() + "/scan.csv";
  Dataset dataset;
  dataset.Add({1, 2, 3}, {0.1, 0.2, 0.3}, 4, 5);
  dataset.Add({-1, -2, -3}, {-0.1, -0.2, -0.3}, 6, 0);
  ASSERT_TRUE(WriteDatasetCsv(path, dataset).ok());
  Dataset read;
  const Status status = ReadDatasetCsv(path, &read);
  ASSERT_TRUE(status.ok()) << status.message();
  EXPECT_TRUE(SameContent(read, dataset));
  EXPECT_EQ(dir.Entries(), (std::set<std::string>{"scan.csv"}));
}

TEST(WriteDatasetCsvTest, RefusesWhatCouldNotBeReadBack) {
  TempDir dir;
  const std::string path = dir.path() + "/bad.csv";
  Dataset nan_point;
  nan_point.Add({1, std::nan(""), 3}, {0, 0, 0});
  EXPECT_EQ(WriteDatasetCsv(path, nan_point).code(),
            StatusCode::kInvalidArgument);
  Dataset negative_id;
  negative_id.Add({1, 2, 3}, {0, 0, 0}, -1, 0);
  EXPECT_EQ(WriteDatasetCsv(path, negative_id).code(),
            StatusCode::kInvalidArgument);
  Dataset ragged;
  ragged.Add({1, 2, 3}, {0, 0, 0});
  ragged.group.push_back(1);
  EXPECT_EQ(WriteDatasetCsv(path, ragged).code(), StatusCode::kInvalidArgument);
  EXPECT_TRUE(dir.Entries().empty());
}

TEST(WriteDatasetCsvTest, MissingDirectoryLeavesNothing) {
  TempDir dir;
  const std::string path = dir.path() + "/missing/out.csv";
  Dataset dataset;
  dataset.Add({1, 2, 3}, {0, 0, 0});
  EXPECT_EQ(WriteDatasetCsv(path, dataset).code(), StatusCode::kIoError);
  EXPECT_TRUE(dir.Entries().empty());
}

// --- A large file (speed is measured in bench/, not here). ------------------

TEST(ParseDatasetCsvTest, HundredThousandPointsRoundTrip) {
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> scale(-500.0, 500.0);
  std::uniform_real_distribution<double> deflection(-0.5, 0.5);
  // Rounded as a controller logs them: scales to 0.1 um, deflections to 1 nm.
  auto round_to = [](double x, double step) {
    return std::round(x / step) * step;
  };
  Dataset dataset;
  constexpr int kPoints = 100000;
  for (int i = 0; i < kPoints; ++i) {
    dataset.Add(
        {round_to(scale(rng), 1e-4), round_to(scale(rng), 1e-4),
         round_to(scale(rng), 1e-4)},
        {round_to(deflection(rng), 1e-6), round_to(deflection(rng), 1e-6),
         round_to(deflection(rng), 1e-6)},
        i / 1000, i % 4);
  }
  const std::string text = FormatDatasetCsv(dataset);
  Dataset read;
  const Status status = ParseDatasetCsv(text, "big.csv", &read);
  ASSERT_TRUE(status.ok()) << status.message();
  ASSERT_EQ(read.size(), static_cast<std::size_t>(kPoints));
  for (int i = 0; i < kPoints; ++i) {
    ASSERT_EQ(read.scale_in_machine[i], dataset.scale_in_machine[i]) << i;
    ASSERT_EQ(read.deflection_in_probe[i], dataset.deflection_in_probe[i]);
    ASSERT_EQ(read.group[i], dataset.group[i]);
    ASSERT_EQ(read.orientation[i], dataset.orientation[i]);
  }
}

// --- Limits (bounded memory). ------------------------------------------------

// `rows` data rows "1,2,3,4,5,6" after a comment and the header: row i
// (0-based) is on line i + 3.
std::string Rows(int rows) {
  std::string text = std::string("# limits\n") + kHeader;
  for (int i = 0; i < rows; ++i) text += "1,2,3,4,5,6\n";
  return text;
}

TEST(CsvLimitsTest, RowPastMaxPointsIsRefusedNamingLineLimitAndOption) {
  CsvReadLimits limits;
  limits.max_points = 4;
  Dataset dataset = Sentinel();
  Status status = ParseDatasetCsv(Rows(5), "big.csv", &dataset, limits);
  EXPECT_EQ(status.code(), StatusCode::kParseError);
  EXPECT_EQ(status.message().rfind("big.csv:7:1: more than 4 points", 0), 0u)
      << status.message();
  EXPECT_NE(status.message().find("raise it with --max-points N"),
            std::string::npos)
      << status.message();
  EXPECT_TRUE(SameContent(dataset, Sentinel()));
  // Exactly the limit is accepted; comments and blank lines do not count.
  status =
      ParseDatasetCsv(Rows(4) + "\n# end\n\n", "big.csv", &dataset, limits);
  ASSERT_TRUE(status.ok()) << status.message();
  EXPECT_EQ(dataset.size(), 4u);
}

TEST(CsvLimitsTest, MessageNamesTheCallersOption) {
  CsvReadLimits limits;
  limits.max_points = 1;
  limits.max_points_option = "CsvReadLimits::max_points";
  Dataset dataset;
  const Status status = ParseDatasetCsv(Rows(2), "x.csv", &dataset, limits);
  EXPECT_NE(status.message().find("raise it with CsvReadLimits::max_points"),
            std::string::npos)
      << status.message();
}

TEST(CsvLimitsTest, DefaultIsFiveMillionPoints) {
  EXPECT_EQ(CsvReadLimits().max_points, kDefaultMaxPoints);
  EXPECT_EQ(kDefaultMaxPoints, 5'000'000u);
}

TEST(CsvLimitsTest, RowsModeHasTheSameLimit) {
  CsvReadLimits limits;
  limits.max_points = 2;
  DatasetRows rows;
  Status status = ParseDatasetCsvRows(Rows(3), "rows.csv", &rows, limits);
  EXPECT_EQ(status.message().rfind("rows.csv:5:1: more than 2 points", 0), 0u)
      << status.message();
  EXPECT_EQ(rows.size(), 0u);
  status =
      ReadDatasetCsvRowsStream(Pieces(Rows(3), 5), "rows.csv", &rows, limits);
  EXPECT_EQ(status.message().rfind("rows.csv:5:1: more than 2 points", 0), 0u)
      << status.message();
  status = ParseDatasetCsvRows(Rows(2), "rows.csv", &rows, limits);
  ASSERT_TRUE(status.ok()) << status.message();
  EXPECT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows.line, (std::vector<std::size_t>{3, 4}));
}

// A line longer than kMaxCsvLineBytes is refused where it starts, streamed
// or not, comment or row: a file without line breaks is not buffered whole.
TEST(CsvLimitsTest, OverlongLineIsRefused) {
  const std::string comment = "#" + std::string(kMaxCsvLineBytes - 1, 'x');
  // At the limit: accepted.
  Dataset dataset;
  Status status =
      ParseDatasetCsv(H("1,2,3,4,5,6\n" + comment + "\n"), "ok.csv", &dataset);
  ASSERT_TRUE(status.ok()) << status.message();
  const std::string text = H("1,2,3,4,5,6\n" + comment + "x\n1,2,3,4,5,6\n");
  status = ParseDatasetCsv(text, "long.csv", &dataset);
  EXPECT_EQ(status.message().rfind("long.csv:3:1: line longer than 1048576 "
                                   "bytes",
                                   0),
            0u)
      << status.message().substr(0, 200);
  const Status streamed =
      ReadDatasetCsvStream(Pieces(text, 4096), "long.csv", &dataset);
  EXPECT_EQ(streamed.message(), status.message());
  // No line break at all, streamed: refused after kMaxCsvLineBytes + 1.
  std::size_t delivered = 0;
  const std::size_t endless = 64 * kMaxCsvLineBytes;
  auto no_newline = [&delivered, endless](char* buffer, std::size_t capacity,
                                          std::size_t* size) {
    *size = std::min(capacity, endless - delivered);
    std::memset(buffer, 'y', *size);
    delivered += *size;
    return Status::Ok();
  };
  status = ReadDatasetCsvStream(no_newline, "endless.csv", &dataset);
  EXPECT_EQ(status.message().rfind("endless.csv:1:1: line longer than", 0), 0u)
      << status.message().substr(0, 200);
  EXPECT_LT(delivered, 4 * kMaxCsvLineBytes);
}

TEST(CsvLimitsTest, ReaderErrorStopsTheRead) {
  auto failing = [](char*, std::size_t, std::size_t*) {
    return Status::IoError("cannot read 'dev': Input/output error");
  };
  Dataset dataset = Sentinel();
  const Status status = ReadDatasetCsvStream(failing, "dev", &dataset);
  EXPECT_EQ(status.code(), StatusCode::kIoError);
  EXPECT_TRUE(SameContent(dataset, Sentinel()));
}

// A file bigger than the read buffer (1 MiB) reads as the same text parsed
// whole: rows split across reads are put together again.
TEST(ReadDatasetCsvTest, FileOfManyBuffersReadsAsParsedWhole) {
  std::mt19937_64 rng(7);  // Seeded: the same file every run.
  std::uniform_real_distribution<double> value(-500.0, 500.0);
  Dataset dataset;
  for (int i = 0; i < 40000; ++i) {  // ~3.5 MB of text: several buffers.
    dataset.Add({value(rng), value(rng), value(rng)},
                {value(rng), value(rng), value(rng)}, i % 17, i % 3);
  }
  const std::string text = "# many buffers\r\n" + FormatDatasetCsv(dataset);
  ASSERT_GT(text.size(), 3u << 20);
  TempDir dir;
  const std::string path = dir.path() + "/many.csv";
  ASSERT_TRUE(WriteFileAtomically(path, text).ok());
  Dataset read;
  Status status = ReadDatasetCsv(path, &read);
  ASSERT_TRUE(status.ok()) << status.message();
  EXPECT_TRUE(SameContent(read, dataset));
  DatasetRows rows;
  status = ReadDatasetCsvRows(path, &rows);
  ASSERT_TRUE(status.ok()) << status.message();
  EXPECT_TRUE(SameContent(rows.dataset, dataset));
  EXPECT_EQ(rows.line.back(), 40002u);
  // The limit, passed in the middle of the file.
  CsvReadLimits limits;
  limits.max_points = 30000;
  status = ReadDatasetCsv(path, &read, limits);
  EXPECT_EQ(
      status.message().rfind(path + ":30003:1: more than 30000 points", 0), 0u)
      << status.message();
}

TEST(CheckCsvFileLimitsTest, CountsRowsOfAnyCsv) {
  TempDir dir;
  const std::string path = dir.path() + "/points.csv";
  ASSERT_TRUE(WriteFileAtomically(path,
                                  "# points\r\nx,y,z\r\n1,2,3\r\n\r\n4,5,6\r\n"
                                  "  # comment\r\n7,8,9\r\n")
                  .ok());
  CsvReadLimits limits;
  limits.max_points = 3;
  EXPECT_TRUE(CheckCsvFileLimits(path, limits).ok());
  limits.max_points = 2;
  const Status status = CheckCsvFileLimits(path, limits);
  EXPECT_EQ(status.code(), StatusCode::kParseError);
  EXPECT_EQ(status.message().rfind(path + ":7:1: more than 2 points", 0), 0u)
      << status.message();
  // What it does not check is the real reader's to report.
  ASSERT_TRUE(WriteFileAtomically(path, "").ok());
  EXPECT_TRUE(CheckCsvFileLimits(path, limits).ok());
  EXPECT_EQ(CheckCsvFileLimits(dir.path() + "/none.csv", limits).code(),
            StatusCode::kIoError);
}

}  // namespace
}  // namespace probecal
