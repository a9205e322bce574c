#include "io/csv_lines.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstring>
#include <string>
#include <string_view>
#include <vector>

#include "csv_test_support.h"
#include "probecal/io/atomic_file.h"

namespace probecal::internal {
namespace {

using test::Pieces;

// Collects what a CsvLineReader yields: the content lines, "header" first,
// or the error that stopped it.
class LineCollector final : public CsvWindowParser {
 public:
  explicit LineCollector(const CsvLineOptions& options = CsvLineOptions())
      : lines_("in.csv", options) {}

  Status Feed(std::string_view window, bool at_end, std::size_t /*remaining*/,
              std::size_t* consumed) override {
    lines_.StartWindow(window, at_end);
    Status status;
    while (lines_.NextContentLine(&status)) {
      if (!status.ok()) return status;
      seen.push_back(std::to_string(lines_.line_number()) +
                     (lines_.at_header() ? " header " : " row ") +
                     std::string(lines_.line()));
    }
    *consumed = lines_.EndWindow();
    return Status::Ok();
  }
  Status Finish() override {
    if (lines_.header_line() == 0) return lines_.NoHeaderError("a header");
    if (lines_.num_rows() == 0) return lines_.NoRowsError();
    return Status::Ok();
  }

  std::vector<std::string> seen;

 private:
  CsvLineReader lines_;
};

// What parsing `text` whole gives: the lines seen, or the error message.
std::vector<std::string> Lines(const std::string& text,
                               const CsvLineOptions& options = {}) {
  LineCollector collector(options);
  const Status status = ParseCsvText(text, &collector);
  if (!status.ok()) return {status.message()};
  return collector.seen;
}

// The same read in pieces of `piece` bytes.
std::vector<std::string> StreamedLines(const std::string& text,
                                       std::size_t piece,
                                       const CsvLineOptions& options = {}) {
  LineCollector collector(options);
  const Status status = StreamCsv(Pieces(text, piece), 0, &collector);
  if (!status.ok()) return {status.message()};
  return collector.seen;
}

using Seen = std::vector<std::string>;

// --- Lines -------------------------------------------------------------------

TEST(CsvLineReaderTest, DropsBomCrCommentsAndBlankLines) {
  const std::string text =
      "\xEF\xBB\xBF# comment\r\n\r\n  \t\nh,1\r\n  # indented\n1,2\r\n3,4";
  const Seen expected = {"4 header h,1", "6 row 1,2", "7 row 3,4"};
  EXPECT_EQ(Lines(text), expected);
  for (const std::size_t piece : {1, 2, 5, 64}) {
    EXPECT_EQ(StreamedLines(text, piece), expected) << "pieces of " << piece;
  }
}

TEST(CsvLineReaderTest, ByteOrderMarkOnlyOnTheFirstLine) {
  EXPECT_EQ(Lines("\xEF\xBB\xBFh\n1\n"), (Seen{"1 header h", "2 row 1"}));
  // Elsewhere it is text (a mapper refuses it as a name or a number).
  EXPECT_EQ(Lines("h\n\xEF\xBB\xBF" "1\n"),
            (Seen{"1 header h", "2 row \xEF\xBB\xBF" "1"}));
}

TEST(CsvLineReaderTest, ControlBytesNamedOrNot) {
  EXPECT_EQ(Lines("h\n1,\x01\n"),
            Seen{"in.csv:2:3: not a text file: control byte 0x01 (SOH)"});
  EXPECT_EQ(Lines("h\n# \x7f\n"),
            Seen{"in.csv:2:3: not a text file: control byte 0x7F (DEL)"});
  CsvLineOptions unnamed;
  unnamed.name_control_bytes = false;
  EXPECT_EQ(Lines("h\n1,\x01\n", unnamed),
            Seen{"in.csv:2:3: not a text file: control byte 0x01"});
  // Tabs are blanks; a CR is refused inside a line, not before its LF.
  EXPECT_EQ(Lines("h\n\t1\t\r\n"), (Seen{"1 header h", "2 row \t1\t"}));
  EXPECT_EQ(Lines("h\n1\r2\n"),
            Seen{"in.csv:2:2: carriage return inside a line; expected LF or "
                 "CRLF line endings"});
  // Unchecked: the bytes pass.
  CsvLineOptions unchecked;
  unchecked.check_bytes = false;
  EXPECT_EQ(Lines(std::string("h\n1\0\n", 5), unchecked),
            (Seen{"1 header h", std::string("2 row 1\0", 8)}));
}

// The word-at-a-time check finds the first bad byte wherever it is.
TEST(CsvLineReaderTest, FirstControlByteAtEveryPosition) {
  for (std::size_t at = 0; at < 20; ++at) {
    std::string line(20, 'a');
    line[at] = '\x02';
    if (at + 3 < line.size()) line[at + 3] = '\x03';
    EXPECT_EQ(Lines("h\n" + line + "\n"),
              Seen{"in.csv:2:" + std::to_string(at + 1) +
                   ": not a text file: control byte 0x02 (STX)"});
  }
}

TEST(CsvLineReaderTest, ColumnsCountCharactersNotBytes) {
  EXPECT_EQ(Lines("h\n\xC3\xA9\xC3\xA9\x01\n"),
            Seen{"in.csv:2:3: not a text file: control byte 0x01 (SOH)"});
  const std::string_view line = "\xC3\xA9x";
  EXPECT_EQ(CsvColumn(line, line.data() + 2), 2u);
}

TEST(CsvLineReaderTest, LineLimit) {
  CsvLineOptions options;
  options.max_line_bytes = 8;
  // The CR counts, the LF not; the BOM counts.
  EXPECT_EQ(Lines("h\n1234567\r\n", options),
            (Seen{"1 header h", "2 row 1234567"}));
  EXPECT_EQ(Lines("\xEF\xBB\xBFh2345\n1\n", options),
            (Seen{"1 header h2345", "2 row 1"}));
  const std::string message =
      "in.csv:2:1: line longer than 8 bytes; a CSV row is far shorter (is "
      "this a text file with line breaks?)";
  EXPECT_EQ(Lines("h\n12345678\r\n", options), Seen{message});
  EXPECT_EQ(Lines("h\n# 34567890\n", options), Seen{message});
  // Streamed, a line without its LF is refused once it is too long.
  EXPECT_EQ(StreamedLines("h\n" + std::string(100, '1'), 3, options),
            Seen{message});
  // No limit.
  options.max_line_bytes = 0;
  const std::string long_line(3 * kMaxCsvLineBytes, '1');
  EXPECT_EQ(Lines("h\n" + long_line + "\n", options),
            (Seen{"1 header h", "2 row " + long_line}));
}

TEST(CsvLineReaderTest, RowLimitCountsDataRowsOnly) {
  CsvLineOptions options;
  options.max_rows = 2;
  options.max_rows_option = "--max-points";
  EXPECT_EQ(Lines("# c\nh\n1\n\n# c\n2\n", options),
            (Seen{"2 header h", "3 row 1", "6 row 2"}));
  EXPECT_EQ(Lines("h\n1\n2\n3\n", options),
            Seen{"in.csv:4:1: more than 2 points (data rows): the limit that "
                 "keeps a file from exhausting memory (calibrating takes about "
                 "450 bytes a point); raise it with --max-points N if this "
                 "machine has the memory"});
}

TEST(CsvLineReaderTest, OptionsForLimits) {
  CsvReadLimits limits;
  limits.max_points = 7;
  limits.max_points_option = "--n";
  const CsvLineOptions options = CsvLineOptionsFor(limits);
  EXPECT_EQ(options.max_line_bytes, kMaxCsvLineBytes);
  EXPECT_EQ(options.max_rows, 7u);
  EXPECT_EQ(options.max_rows_option, "--n");
  EXPECT_TRUE(options.check_bytes);
  EXPECT_TRUE(options.name_control_bytes);
}

// Errors at the end point just past the last line.
TEST(CsvLineReaderTest, ErrorsAtTheEnd) {
  EXPECT_EQ(Lines(""), Seen{"in.csv:1:1: empty file; expected a header"});
  EXPECT_EQ(Lines("# c\n\n"),
            Seen{"in.csv:3:1: only comments and blank lines; expected a "
                 "header"});
  EXPECT_EQ(Lines("# \xC3\xA9"),
            Seen{"in.csv:1:4: only comments and blank lines; expected a "
                 "header"});
  EXPECT_EQ(Lines("h\r\n"),
            Seen{"in.csv:2:1: no data rows after the header on line 1"});
  EXPECT_EQ(Lines("\nh\n# c"),
            Seen{"in.csv:3:4: no data rows after the header on line 2"});
  for (const std::size_t piece : {1, 3}) {
    EXPECT_EQ(StreamedLines("\nh\n# c", piece),
              Seen{"in.csv:3:4: no data rows after the header on line 2"});
    EXPECT_EQ(StreamedLines("h\n", piece),
              Seen{"in.csv:2:1: no data rows after the header on line 1"});
  }
}

// --- Messages and fields -----------------------------------------------------

// A reader positioned on the second line of `text`.
class OnALine : public ::testing::Test {
 protected:
  void SetUp() override {
    lines_.StartWindow(text_, /*at_end=*/true);
    Status status;
    ASSERT_TRUE(lines_.NextContentLine(&status));
    ASSERT_TRUE(lines_.NextContentLine(&status));
    ASSERT_TRUE(status.ok());
  }
  const char* At(std::size_t i) const { return lines_.line().data() + i; }

  std::string text_ = "a,b\n x , \xC3\xA9,z ,\n";
  CsvLineReader lines_{"f.csv", CsvLineOptions()};
};

TEST_F(OnALine, Messages) {
  EXPECT_EQ(lines_.Error(At(4), "bad").message(), "f.csv:2:5: bad");
  EXPECT_EQ(lines_.DuplicateColumnError(At(8), "z", At(1)).message(),
            "f.csv:2:8: duplicated column 'z' (first at column 2)");
  EXPECT_EQ(lines_.FieldCountError(At(11), false, "6", 5).message(),
            "f.csv:2:11: too few fields: expected 6 as in the header on line "
            "1, found 5");
  EXPECT_EQ(lines_.FieldCountError(At(0), true, "3 (x, y, z)", 4).message(),
            "f.csv:2:1: too many fields: expected 3 (x, y, z) as in the "
            "header on line 1, found 4");
  EXPECT_EQ(lines_.Error(At(0), "x").code(), StatusCode::kParseError);
}

TEST_F(OnALine, Fields) {
  const std::string_view line = lines_.line();
  const char* const end = line.data() + line.size();
  EXPECT_EQ(CsvFieldAt(At(0), end), "x");
  EXPECT_EQ(CsvFieldAt(At(0), end).data(), At(1));
  EXPECT_EQ(CsvFieldAt(At(4), end), "\xC3\xA9");
  EXPECT_EQ(CsvFieldAt(At(8), end), "z");
  // Empty: at its start.
  EXPECT_TRUE(CsvFieldAt(At(11), end).empty());
  EXPECT_EQ(CsvFieldAt(At(11), end).data(), At(11));
  EXPECT_EQ(CsvFieldColumn(line, 0), 2u);
  EXPECT_EQ(CsvFieldColumn(line, 1), 6u);
  EXPECT_EQ(CsvFieldColumn(line, 2), 8u);
  EXPECT_EQ(CsvFieldColumn(line, 3), 11u);
  EXPECT_EQ(CsvFieldColumn(line, 9), 11u);  // Past the last: the end.
}

// ParseDouble on the first field of the second line of "h\n" + `row`: its
// message, or "ok VALUE".
std::string ParseDoubleOn(const std::string& row) {
  const std::string text = "h\n" + row;
  CsvLineReader lines("f.csv", CsvLineOptions());
  lines.StartWindow(text, /*at_end=*/true);
  Status status;
  EXPECT_TRUE(lines.NextContentLine(&status));
  if (!lines.NextContentLine(&status) || !status.ok()) return "no line";
  double value = 0.0;
  const std::string_view line = lines.line();
  status = lines.ParseDouble(CsvFieldAt(line.data(), line.data() + line.size()),
                             "px", &value);
  return status.ok() ? "ok " + std::to_string(value) : status.message();
}

TEST(CsvLineReaderTest, ParseDouble) {
  EXPECT_EQ(ParseDoubleOn("+1.5e3"), "ok 1500.000000");
  EXPECT_EQ(ParseDoubleOn(" -0.25 "), "ok -0.250000");
  EXPECT_EQ(ParseDoubleOn(" ,2"),
            "f.csv:2:1: empty field in column px; expected a number");
  EXPECT_EQ(ParseDoubleOn("1e999"),
            "f.csv:2:1: number '1e999' in column px is out of the range of a "
            "double");
  EXPECT_EQ(ParseDoubleOn("1e-999"),
            "f.csv:2:1: number '1e-999' in column px is out of the range of a "
            "double");
  EXPECT_EQ(ParseDoubleOn(" +-1"),
            "f.csv:2:2: expected a number in column px, got '+-1'");
  EXPECT_EQ(ParseDoubleOn("++1"),
            "f.csv:2:1: expected a number in column px, got '++1'");
  EXPECT_EQ(ParseDoubleOn("+"),
            "f.csv:2:1: expected a number in column px, got '+'");
  EXPECT_EQ(ParseDoubleOn("1x"),
            "f.csv:2:1: expected a number in column px, got '1x'");
  EXPECT_EQ(ParseDoubleOn("nan"),
            "f.csv:2:1: non-finite value 'nan' in column px; expected a "
            "finite number");
  EXPECT_EQ(ParseDoubleOn("-inf"),
            "f.csv:2:1: non-finite value '-inf' in column px; expected a "
            "finite number");
}

TEST(CsvFieldsTest, Trim) {
  EXPECT_EQ(TrimCsvBlanks(" \t a b\t "), "a b");
  EXPECT_EQ(TrimCsvBlanks(" \t "), "");
  EXPECT_TRUE(IsCsvBlank('\t'));
  EXPECT_FALSE(IsCsvBlank('\r'));
}

TEST(CsvFieldsTest, QuoteShortensLongFieldsOnCharacterBoundaries) {
  EXPECT_EQ(QuoteCsvField("abc"), "'abc'");
  EXPECT_EQ(QuoteCsvField(std::string(40, 'a')),
            "'" + std::string(40, 'a') + "'");
  EXPECT_EQ(QuoteCsvField(std::string(41, 'a')),
            "'" + std::string(40, 'a') + "...'");
  // A two-byte character across the cut is left out whole.
  const std::string split = std::string(39, 'a') + "\xC3\xA9" + "bbb";
  EXPECT_EQ(QuoteCsvField(split), "'" + std::string(39, 'a') + "...'");
}

TEST(CsvFieldsTest, FindNameExactOrIgnoringCase) {
  constexpr std::array<std::string_view, 3> kNames = {"sx", "group", "x"};
  EXPECT_EQ(FindCsvName(kNames, "group", NameCase::kExact), 1);
  EXPECT_EQ(FindCsvName(kNames, "Group", NameCase::kExact), -1);
  EXPECT_EQ(FindCsvName(kNames, "GROUP", NameCase::kIgnoreAsciiCase), 1);
  EXPECT_EQ(FindCsvName(kNames, "X", NameCase::kIgnoreAsciiCase), 2);
  EXPECT_EQ(FindCsvName(kNames, "xx", NameCase::kIgnoreAsciiCase), -1);
  EXPECT_EQ(FindCsvName(kNames, "", NameCase::kExact), -1);
}

TEST(CsvFieldsTest, LooksLikeNumber) {
  for (const char* name : {"1", "-x", "+", ".5", "9z"}) {
    EXPECT_TRUE(LooksLikeNumber(name)) << name;
  }
  for (const char* name : {"", "x", "e1", " 1"}) {
    EXPECT_FALSE(LooksLikeNumber(name)) << name;
  }
}

// --- Input -------------------------------------------------------------------

TEST(StreamCsvTest, ReaderErrorStopsTheRead) {
  auto failing = [](char*, std::size_t, std::size_t*) {
    return Status::IoError("cannot read 'dev': Input/output error");
  };
  LineCollector collector;
  const Status status = StreamCsv(failing, 0, &collector);
  EXPECT_EQ(status.code(), StatusCode::kIoError);
  EXPECT_EQ(status.message(), "cannot read 'dev': Input/output error");
}

TEST(StreamCsvTest, ReadOfMoreThanAskedIsRefused) {
  auto too_much = [](char*, std::size_t capacity, std::size_t* size) {
    *size = capacity + 1;
    return Status::Ok();
  };
  LineCollector collector;
  const Status status = StreamCsv(too_much, 0, &collector);
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(status.message(),
            "CSV reader: a read returned more bytes than asked for");
}

// A line longer than the first buffer (64 KiB) grows it.
TEST(StreamCsvTest, LongLinesAcrossBuffers) {
  const std::string row(200'000, '1');
  const std::string text = "h\n" + row + "\n2\n" + row;
  const Seen expected = {"1 header h", "2 row " + row, "3 row 2",
                         "4 row " + row};
  EXPECT_EQ(StreamedLines(text, 1 << 20), expected);
  EXPECT_EQ(StreamedLines(text, 4096), expected);
}

TEST(StreamCsvFileTest, ReadsAFileAndNamesItInErrors) {
  const test::TempDir dir;
  const std::string path = dir.path() + "/f.csv";
  ASSERT_TRUE(WriteFileAtomically(path, "h\n1\n").ok());
  LineCollector collector;
  ASSERT_TRUE(StreamCsvFile(path, &collector).ok());
  EXPECT_EQ(collector.seen, (Seen{"1 header h", "2 row 1"}));
  const Status missing = StreamCsvFile(dir.path() + "/none.csv", &collector);
  EXPECT_EQ(missing.code(), StatusCode::kIoError);
  EXPECT_EQ(missing.message(), "cannot open '" + dir.path() +
                                   "/none.csv': No such file or directory");
  const Status directory = StreamCsvFile(dir.path(), &collector);
  EXPECT_EQ(directory.message(),
            "cannot read '" + dir.path() + "': is a directory");
}

}  // namespace
}  // namespace probecal::internal
