// Point files: one point x,y,z (mm) a row, as `probecal fit-sphere` reads
// them and as other metrology software (and the NIST reference sets) write
// them.
//
// Format: a header row naming the columns x, y and z, in any order, each
// once (upper case accepted: other software writes X,Y,Z); no other column.
// Comma separated, CRLF accepted, a UTF-8 byte order mark accepted, blank
// lines and lines whose first non-blank character is `#` ignored, blanks
// around fields ignored; numbers may carry a leading `+`; values that are
// not finite or overflow a double are rejected.
//
// Reading is all or nothing: on error the output is left untouched and the
// message names `file:line:column` and what was expected there.
//
// Header-only (it is small and has no state).
#ifndef PROBECAL_IO_POINTS_CSV_H_
#define PROBECAL_IO_POINTS_CSV_H_

#include <Eigen/Core>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <string>
#include <string_view>
#include <system_error>
#include <utility>
#include <vector>

#include "probecal/io/atomic_file.h"
#include "probecal/status.h"

namespace probecal {
namespace points_csv_internal {

inline bool IsBlank(char c) { return c == ' ' || c == '\t'; }

inline std::string_view Trim(std::string_view s) {
  while (!s.empty() && IsBlank(s.front())) s.remove_prefix(1);
  while (!s.empty() && IsBlank(s.back())) s.remove_suffix(1);
  return s;
}

// A field as it appears in messages: quoted, shortened if long (not inside
// a UTF-8 sequence).
inline std::string Quote(std::string_view s) {
  constexpr std::size_t kMax = 40;
  if (s.size() <= kMax) return "'" + std::string(s) + "'";
  std::size_t cut = kMax;
  while (cut > 0 && (static_cast<unsigned char>(s[cut]) & 0xC0) == 0x80) --cut;
  return "'" + std::string(s.substr(0, cut)) + "...'";
}

class PointsParser {
 public:
  PointsParser(std::string_view text, std::string_view source)
      : text_(text), source_(source) {}

  Status Parse(std::vector<Eigen::Vector3d>* out) {
    Status status;
    if (!NextContentLine(&status)) {
      return ErrorAtEnd(std::string(text_.empty()
                                        ? "empty file"
                                        : "only comments and blank lines") +
                        "; expected a header row naming the columns x, y, z");
    }
    if (!status.ok()) return status;
    status = ParseHeader();
    if (!status.ok()) return status;
    std::vector<Eigen::Vector3d> points;
    while (NextContentLine(&status)) {
      if (!status.ok()) return status;
      Eigen::Vector3d p;
      status = ParseRow(&p);
      if (!status.ok()) return status;
      points.push_back(p);
    }
    if (points.empty()) {
      return ErrorAtEnd("no data rows after the header on line " +
                        std::to_string(header_line_));
    }
    out->swap(points);
    return Status::Ok();
  }

 private:
  // The next line that is neither blank nor a comment, in line_; false at
  // the end of the text. A line with bytes no text file holds sets *status.
  bool NextContentLine(Status* status) {
    while (pos_ < text_.size()) {
      const std::size_t newline = text_.find('\n', pos_);
      const std::size_t end =
          newline == std::string_view::npos ? text_.size() : newline;
      line_ = text_.substr(pos_, end - pos_);
      pos_ = end + 1;
      ++line_number_;
      if (line_number_ == 1 && line_.substr(0, 3) == "\xEF\xBB\xBF") {
        line_.remove_prefix(3);
      }
      if (!line_.empty() && line_.back() == '\r') line_.remove_suffix(1);
      for (const char& c : line_) {
        const unsigned char u = static_cast<unsigned char>(c);
        if ((u >= 0x20 && u != 0x7F) || u == '\t') continue;
        char hex[8];
        std::snprintf(hex, sizeof hex, "0x%02X", u);
        *status = Error(
            &c, u == '\r' ? std::string("carriage return inside a line; "
                                        "expected LF or CRLF line endings")
                          : std::string("not a text file: control "
                                        "byte ") +
                                hex);
        return true;
      }
      const std::string_view content = Trim(line_);
      if (!content.empty() && content.front() != '#') return true;
    }
    return false;
  }

  Status ParseHeader() {
    header_line_ = line_number_;
    const char* seen[3] = {nullptr, nullptr, nullptr};
    std::size_t begin = 0;
    int column = 0;
    while (true) {
      const std::size_t comma = line_.find(',', begin);
      const std::size_t end =
          comma == std::string_view::npos ? line_.size() : comma;
      const std::string_view name = Trim(line_.substr(begin, end - begin));
      const char* where = name.empty() ? line_.data() + begin : name.data();
      int slot = -1;
      if (name.size() == 1) {
        const char c = name[0];
        slot = (c == 'x' || c == 'X')   ? 0
               : (c == 'y' || c == 'Y') ? 1
               : (c == 'z' || c == 'Z') ? 2
                                        : -1;
      }
      if (slot < 0) {
        std::string hint;
        if (!name.empty() &&
            (std::isdigit(static_cast<unsigned char>(name.front())) ||
             name.front() == '-' || name.front() == '+' ||
             name.front() == '.')) {
          hint = " (is the header row missing?)";
        }
        return Error(where, (name.empty() ? std::string("empty column name")
                                          : "unknown column " + Quote(name)) +
                                " in the header; a point file has the columns "
                                "x, y, z" +
                                hint);
      }
      if (seen[slot] != nullptr) {
        return Error(where, "duplicated column " + Quote(name) +
                                " (first at column " +
                                std::to_string(Column(seen[slot])) + ")");
      }
      seen[slot] = where;
      slot_of_column_[column++] = slot;
      if (comma == std::string_view::npos) break;
      if (column == 3) {
        return Error(line_.data() + comma + 1,
                     "too many columns in the header; a point file has the "
                     "columns x, y, z");
      }
      begin = comma + 1;
    }
    std::string missing;
    for (int slot = 0; slot < 3; ++slot) {
      if (seen[slot] == nullptr) {
        missing += (missing.empty() ? "" : ", ") + std::string(1, "xyz"[slot]);
      }
    }
    if (!missing.empty()) {
      return Error(line_.data(), "header lacks column(s) " + missing +
                                     "; a point file has the columns x, y, z");
    }
    return Status::Ok();
  }

  Status ParseRow(Eigen::Vector3d* point) {
    std::size_t begin = 0;
    for (int column = 0; column < 3; ++column) {
      const std::size_t comma = line_.find(',', begin);
      if (comma == std::string_view::npos && column < 2) {
        return Error(line_.data() + line_.size(),
                     "too few fields: expected 3 (x, y, z) as in the header "
                     "on line " +
                         std::to_string(header_line_) + ", found " +
                         std::to_string(column + 1));
      }
      if (comma != std::string_view::npos && column == 2) {
        std::size_t found = 4;
        for (std::size_t c = comma + 1; c < line_.size(); ++c) {
          found += line_[c] == ',';
        }
        return Error(line_.data() + comma + 1,
                     "too many fields: expected 3 (x, y, z) as in the header "
                     "on line " +
                         std::to_string(header_line_) + ", found " +
                         std::to_string(found));
      }
      const std::size_t end =
          comma == std::string_view::npos ? line_.size() : comma;
      std::string_view field = Trim(line_.substr(begin, end - begin));
      if (field.empty()) field = line_.substr(begin, 0);
      const int slot = slot_of_column_[column];
      Status status = ParseNumber(field, slot, &(*point)(slot));
      if (!status.ok()) return status;
      begin = end + 1;
    }
    return Status::Ok();
  }

  Status ParseNumber(std::string_view field, int slot, double* value) const {
    const std::string column(1, "xyz"[slot]);
    if (field.empty()) {
      return Error(field.data(),
                   "empty field in column " + column + "; expected a number");
    }
    const char* first = field.data();
    const char* const last = first + field.size();
    if (*first == '+' && field.size() > 1 && first[1] != '-' &&
        first[1] != '+') {
      ++first;
    }
    const auto [ptr, ec] = std::from_chars(first, last, *value);
    if (ec == std::errc::result_out_of_range) {
      return Error(field.data(), "number " + Quote(field) + " in column " +
                                     column +
                                     " is out of the range of a double");
    }
    if (ec != std::errc() || ptr != last) {
      return Error(field.data(), "expected a number in column " + column +
                                     ", got " + Quote(field));
    }
    if (!std::isfinite(*value)) {
      return Error(field.data(), "non-finite value " + Quote(field) +
                                     " in column " + column +
                                     "; expected a finite number");
    }
    return Status::Ok();
  }

  // 1-based column of `where` in line_, counting characters (UTF-8
  // continuation bytes are not counted).
  std::size_t Column(const char* where) const {
    std::size_t column = 1;
    for (const char* p = line_.data(); p < where; ++p) {
      column += (static_cast<unsigned char>(*p) & 0xC0) != 0x80;
    }
    return column;
  }

  Status Error(const char* where, const std::string& message) const {
    return Status::ParseError(std::string(source_) + ":" +
                              std::to_string(line_number_) + ":" +
                              std::to_string(Column(where)) + ": " + message);
  }

  // Just past the last line: where something was still expected.
  Status ErrorAtEnd(const std::string& message) const {
    const bool ends_with_newline = !text_.empty() && text_.back() == '\n';
    const std::size_t line =
        line_number_ == 0 ? 1 : line_number_ + (ends_with_newline ? 1 : 0);
    const std::size_t column = ends_with_newline || line_number_ == 0
                                   ? 1
                                   : Column(line_.data() + line_.size());
    return Status::ParseError(std::string(source_) + ":" +
                              std::to_string(line) + ":" +
                              std::to_string(column) + ": " + message);
  }

  std::string_view text_;
  std::string_view source_;
  std::size_t pos_ = 0;
  std::size_t line_number_ = 0;
  std::string_view line_;
  std::size_t header_line_ = 0;
  int slot_of_column_[3] = {0, 1, 2};
};

}  // namespace points_csv_internal

// Parses a point file held in memory; `source_name` is used in messages.
inline Status ParsePointsCsv(std::string_view text,
                             std::string_view source_name,
                             std::vector<Eigen::Vector3d>* points) {
  if (points == nullptr) {
    return Status::InvalidArgument("ParsePointsCsv: points is null");
  }
  return points_csv_internal::PointsParser(text, source_name).Parse(points);
}

// Reads a point file from `path`.
inline Status ReadPointsCsv(const std::string& path,
                            std::vector<Eigen::Vector3d>* points) {
  if (points == nullptr) {
    return Status::InvalidArgument("ReadPointsCsv: points is null");
  }
  std::string text;
  Status status = ReadFile(path, &text);
  if (!status.ok()) return status;
  return ParsePointsCsv(text, path, points);
}

}  // namespace probecal

#endif  // PROBECAL_IO_POINTS_CSV_H_
