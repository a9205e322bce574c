#include "probecal/io/points_csv.h"

#include <gtest/gtest.h>

#include <ostream>
#include <string>
#include <vector>

#include "csv_test_support.h"
#include "probecal/io/atomic_file.h"

namespace probecal {
namespace {

using Points = std::vector<Eigen::Vector3d>;

// The points the parser must leave alone when it fails.
Points Sentinel() { return {Eigen::Vector3d(9, 8, 7)}; }

// --- Bad input: each case gives its whole message. ---------------------------

struct BadCase {
  const char* name;
  std::string text;
  const char* message;  // After "in.csv:".
};

std::vector<BadCase> BadCases() {
  using std::string;
  return {
      // Header.
      {"EmptyFile", "",
       "1:1: empty file; expected a header row naming the columns x, y, z"},
      {"OnlyComments", "# a\n\n  # b\n",
       "4:1: only comments and blank lines; expected a header row naming the "
       "columns x, y, z"},
      {"UnknownColumn", "x,y,w\n",
       "1:5: unknown column 'w' in the header; a point file has the columns "
       "x, y, z"},
      {"DatasetFile", "sx,sy,sz,px,py,pz\n1,2,3,4,5,6\n",
       "1:1: unknown column 'sx' in the header; a point file has the columns "
       "x, y, z"},
      {"NoHeaderRow", "1,2,3\n",
       "1:1: unknown column '1' in the header; a point file has the columns "
       "x, y, z (is the header row missing?)"},
      {"EmptyColumnName", "x, ,z\n",
       "1:3: empty column name in the header; a point file has the columns "
       "x, y, z"},
      {"DuplicatedColumn", "x,y,X\n",
       "1:5: duplicated column 'X' (first at column 1)"},
      {"TooManyColumns", "x,y,z,\n",
       "1:7: too many columns in the header; a point file has the columns x, "
       "y, z"},
      {"MissingColumns", "z\n1\n",
       "1:1: header lacks column(s) x, y; a point file has the columns x, y, "
       "z"},
      // Rows.
      {"HeaderOnly", "x,y,z\n", "2:1: no data rows after the header on line 1"},
      {"HeaderOnlyNoNewline", "x,y,z",
       "1:6: no data rows after the header on line 1"},
      {"TooFewFields", "x,y,z\n1,2\n",
       "2:4: too few fields: expected 3 (x, y, z) as in the header on line 1, "
       "found 2"},
      // The count is checked before the values.
      {"TooFewFieldsBadValue", "x,y,z\nabc\n",
       "2:4: too few fields: expected 3 (x, y, z) as in the header on line 1, "
       "found 1"},
      {"TooManyFields", "x,y,z\n1,2,abc,4,5\n",
       "2:9: too many fields: expected 3 (x, y, z) as in the header on line 1, "
       "found 5"},
      {"EmptyField", "x,y,z\n1, ,3\n",
       "2:3: empty field in column y; expected a number"},
      {"NotANumber", "y,z,x\n1,2,3.3.3\n",
       "2:5: expected a number in column x, got '3.3.3'"},
      {"NonFinite", "x,y,z\n1,2,-inf\n",
       "2:5: non-finite value '-inf' in column z; expected a finite number"},
      {"Overflow", "x,y,z\n1e400,2,3\n",
       "2:1: number '1e400' in column x is out of the range of a double"},
      // Not text: the byte's code, not its name.
      {"ControlByte", "x,y,z\n1,2,3\x01\n",
       "2:6: not a text file: control byte 0x01"},
      {"DeleteInComment", "# \x7f\nx,y,z\n",
       "1:3: not a text file: control byte 0x7F"},
      {"StrayCarriageReturn", "x,y,z\n1,2\r,3\n",
       "2:4: carriage return inside a line; expected LF or CRLF line "
       "endings"},
      // Columns count characters.
      {"Utf8", "x,y,z\n1,\xC3\xA9\xC3\xA9,3\n",
       "2:3: expected a number in column y, got '\xC3\xA9\xC3\xA9'"},
  };
}

void PrintTo(const BadCase& c, std::ostream* os) { *os << c.name; }

class PointsBadInputTest : public ::testing::TestWithParam<BadCase> {};

TEST_P(PointsBadInputTest, ReportsFileLineColumnAndLeavesOutputAlone) {
  const BadCase& c = GetParam();
  Points points = Sentinel();
  const Status status = ParsePointsCsv(c.text, "in.csv", &points);
  EXPECT_EQ(status.code(), StatusCode::kParseError);
  EXPECT_EQ(status.message(), std::string("in.csv:") + c.message);
  EXPECT_EQ(points, Sentinel());
}

INSTANTIATE_TEST_SUITE_P(PointsCsv, PointsBadInputTest,
                         ::testing::ValuesIn(BadCases()),
                         [](const ::testing::TestParamInfo<BadCase>& info) {
                           return std::string(info.param.name);
                         });

// --- Good input. -------------------------------------------------------------

TEST(ParsePointsCsvTest, ColumnsInAnyOrderAndCase) {
  Points points = Sentinel();
  const Status status = ParsePointsCsv(
      "\xEF\xBB\xBF# scan\r\n Z ,x,\tY\r\n\r\n3,1,2\r\n  # more\n+6 , -4e1,5\n",
      "in.csv", &points);
  ASSERT_TRUE(status.ok()) << status.message();
  // Replaced, not appended to.
  EXPECT_EQ(points, (Points{{1, 2, 3}, {-40, 5, 6}}));
}

// No line limit: the format is read whole (callers check the file first).
TEST(ParsePointsCsvTest, NoLineLimit) {
  const std::string comment = "# " + std::string(2 << 20, 'c');
  Points points;
  const Status status =
      ParsePointsCsv("x,y,z\n" + comment + "\n1,2,3\n", "in.csv", &points);
  ASSERT_TRUE(status.ok()) << status.message();
  EXPECT_EQ(points.size(), 1u);
}

TEST(ParsePointsCsvTest, NullOutputIsInvalidArgument) {
  EXPECT_EQ(ParsePointsCsv("x,y,z\n1,2,3\n", "in.csv", nullptr).code(),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(ReadPointsCsv("in.csv", nullptr).code(),
            StatusCode::kInvalidArgument);
}

TEST(ReadPointsCsvTest, ReadsAFileAndNamesItInErrors) {
  const test::TempDir temp;
  const std::string& dir = temp.path();
  const std::string path = dir + "/p.csv";
  ASSERT_TRUE(WriteFileAtomically(path, "x,y,z\n1,2,3\n4,5,6").ok());
  Points points;
  Status status = ReadPointsCsv(path, &points);
  ASSERT_TRUE(status.ok()) << status.message();
  EXPECT_EQ(points, (Points{{1, 2, 3}, {4, 5, 6}}));
  ASSERT_TRUE(WriteFileAtomically(path, "x,y,z\n1,2,q\n").ok());
  status = ReadPointsCsv(path, &points);
  EXPECT_EQ(status.message(),
            path + ":2:5: expected a number in column z, got 'q'");
  EXPECT_EQ(ReadPointsCsv(dir + "/none.csv", &points).code(),
            StatusCode::kIoError);
  EXPECT_EQ(points, (Points{{1, 2, 3}, {4, 5, 6}}));
}

}  // namespace
}  // namespace probecal
