// The line reader under the CSV formats (dataset, apply's pass-through,
// points): splits input into lines, drops a UTF-8 byte order mark, CR before
// LF, blank lines and `#` comment lines, refuses control bytes, overlong
// lines and rows past a limit, and builds "FILE:LINE:COLUMN: message" errors.
// Fields are split at every comma: no format has quoted fields. The column
// mappers (csv.cc, points_csv.cc) turn the lines into values.
//
// Input comes in windows of whole lines (a last line without its LF is left
// for the next window, which repeats it), so that a file is read in pieces
// (StreamCsv, StreamCsvFile) or held whole (one window, at its end).
#ifndef PROBECAL_SRC_IO_CSV_LINES_H_
#define PROBECAL_SRC_IO_CSV_LINES_H_

#include <array>
#include <charconv>
#include <cstddef>
#include <limits>
#include <string>
#include <string_view>

#include "probecal/io/csv.h"
#include "probecal/status.h"

namespace probecal::internal {

// --- Fields ------------------------------------------------------------------

inline bool IsCsvBlank(char c) { return c == ' ' || c == '\t'; }

// `s` less leading and trailing blanks.
std::string_view TrimCsvBlanks(std::string_view s);

// The field starting at `begin`, up to the next comma or `end`, trimmed; an
// empty field is an empty view at `begin` (where messages point).
std::string_view CsvFieldAt(const char* begin, const char* end);

// A field as it appears in messages: quoted, shortened if long (not inside a
// UTF-8 sequence).
std::string QuoteCsvField(std::string_view s);

// std::from_chars on `field`, past a leading `+` (which from_chars does not
// take but other writers emit) unless a sign follows it.
template <typename T>
std::from_chars_result FromCharsAfterPlus(std::string_view field, T* value) {
  const char* first = field.data();
  const char* const last = first + field.size();
  if (field.size() > 1 && *first == '+' && first[1] != '-' && first[1] != '+') {
    ++first;
  }
  return std::from_chars(first, last, *value);
}

// A column name that starts like a number: a data row where the header
// should be.
bool LooksLikeNumber(std::string_view name);

// How header names are matched against a format's names.
enum class NameCase {
  kExact,
  kIgnoreAsciiCase,  // `names` are lower case.
};

// The index of `name` in `names`, or -1.
int FindCsvName(const std::string_view* names, std::size_t count,
                std::string_view name, NameCase name_case);
template <std::size_t N>
int FindCsvName(const std::array<std::string_view, N>& names,
                std::string_view name, NameCase name_case) {
  return FindCsvName(names.data(), N, name, name_case);
}

// The 1-based column of `where` in `line`, in characters (UTF-8 continuation
// bytes are not counted).
std::size_t CsvColumn(std::string_view line, const char* where);

// The column where field `field` (0-based) of `line` starts, past leading
// blanks.
std::size_t CsvFieldColumn(std::string_view line, int field);

// --- Lines -------------------------------------------------------------------

struct CsvLineOptions {
  // The longest line accepted, bytes as in the input (a byte order mark and
  // a CR before the LF counted, the LF not); 0: no limit.
  std::size_t max_line_bytes = kMaxCsvLineBytes;
  // The data rows (content lines after the header) accepted, and the option
  // that raises the limit, named in the message.
  std::size_t max_rows = std::numeric_limits<std::size_t>::max();
  std::string_view max_rows_option;
  // Refuse control bytes (all but tab, DEL included) and a CR inside a line.
  bool check_bytes = true;
  // Name a refused control byte in the message ("0x01 (SOH)"), not only its
  // code ("0x01").
  bool name_control_bytes = true;
};

// The options for `limits`: its line and row limits, bytes checked.
CsvLineOptions CsvLineOptionsFor(const CsvReadLimits& limits);

class CsvLineReader {
 public:
  CsvLineReader(std::string_view source_name, const CsvLineOptions& options)
      : source_(source_name), options_(options) {}

  // Starts on the next window; `at_end`: it is the last.
  void StartWindow(std::string_view window, bool at_end);
  // The next line that is neither blank nor a comment, in line(); false at
  // the end of the window (or before a line whose LF is not in it yet).
  // Returns true with *status set if the line is too long, holds bad bytes
  // or is a row past the limit, and leaves it alone otherwise.
  bool NextContentLine(Status* status);
  // The bytes of the window read so far (the rest is a line yet to end);
  // call after the last NextContentLine on the window.
  std::size_t EndWindow();
  // The three above for a CsvWindowParser::Feed: `parse_line()` (returning a
  // Status) on each content line of `window`, until one fails.
  template <typename ParseLine>
  Status ReadWindow(std::string_view window, bool at_end,
                    std::size_t* consumed, ParseLine parse_line);

  // The current line (less a byte order mark and a CR before LF).
  std::string_view line() const { return line_; }
  std::size_t line_number() const { return line_number_; }  // 1-based.
  // The first content line is the header; 0 until it is read.
  std::size_t header_line() const { return header_line_; }
  bool at_header() const { return line_number_ == header_line_; }
  // Data rows read so far.
  std::size_t num_rows() const { return num_rows_; }
  std::string_view window() const { return text_; }

  // "SOURCE:LINE:COLUMN: message" for `where` inside the current line.
  Status Error(const char* where, const std::string& message) const;
  // The same just past the last line: where something was still expected.
  Status ErrorAtEnd(const std::string& message) const;

  // The messages the formats share.
  // No header: "empty file" or "only comments and blank lines", then
  // "; expected " + `expected`.
  Status NoHeaderError(const std::string& expected) const;
  Status NoRowsError() const;
  Status DuplicateColumnError(const char* where, std::string_view name,
                              const char* first) const;
  // "too few fields: expected EXPECTED as in the header on line H, found N"
  // (or "too many").
  Status FieldCountError(const char* where, bool too_many,
                         const std::string& expected, std::size_t found) const;
  // A double in `field` (blanks trimmed; a leading `+` accepted), finite.
  Status ParseDouble(std::string_view field, std::string_view column,
                     double* value) const;

 private:
  bool NextLine();
  Status CheckLine() const;
  Status CheckBytes(const char* begin, const char* end) const;

  std::string_view source_;
  CsvLineOptions options_;
  std::string_view text_;  // The current window.
  bool at_end_ = false;    // text_ is the last window.
  std::size_t pos_ = 0;    // Start of the next line in text_.
  std::size_t line_number_ = 0;
  std::string_view line_;
  std::size_t line_bytes_ = 0;  // Of line_ as in the input (BOM, CR).
  std::size_t header_line_ = 0;
  std::size_t num_rows_ = 0;
  std::size_t input_bytes_ = 0;  // Read in the windows before this one.
  char last_byte_ = '\0';        // Of those bytes.
};

template <typename ParseLine>
Status CsvLineReader::ReadWindow(std::string_view window, bool at_end,
                                 std::size_t* consumed, ParseLine parse_line) {
  StartWindow(window, at_end);
  Status status;
  while (NextContentLine(&status)) {
    if (!status.ok()) return status;
    status = parse_line();
    if (!status.ok()) return status;
  }
  *consumed = EndWindow();
  return Status::Ok();
}

// --- Input -------------------------------------------------------------------

// What StreamCsv feeds.
class CsvWindowParser {
 public:
  virtual ~CsvWindowParser() = default;
  // Parses the lines of `window`: those ending in LF, and with `at_end` the
  // rest. Sets *consumed to the bytes parsed. `remaining` is the bytes the
  // input is expected to hold from the window's start on (a hint for
  // reserving memory; 0 if unknown).
  virtual Status Feed(std::string_view window, bool at_end,
                      std::size_t remaining, std::size_t* consumed) = 0;
  // After the last window, while it is still in memory.
  virtual Status Finish() = 0;
};

// Feeds `parser` what `read` delivers, a window at a time, then finishes it;
// `size_hint` is the input's size if known (0 if not).
Status StreamCsv(const CsvChunkReader& read, std::size_t size_hint,
                 CsvWindowParser* parser);

// StreamCsv from the file at `path`.
Status StreamCsvFile(const std::string& path, CsvWindowParser* parser);

// Feeds `parser` `text` as one window, then finishes it.
Status ParseCsvText(std::string_view text, CsvWindowParser* parser);

}  // namespace probecal::internal

#endif  // PROBECAL_SRC_IO_CSV_LINES_H_
