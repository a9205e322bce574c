#include "probecal/io/csv.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <charconv>
#include <climits>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <string>
#include <string_view>
#include <system_error>
#include <type_traits>
#include <utility>
#include <vector>

#include "probecal/io/atomic_file.h"

namespace probecal {
namespace {

// Column slots, in the order FormatDatasetCsv writes them.
enum Slot { kSx, kSy, kSz, kPx, kPy, kPz, kGroup, kOrientation, kNumSlots };
constexpr int kNumRequired = 6;
constexpr std::array<std::string_view, kNumSlots> kSlotNames = {
    "sx", "sy", "sz", "px", "py", "pz", "group", "orientation"};
constexpr char kAllColumns[] = "sx, sy, sz, px, py, pz, group, orientation";
// A column kept as text (DatasetRows): not one of the slots.
constexpr int kExtraSlot = kNumSlots;

bool IsBlank(char c) { return c == ' ' || c == '\t'; }

// `lower` (lower case) equals `s` but for the case of ASCII letters.
bool EqualsIgnoringCase(std::string_view lower, std::string_view s) {
  if (lower.size() != s.size()) return false;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (lower[i] != std::tolower(static_cast<unsigned char>(s[i]))) {
      return false;
    }
  }
  return true;
}

std::string_view Trim(std::string_view s) {
  while (!s.empty() && IsBlank(s.front())) s.remove_prefix(1);
  while (!s.empty() && IsBlank(s.back())) s.remove_suffix(1);
  return s;
}

// A field as it appears in messages: quoted, shortened if long.
std::string Quote(std::string_view s) {
  constexpr std::size_t kMax = 40;
  if (s.size() <= kMax) return "'" + std::string(s) + "'";
  std::size_t cut = kMax;
  // Do not split a UTF-8 sequence.
  while (cut > 0 && (static_cast<unsigned char>(s[cut]) & 0xC0) == 0x80) --cut;
  return "'" + std::string(s.substr(0, cut)) + "...'";
}

const char* ControlName(unsigned char c) {
  static constexpr const char* kNames[32] = {
      "NUL", "SOH", "STX", "ETX", "EOT", "ENQ", "ACK", "BEL",
      "BS",  "HT",  "LF",  "VT",  "FF",  "CR",  "SO",  "SI",
      "DLE", "DC1", "DC2", "DC3", "DC4", "NAK", "SYN", "ETB",
      "CAN", "EM",  "SUB", "ESC", "FS",  "GS",  "RS",  "US"};
  return c < 32 ? kNames[c] : "DEL";
}

class Parser {
 public:
  // With `rows`, unknown columns are kept as text and each row's text and
  // line number recorded there (DatasetRows); `rows` must start empty.
  Parser(std::string_view text, std::string_view source_name,
         DatasetRows* rows = nullptr)
      : text_(text), source_(source_name), rows_(rows) {}

  Status Parse(Dataset* out);

 private:
  // Splits off the next line into `line_`; false at the end of the text.
  bool NextLine();
  // Rejects bytes that have no place in a text file; strips a CR before LF.
  Status CheckLine();
  Status CheckBytes(const char* begin, const char* end) const;
  Status ParseHeader();
  Status ParseRow(Dataset* dataset);
  Status ParseDouble(std::string_view field, int slot, double* value) const;
  Status ParseId(std::string_view field, int slot, int* value) const;

  // "FILE:LINE:COL: message" for a position inside the current line. The
  // column counts characters (UTF-8 continuation bytes are not counted).
  Status Error(const char* where, const std::string& message) const;
  Status ErrorAtEnd(const std::string& message) const;

  std::string_view text_;
  std::string_view source_;
  std::size_t pos_ = 0;          // Start of the next line in text_.
  std::size_t line_number_ = 0;  // Of line_, 1-based.
  std::string_view line_;
  std::size_t header_line_ = 0;
  int num_columns_ = 0;
  // slot_of_column_[i]: which quantity the i-th field holds (kExtraSlot: a
  // column kept as text).
  std::vector<int> slot_of_column_;
  DatasetRows* rows_;  // Non-null: keep other columns and the rows' text.
};

bool Parser::NextLine() {
  if (pos_ >= text_.size()) return false;
  const char* begin = text_.data() + pos_;
  const std::size_t rest = text_.size() - pos_;
  const void* newline = std::memchr(begin, '\n', rest);
  const std::size_t length =
      newline
          ? static_cast<std::size_t>(static_cast<const char*>(newline) - begin)
          : rest;
  line_ = std::string_view(begin, length);
  pos_ += length + 1;
  ++line_number_;
  if (line_number_ == 1 && line_.substr(0, 3) == "\xEF\xBB\xBF") {
    line_.remove_prefix(3);  // UTF-8 byte order mark, as spreadsheets write.
  }
  return true;
}

// True if one of the 8 bytes of `word` is below 0x20 (tab included) or is
// 0x7F. Exact (Hacker's Delight "hasless"/"haszero"), so only words holding a
// tab or a bad byte take the byte loop.
bool HasControlByte(std::uint64_t word) {
  constexpr std::uint64_t kOnes = 0x0101010101010101ULL;
  constexpr std::uint64_t kHighs = 0x8080808080808080ULL;
  const std::uint64_t below_space = (word - 0x20 * kOnes) & ~word & kHighs;
  const std::uint64_t del = word ^ (0x7F * kOnes);  // 0x00 where DEL.
  return ((below_space | ((del - kOnes) & ~del & kHighs)) != 0);
}

Status Parser::CheckBytes(const char* begin, const char* end) const {
  for (const char* c = begin; c < end; ++c) {
    const unsigned char u = static_cast<unsigned char>(*c);
    if ((u >= 0x20 && u != 0x7F) || u == '\t') continue;
    if (u == '\r') {
      return Error(c,
                   "carriage return inside a line; expected LF or CRLF "
                   "line endings");
    }
    char hex[8];
    std::snprintf(hex, sizeof(hex), "0x%02X", u);
    return Error(c, std::string("not a text file: control byte ") + hex + " (" +
                        ControlName(u) + ")");
  }
  return Status::Ok();
}

Status Parser::CheckLine() {
  if (!line_.empty() && line_.back() == '\r') line_.remove_suffix(1);
  // Eight bytes at a time: a byte-by-byte loop was a sizeable share of the
  // parse time.
  const char* p = line_.data();
  const char* const end = p + line_.size();
  if (end - p < 8) return CheckBytes(p, end);
  auto check_word = [this](const char* at) {
    std::uint64_t word;
    std::memcpy(&word, at, sizeof(word));
    return HasControlByte(word) ? CheckBytes(at, at + 8) : Status::Ok();
  };
  for (; end - p > 8; p += 8) {
    Status status = check_word(p);
    if (!status.ok()) return status;
  }
  // The last, possibly overlapping, word; an overlap was checked clean.
  return check_word(end - 8);
}

Status Parser::Error(const char* where, const std::string& message) const {
  std::size_t column = 1;
  for (const char* p = line_.data(); p < where; ++p) {
    column += (static_cast<unsigned char>(*p) & 0xC0) != 0x80;
  }
  return Status::ParseError(std::string(source_) + ":" +
                            std::to_string(line_number_) + ":" +
                            std::to_string(column) + ": " + message);
}

// The position just past the last line: where something was still expected.
Status Parser::ErrorAtEnd(const std::string& message) const {
  const bool ends_with_newline = !text_.empty() && text_.back() == '\n';
  const std::size_t line =
      line_number_ == 0 ? 1 : line_number_ + (ends_with_newline ? 1 : 0);
  std::size_t column = 1;
  if (!ends_with_newline && line_number_ > 0) {
    for (const char c : line_) {
      column += (static_cast<unsigned char>(c) & 0xC0) != 0x80;
    }
  }
  return Status::ParseError(std::string(source_) + ":" + std::to_string(line) +
                            ":" + std::to_string(column) + ": " + message);
}

Status Parser::ParseHeader() {
  header_line_ = line_number_;
  std::array<const char*, kNumSlots> seen_at{};  // Where each name appeared.
  const char* const end = line_.data() + line_.size();
  const char* field_begin = line_.data();
  while (true) {
    const char* comma = static_cast<const char*>(
        std::memchr(field_begin, ',', end - field_begin));
    const char* field_end = comma ? comma : end;
    const std::string_view name =
        Trim(std::string_view(field_begin, field_end - field_begin));
    const char* where = name.empty() ? field_begin : name.data();
    if (name.empty()) {
      return Error(where, "empty column name in the header; expected one of " +
                              std::string(kAllColumns));
    }
    const auto it = std::find(kSlotNames.begin(), kSlotNames.end(), name);
    const bool known_but_for_case =
        it == kSlotNames.end() &&
        std::any_of(kSlotNames.begin(), kSlotNames.end(),
                    [name](std::string_view known) {
                      return EqualsIgnoringCase(known, name);
                    });
    if (it == kSlotNames.end() && rows_ != nullptr && !known_but_for_case) {
      // Kept as text; a name given twice would be ambiguous downstream.
      for (std::size_t c = 0; c < rows_->columns.size(); ++c) {
        if (rows_->columns[c] == name) {
          return Error(where, "duplicated column " + Quote(name) +
                                  " (first at field " + std::to_string(c + 1) +
                                  ")");
        }
      }
      slot_of_column_.push_back(kExtraSlot);
      ++num_columns_;
      rows_->columns.emplace_back(name);
      if (comma == nullptr) break;
      field_begin = comma + 1;
      continue;
    }
    if (it == kSlotNames.end()) {
      std::string hint;
      if (std::isdigit(static_cast<unsigned char>(name.front())) ||
          name.front() == '-' || name.front() == '+' || name.front() == '.') {
        hint = " (is the header row missing?)";
      } else if (std::any_of(name.begin(), name.end(),
                             [](char c) { return c >= 'A' && c <= 'Z'; })) {
        hint = " (column names are lower case)";
      }
      return Error(where, "unknown column " + Quote(name) +
                              "; expected one of " + kAllColumns + hint);
    }
    const int slot = static_cast<int>(it - kSlotNames.begin());
    if (seen_at[slot] != nullptr) {
      std::size_t first_column = 1;
      for (const char* p = line_.data(); p < seen_at[slot]; ++p) {
        first_column += (static_cast<unsigned char>(*p) & 0xC0) != 0x80;
      }
      return Error(where, "duplicated column " + Quote(name) +
                              " (first at column " +
                              std::to_string(first_column) + ")");
    }
    seen_at[slot] = where;
    slot_of_column_.push_back(slot);
    ++num_columns_;
    if (rows_ != nullptr) {
      if (slot == kOrientation) {
        rows_->orientation_column = static_cast<int>(rows_->columns.size());
      }
      rows_->columns.emplace_back(name);
    }
    if (comma == nullptr) break;
    field_begin = comma + 1;
  }
  std::string missing;
  for (int slot = 0; slot < kNumRequired; ++slot) {
    if (seen_at[slot] == nullptr) {
      missing += (missing.empty() ? "" : ", ") + std::string(kSlotNames[slot]);
    }
  }
  if (!missing.empty()) {
    const char first = rows_ != nullptr && !rows_->columns.empty() &&
                               !rows_->columns.front().empty()
                           ? rows_->columns.front().front()
                           : 'a';
    const bool numeric = std::isdigit(static_cast<unsigned char>(first)) ||
                         first == '-' || first == '+' || first == '.';
    return Error(line_.data(),
                 "header lacks required column(s) " + missing +
                     "; a dataset needs sx, sy, sz, px, py, pz" +
                     (numeric ? " (is the header row missing?)" : ""));
  }
  if (rows_ != nullptr) {
    rows_->header.assign(line_.data(), line_.size());
    rows_->header_line = line_number_;
  }
  return Status::Ok();
}

// Messages are built on the error paths only: the happy path allocates
// nothing per field.
Status Parser::ParseDouble(std::string_view field, int slot,
                           double* value) const {
  const std::string_view column = kSlotNames[slot];
  if (field.empty()) {
    return Error(field.data(), "empty field in column " + std::string(column) +
                                   "; expected a number");
  }
  const char* first = field.data();
  const char* const last = first + field.size();
  // from_chars takes no '+', but other writers emit one.
  if (*first == '+' && field.size() > 1 && first[1] != '-' && first[1] != '+') {
    ++first;
  }
  const auto [ptr, ec] = std::from_chars(first, last, *value);
  if (ec == std::errc::result_out_of_range) {
    return Error(field.data(), "number " + Quote(field) + " in column " +
                                   std::string(column) +
                                   " is out of the range of a double");
  }
  if (ec != std::errc() || ptr != last) {
    return Error(field.data(), "expected a number in column " +
                                   std::string(column) + ", got " +
                                   Quote(field));
  }
  if (!std::isfinite(*value)) {
    return Error(field.data(), "non-finite value " + Quote(field) +
                                   " in column " + std::string(column) +
                                   "; expected a finite number");
  }
  return Status::Ok();
}

Status Parser::ParseId(std::string_view field, int slot, int* value) const {
  const std::string column(kSlotNames[slot]);
  if (field.empty()) {
    return Error(field.data(), "empty field in column " + column +
                                   "; expected a non-negative integer");
  }
  const char* first = field.data();
  const char* const last = first + field.size();
  if (*first == '+' && field.size() > 1 && first[1] != '-' && first[1] != '+') {
    ++first;
  }
  const auto [ptr, ec] = std::from_chars(first, last, *value);
  const bool parsed = ec == std::errc() && ptr == last;
  const bool out_of_range = ec == std::errc::result_out_of_range && ptr == last;
  if ((parsed && *value < 0) || (out_of_range && field.front() == '-')) {
    return Error(field.data(), "negative value " + Quote(field) +
                                   " in column " + column +
                                   "; expected a non-negative integer");
  }
  if (out_of_range) {
    return Error(field.data(), "integer " + Quote(field) + " in column " +
                                   column + " is out of range (at most " +
                                   std::to_string(INT_MAX) + ")");
  }
  if (!parsed) {
    return Error(field.data(), "expected a non-negative integer in column " +
                                   column + ", got " + Quote(field));
  }
  return Status::Ok();
}

// Parses one field starting at `p`, stores it and returns the end of the
// field (its comma or `end`), or nullptr if the field is bad. The fast path
// lets from_chars find the end of the number: no separate comma search, no
// trimming, no allocation.
template <typename T>
const char* ParseFieldFast(const char* p, const char* end, T* value) {
  while (p < end && IsBlank(*p)) ++p;
  // from_chars takes no '+', but other writers emit one.
  if (p + 1 < end && *p == '+' && p[1] != '-' && p[1] != '+') ++p;
  const auto [ptr, ec] = std::from_chars(p, end, *value);
  if (ec != std::errc()) return nullptr;
  if constexpr (std::is_floating_point_v<T>) {
    if (!std::isfinite(*value)) return nullptr;
  } else {
    if (*value < 0) return nullptr;
  }
  const char* q = ptr;
  while (q < end && IsBlank(*q)) ++q;
  return q == end || *q == ',' ? q : nullptr;
}

Status Parser::ParseRow(Dataset* dataset) {
  double values[kNumRequired];
  int ids[2] = {0, 0};  // group, orientation: 0 when the column is absent.
  const char* const end = line_.data() + line_.size();
  const char* field_begin = line_.data();
  bool more_fields = true;  // False once the last field was read.
  for (int column = 0; column < num_columns_; ++column) {
    if (!more_fields) {
      return Error(
          end, "too few fields: expected " + std::to_string(num_columns_) +
                   " as in the header on line " + std::to_string(header_line_) +
                   ", found " + std::to_string(column));
    }
    const int slot = slot_of_column_[column];
    if (slot == kExtraSlot) {  // Kept as text, whatever it holds.
      const char* comma = static_cast<const char*>(
          std::memchr(field_begin, ',', end - field_begin));
      more_fields = comma != nullptr;
      field_begin = more_fields ? comma + 1 : end;
      continue;
    }
    const char* field_end =
        slot < kNumRequired
            ? ParseFieldFast(field_begin, end, &values[slot])
            : ParseFieldFast(field_begin, end, &ids[slot - kNumRequired]);
    if (field_end == nullptr) {
      // Slow path, errors only: delimit and trim the field, and say why.
      const char* comma = static_cast<const char*>(
          std::memchr(field_begin, ',', end - field_begin));
      std::string_view field = Trim(
          std::string_view(field_begin, (comma ? comma : end) - field_begin));
      // An empty field is reported where it would have started.
      if (field.empty()) field = std::string_view(field_begin, 0);
      double unused_double;
      int unused_int;
      Status status = slot < kNumRequired
                          ? ParseDouble(field, slot, &unused_double)
                          : ParseId(field, slot, &unused_int);
      if (status.ok()) {  // Cannot happen: both paths accept the same text.
        status = Error(field.data(), "unexpected field " + Quote(field));
      }
      return status;
    }
    if (slot == kNumRequired + 1 && ids[1] > kMaxOrientationId) {
      while (field_begin < end && IsBlank(*field_begin)) ++field_begin;
      return Error(field_begin,
                   "orientation " + std::to_string(ids[1]) +
                       " is out of range: head orientations are numbered 0 "
                       "to " +
                       std::to_string(kMaxOrientationId));
    }
    more_fields = field_end != end;
    field_begin = more_fields ? field_end + 1 : end;
  }
  if (more_fields) {
    const std::size_t found =
        num_columns_ + 1 + std::count(field_begin, end, ',');
    return Error(field_begin, "too many fields: expected " +
                                  std::to_string(num_columns_) +
                                  " as in the header on line " +
                                  std::to_string(header_line_) + ", found " +
                                  std::to_string(found));
  }
  dataset->scale_in_machine.emplace_back(values[kSx], values[kSy], values[kSz]);
  dataset->deflection_in_probe.emplace_back(values[kPx], values[kPy],
                                            values[kPz]);
  dataset->group.push_back(ids[0]);
  dataset->orientation.push_back(ids[1]);
  if (rows_ != nullptr) {
    rows_->text.append(line_.data(), line_.size());
    rows_->row_end.push_back(rows_->text.size());
    rows_->line.push_back(line_number_);
  }
  return Status::Ok();
}

Status Parser::Parse(Dataset* out) {
  // Skips blank and comment lines; false at the end of the text.
  auto next_content_line = [this](Status* status) {
    while (NextLine()) {
      *status = CheckLine();
      if (!status->ok()) return true;
      const char* c = line_.data();
      const char* const end = c + line_.size();
      while (c < end && IsBlank(*c)) ++c;
      if (c < end && *c != '#') return true;
    }
    return false;
  };

  Status status;
  if (!next_content_line(&status)) {
    return ErrorAtEnd(
        std::string(text_.empty() ? "empty file"
                                  : "only comments and blank lines") +
        "; expected a header row naming the columns (" + kAllColumns + ")");
  }
  if (!status.ok()) return status;
  status = ParseHeader();
  if (!status.ok()) return status;

  Dataset dataset;
  // At most one row a line, and a row takes at least two bytes a column: a
  // cheap count saves the vectors regrowing, and the cap keeps a file of
  // blank lines from reserving 56 bytes for each of them.
  const std::size_t rest = text_.size() - std::min(pos_, text_.size());
  const std::size_t lines = static_cast<std::size_t>(
      std::count(text_.end() - rest, text_.end(), '\n'));
  dataset.Reserve(std::min(lines, rest / (2 * num_columns_)) + 1);
  while (next_content_line(&status)) {
    if (!status.ok()) return status;
    status = ParseRow(&dataset);
    if (!status.ok()) return status;
  }
  if (dataset.empty() && rows_ == nullptr) {
    return ErrorAtEnd("no data rows after the header on line " +
                      std::to_string(header_line_));
  }
  std::swap(*out, dataset);
  return Status::Ok();
}

// Longest shortest-form double: "-2.2250738585072014e-308" is 24 characters.
constexpr std::size_t kMaxRowChars = 6 * 25 + 2 * 12 + 1;

char* AppendRow(const Dataset& dataset, std::size_t i, char* out) {
  const Eigen::Vector3d& s = dataset.scale_in_machine[i];
  const Eigen::Vector3d& p = dataset.deflection_in_probe[i];
  const double values[kNumRequired] = {s.x(), s.y(), s.z(),
                                       p.x(), p.y(), p.z()};
  char* const limit = out + kMaxRowChars;
  for (const double v : values) {
    out = std::to_chars(out, limit, v).ptr;
    *out++ = ',';
  }
  out = std::to_chars(out, limit, dataset.group[i]).ptr;
  *out++ = ',';
  out = std::to_chars(out, limit, dataset.orientation[i]).ptr;
  *out++ = '\n';
  return out;
}

// The column (in characters, 1-based) where field `field` of `line` starts,
// past leading blanks.
std::size_t FieldColumn(std::string_view line, int field) {
  std::size_t i = 0;
  for (int f = 0; f < field && i < line.size(); ++i) {
    if (line[i] == ',') ++f;
  }
  while (i < line.size() && IsBlank(line[i])) ++i;
  std::size_t column = 1;
  for (std::size_t j = 0; j < i; ++j) {
    column += (static_cast<unsigned char>(line[j]) & 0xC0) != 0x80;
  }
  return column;
}

// Appends ",v1,v2,v3" in the shortest round-trip form.
void AppendValues(const Eigen::Vector3d& v, std::string* out) {
  char buffer[3 * 26];
  char* p = buffer;
  char* const limit = buffer + sizeof(buffer);
  for (int j = 0; j < 3; ++j) {
    *p++ = ',';
    p = std::to_chars(p, limit, v(j)).ptr;
  }
  out->append(buffer, p);
}

}  // namespace

Status ParseDatasetCsv(std::string_view text, std::string_view source_name,
                       Dataset* dataset) {
  if (dataset == nullptr) {
    return Status::InvalidArgument("ParseDatasetCsv: dataset is null");
  }
  return Parser(text, source_name).Parse(dataset);
}

Status ReadDatasetCsv(const std::string& path, Dataset* dataset) {
  if (dataset == nullptr) {
    return Status::InvalidArgument("ReadDatasetCsv: dataset is null");
  }
  std::string text;
  Status status = ReadFile(path, &text);
  if (!status.ok()) return status;
  return ParseDatasetCsv(text, path, dataset);
}

std::string FormatDatasetCsv(const Dataset& dataset) {
  std::string csv = "sx,sy,sz,px,py,pz,group,orientation\n";
  const std::size_t header_size = csv.size();
  // Sized for the worst case once, trimmed at the end: no regrowth, and
  // to_chars writes straight into the string.
  csv.resize(header_size + dataset.size() * kMaxRowChars);
  char* out = csv.data() + header_size;
  for (std::size_t i = 0; i < dataset.size(); ++i) {
    out = AppendRow(dataset, i, out);
  }
  csv.resize(static_cast<std::size_t>(out - csv.data()));
  return csv;
}

Status WriteDatasetCsv(const std::string& path, const Dataset& dataset) {
  // Never write a file that ReadDatasetCsv would reject.
  const std::size_t n = dataset.size();
  if (dataset.deflection_in_probe.size() != n || dataset.group.size() != n ||
      dataset.orientation.size() != n) {
    return Status::InvalidArgument(
        "cannot write '" + path +
        "': the dataset's arrays have different lengths");
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (!dataset.scale_in_machine[i].allFinite() ||
        !dataset.deflection_in_probe[i].allFinite()) {
      return Status::InvalidArgument("cannot write '" + path + "': point " +
                                     std::to_string(i) +
                                     " has a non-finite coordinate");
    }
    if (dataset.group[i] < 0 || dataset.orientation[i] < 0 ||
        dataset.orientation[i] > kMaxOrientationId) {
      return Status::InvalidArgument(
          "cannot write '" + path + "': point " + std::to_string(i) +
          " has a negative group or an orientation outside 0.." +
          std::to_string(kMaxOrientationId));
    }
  }
  return WriteFileAtomically(path, FormatDatasetCsv(dataset));
}

std::string_view DatasetRows::Row(std::size_t i) const {
  const std::size_t begin = i == 0 ? 0 : row_end[i - 1];
  return std::string_view(text).substr(begin, row_end[i] - begin);
}

std::string DatasetRows::Location(std::size_t i, int field) const {
  std::string where = source + ":" + std::to_string(line[i]);
  if (field >= 0) where += ":" + std::to_string(FieldColumn(Row(i), field));
  return where;
}

Status ParseDatasetCsvRows(std::string_view text, std::string_view source_name,
                           DatasetRows* rows) {
  if (rows == nullptr) {
    return Status::InvalidArgument("ParseDatasetCsvRows: rows is null");
  }
  DatasetRows staged;
  staged.source = std::string(source_name);
  Status status = Parser(text, source_name, &staged).Parse(&staged.dataset);
  if (!status.ok()) return status;
  std::swap(*rows, staged);
  return Status::Ok();
}

Status ReadDatasetCsvRows(const std::string& path, DatasetRows* rows) {
  if (rows == nullptr) {
    return Status::InvalidArgument("ReadDatasetCsvRows: rows is null");
  }
  std::string text;
  Status status = ReadFile(path, &text);
  if (!status.ok()) return status;
  return ParseDatasetCsvRows(text, path, rows);
}

Status FormatAppliedCsv(const DatasetRows& rows, const AppliedColumns& applied,
                        std::string* csv) {
  if (csv == nullptr) {
    return Status::InvalidArgument("FormatAppliedCsv: csv is null");
  }
  const std::size_t n = rows.size();
  if (rows.row_end.size() != n || rows.dataset.size() != n ||
      applied.tip_in_machine.size() != n ||
      (applied.with_surface && (applied.surface_in_machine.size() != n ||
                                applied.surface_defined.size() != n))) {
    return Status::InvalidArgument(
        "FormatAppliedCsv: the rows and the applied columns differ in "
        "length");
  }
  static constexpr std::string_view kOutput[] = {"x",  "y",  "z",
                                                 "qx", "qy", "qz"};
  const int num_output = applied.with_surface ? 6 : 3;
  for (std::size_t c = 0; c < rows.columns.size(); ++c) {
    for (int k = 0; k < num_output; ++k) {
      if (rows.columns[c] == kOutput[k]) {
        return Status::InvalidArgument(
            rows.source + ":" + std::to_string(rows.header_line) + ":" +
            std::to_string(FieldColumn(rows.header, static_cast<int>(c))) +
            ": column '" + std::string(kOutput[k]) +
            "' clashes with an output column of probecal apply (x,y,z" +
            (applied.with_surface ? ",qx,qy,qz" : "") + "); rename it");
      }
    }
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (!applied.tip_in_machine[i].allFinite() ||
        (applied.with_surface && applied.surface_defined[i] &&
         !applied.surface_in_machine[i].allFinite())) {
      return Status::InvalidArgument(rows.Location(i, -1) +
                                     ": the computed point is not finite");
    }
  }
  std::string out;
  out.reserve(rows.header.size() + rows.text.size() + n * (2 + 3 * 26 * 2));
  out += rows.header;
  out += applied.with_surface ? ",x,y,z,qx,qy,qz\n" : ",x,y,z\n";
  for (std::size_t i = 0; i < n; ++i) {
    out += rows.Row(i);
    AppendValues(applied.tip_in_machine[i], &out);
    if (applied.with_surface) {
      if (applied.surface_defined[i]) {
        AppendValues(applied.surface_in_machine[i], &out);
      } else {
        out += ",,,";
      }
    }
    out += '\n';
  }
  *csv = std::move(out);
  return Status::Ok();
}

Status WriteAppliedCsv(const std::string& path, const DatasetRows& rows,
                       const AppliedColumns& applied) {
  std::string csv;
  Status status = FormatAppliedCsv(rows, applied, &csv);
  if (!status.ok()) return status;
  return WriteFileAtomically(path, csv);
}

}  // namespace probecal
