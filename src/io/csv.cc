#include "probecal/io/csv.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <climits>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <memory>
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

// What a Parser does with the lines.
enum class Mode {
  kDataset,  // Parse a Dataset.
  kRows,     // Parse a DatasetRows: keep other columns and the rows' text.
  kCount,    // Only count the rows against the limits (CheckCsvFileLimits).
};

// Parses text fed to it in pieces (windows) of whole lines: Feed() takes the
// lines a window holds and leaves a last line without its LF for the next
// window, which repeats it; Finish() after the last window.
class Parser {
 public:
  // With `rows` (Mode::kRows), unknown columns are kept as text and each
  // row's text and line number recorded there; `rows` must start empty.
  Parser(std::string_view source_name, const CsvReadLimits& limits,
         Mode mode = Mode::kDataset, DatasetRows* rows = nullptr)
      : source_(source_name), limits_(limits), mode_(mode), rows_(rows) {}

  // Parses the lines of `window`: those ending in LF, and with `at_end` the
  // rest. Sets *consumed to the bytes parsed (the rest is a line yet to
  // end). `remaining` is the bytes the input is expected to hold from the
  // window's start on (a hint for reserving memory; 0 if unknown).
  Status Feed(std::string_view window, bool at_end, std::size_t remaining,
              std::size_t* consumed);
  // After the last window (while it is still in memory).
  Status Finish(Dataset* out);

  // Parses `text` whole.
  Status Parse(std::string_view text, Dataset* out) {
    std::size_t consumed = 0;
    Status status = Feed(text, /*at_end=*/true, text.size(), &consumed);
    return status.ok() ? Finish(out) : status;
  }

 private:
  // Splits off the next line into `line_`; false at the end of the window
  // (or before a line whose LF is not in it yet).
  bool NextLine();
  // The next line that is neither blank nor a comment; false at the end of
  // the window. Sets *status if the line is too long or holds bad bytes.
  bool NextContentLine(Status* status);
  // Reserves the dataset's arrays from the density of lines at line_.
  void Reserve(std::size_t remaining);
  // Rejects bytes that have no place in a text file (line_ less its CR).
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

  std::string_view text_;  // The current window.
  std::string_view source_;
  CsvReadLimits limits_;
  Mode mode_;
  bool at_end_ = false;          // text_ is the last window.
  std::size_t pos_ = 0;          // Start of the next line in text_.
  std::size_t line_number_ = 0;  // Of line_, 1-based.
  std::string_view line_;
  std::size_t line_bytes_ = 0;  // Of line_ as in the input (BOM, CR).
  std::size_t header_line_ = 0;
  int num_columns_ = 0;
  // slot_of_column_[i]: which quantity the i-th field holds (kExtraSlot: a
  // column kept as text).
  std::vector<int> slot_of_column_;
  DatasetRows* rows_;  // Non-null: keep other columns and the rows' text.
  Dataset dataset_;
  std::size_t num_rows_ = 0;
  bool reserved_ = false;
  std::size_t input_bytes_ = 0;  // Consumed so far, all windows.
  char last_byte_ = '\0';        // Of the input consumed so far.
};

bool Parser::NextLine() {
  if (pos_ >= text_.size()) return false;
  const char* begin = text_.data() + pos_;
  const std::size_t rest = text_.size() - pos_;
  const void* newline = std::memchr(begin, '\n', rest);
  // A line without its LF yet waits for the next window, unless it is
  // already too long (NextContentLine says so).
  if (newline == nullptr && !at_end_ && rest <= kMaxCsvLineBytes) return false;
  const std::size_t length =
      newline
          ? static_cast<std::size_t>(static_cast<const char*>(newline) - begin)
          : rest;
  line_ = std::string_view(begin, length);
  line_bytes_ = length;
  pos_ += length + 1;
  ++line_number_;
  if (line_number_ == 1 && line_.substr(0, 3) == "\xEF\xBB\xBF") {
    line_.remove_prefix(3);  // UTF-8 byte order mark, as spreadsheets write.
  }
  return true;
}

bool Parser::NextContentLine(Status* status) {
  while (NextLine()) {
    if (line_bytes_ > kMaxCsvLineBytes) {
      *status = Error(line_.data(),
                      "line longer than " + std::to_string(kMaxCsvLineBytes) +
                          " bytes; a CSV row is far shorter (is this a text "
                          "file with line breaks?)");
      return true;
    }
    if (!line_.empty() && line_.back() == '\r') line_.remove_suffix(1);
    if (mode_ != Mode::kCount) {
      *status = CheckLine();
      if (!status->ok()) return true;
    }
    const char* c = line_.data();
    const char* const end = c + line_.size();
    while (c < end && IsBlank(*c)) ++c;
    if (c < end && *c != '#') return true;
  }
  return false;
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
  // Eight bytes at a time: a byte-by-byte loop was a sizeable share of the
  // parse time.
  const char* p = line_.data();
  const char* const end = p + line_.size();
  if (end - p < 8) return CheckBytes(p, end);
  auto check_word = [this](const char* at) {
    std::uint64_t word = 0;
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
  const bool ends_with_newline = input_bytes_ > 0 && last_byte_ == '\n';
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
    const auto* const it =
        std::find(kSlotNames.begin(), kSlotNames.end(), name);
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
      double unused_double = 0.0;
      int unused_int = 0;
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

void Parser::Reserve(std::size_t remaining) {
  // At most one row a line, and a row takes at least two bytes a column: the
  // window's count of lines, scaled to the input, saves the vectors
  // regrowing, and the caps keep a file of blank lines from reserving 56
  // bytes for each of them, and a huge file from reserving past the limit.
  const std::size_t offset = line_.data() - text_.data();
  const std::size_t rest = text_.size() - offset;
  remaining = std::max(remaining > offset ? remaining - offset : 0, rest);
  const double lines =
      static_cast<double>(std::count(text_.end() - rest, text_.end(), '\n'));
  const double scaled =
      rest == 0 ? 0.0 : lines * static_cast<double>(remaining) / rest;
  const std::size_t estimate =
      std::min(static_cast<std::size_t>(scaled),
               remaining / (2 * static_cast<std::size_t>(num_columns_))) +
      1;
  dataset_.Reserve(std::min(estimate, limits_.max_points));
}

Status Parser::Feed(std::string_view window, bool at_end, std::size_t remaining,
                    std::size_t* consumed) {
  text_ = window;
  at_end_ = at_end;
  pos_ = 0;
  Status status;
  while (NextContentLine(&status)) {
    if (!status.ok()) return status;
    if (header_line_ == 0) {
      if (mode_ == Mode::kCount) {
        header_line_ = line_number_;
      } else {
        status = ParseHeader();
        if (!status.ok()) return status;
      }
      continue;
    }
    if (num_rows_ == limits_.max_points) {
      return Error(line_.data(),
                   "more than " + std::to_string(limits_.max_points) +
                       " points (data rows): the limit that keeps a file "
                       "from exhausting memory (calibrating takes about 450 "
                       "bytes a point); raise it with " +
                       std::string(limits_.max_points_option) +
                       " N if this machine has the memory");
    }
    if (mode_ != Mode::kCount) {
      if (!reserved_) {
        reserved_ = true;
        Reserve(remaining);
      }
      status = ParseRow(&dataset_);
      if (!status.ok()) return status;
    }
    ++num_rows_;
  }
  *consumed = std::min(pos_, window.size());
  input_bytes_ += *consumed;
  if (*consumed > 0) last_byte_ = window[*consumed - 1];
  return Status::Ok();
}

Status Parser::Finish(Dataset* out) {
  if (mode_ == Mode::kCount) return Status::Ok();  // The real reader says.
  if (header_line_ == 0) {
    return ErrorAtEnd(
        std::string(input_bytes_ == 0 ? "empty file"
                                      : "only comments and blank lines") +
        "; expected a header row naming the columns (" + kAllColumns + ")");
  }
  if (num_rows_ == 0 && mode_ == Mode::kDataset) {
    return ErrorAtEnd("no data rows after the header on line " +
                      std::to_string(header_line_));
  }
  if (out != nullptr) std::swap(*out, dataset_);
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

// The read buffer: at first the input's size if known (to see its end at
// once) or kFirstBufferBytes, doubled while a line does not fit, up to a
// read and the longest line.
constexpr std::size_t kFirstBufferBytes = std::size_t{64} << 10;
constexpr std::size_t kMaxBufferBytes =
    (std::size_t{1} << 20) + kMaxCsvLineBytes;

// Feeds `parser` what `read` delivers, a window at a time; `size_hint` is
// the input's size if known (0 if not).
Status Stream(const CsvChunkReader& read, std::size_t size_hint, Parser* parser,
              Dataset* out) {
  std::size_t capacity = std::min(
      kMaxBufferBytes, size_hint > 0 ? size_hint + 1 : kFirstBufferBytes);
  std::unique_ptr<char[]> buffer(new char[capacity]);
  std::size_t begin = 0;   // Of the bytes not parsed yet.
  std::size_t end = 0;     // Of the bytes read.
  std::size_t offset = 0;  // Of buffer[0] in the input.
  bool at_end = false;
  while (!at_end) {
    if (end == capacity) {
      if (begin > 0) {  // The line left over moves to the front.
        std::memmove(buffer.get(), buffer.get() + begin, end - begin);
        offset += begin;
        end -= begin;
        begin = 0;
      } else {
        // Never past kMaxBufferBytes: Feed refuses a line longer than
        // kMaxCsvLineBytes before.
        const std::size_t grown = std::min(kMaxBufferBytes, 2 * capacity);
        std::unique_ptr<char[]> bigger(new char[grown]);
        std::memcpy(bigger.get(), buffer.get(), end);
        buffer = std::move(bigger);
        capacity = grown;
      }
    }
    std::size_t size = 0;
    Status status = read(buffer.get() + end, capacity - end, &size);
    if (!status.ok()) return status;
    if (size > capacity - end) {
      return Status::InvalidArgument(
          "CSV reader: a read returned more bytes than asked for");
    }
    at_end = size == 0;
    end += size;
    std::size_t consumed = 0;
    const std::size_t position = offset + begin;
    status = parser->Feed(
        std::string_view(buffer.get() + begin, end - begin), at_end,
        size_hint > position ? size_hint - position : 0, &consumed);
    if (!status.ok()) return status;
    begin += consumed;
  }
  return parser->Finish(out);
}

std::string ErrnoMessage(const char* what, const std::string& path, int error) {
  return std::string(what) + " '" + path + "': " + std::strerror(error);
}

// Stream() from the file at `path`.
Status StreamFile(const std::string& path, Parser* parser, Dataset* out) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return Status::IoError(ErrnoMessage("cannot open", path, errno));
  struct FdCloser {
    int fd;
    FdCloser(const FdCloser&) = delete;
    FdCloser& operator=(const FdCloser&) = delete;
    FdCloser(FdCloser&&) = delete;
    FdCloser& operator=(FdCloser&&) = delete;
    ~FdCloser() { ::close(fd); }
  } closer{fd};
  struct stat st {};
  if (::fstat(fd, &st) != 0) {
    return Status::IoError(ErrnoMessage("cannot stat", path, errno));
  }
  if (S_ISDIR(st.st_mode)) {
    return Status::IoError("cannot read '" + path + "': is a directory");
  }
  const std::size_t size_hint = S_ISREG(st.st_mode) && st.st_size > 0
                                    ? static_cast<std::size_t>(st.st_size)
                                    : 0;  // Pipes and /proc files report 0.
  auto read = [fd, &path](char* buffer, std::size_t capacity,
                          std::size_t* size) {
    while (true) {
      const ssize_t n = ::read(fd, buffer, capacity);
      if (n >= 0) {
        *size = static_cast<std::size_t>(n);
        return Status::Ok();
      }
      if (errno != EINTR) {
        return Status::IoError(ErrnoMessage("cannot read", path, errno));
      }
    }
  };
  return Stream(read, size_hint, parser, out);
}

}  // namespace

Status ParseDatasetCsv(std::string_view text, std::string_view source_name,
                       Dataset* dataset, const CsvReadLimits& limits) {
  if (dataset == nullptr) {
    return Status::InvalidArgument("ParseDatasetCsv: dataset is null");
  }
  return Parser(source_name, limits).Parse(text, dataset);
}

Status ReadDatasetCsvStream(const CsvChunkReader& read,
                            std::string_view source_name, Dataset* dataset,
                            const CsvReadLimits& limits) {
  if (dataset == nullptr) {
    return Status::InvalidArgument("ReadDatasetCsvStream: dataset is null");
  }
  Parser parser(source_name, limits);
  return Stream(read, /*size_hint=*/0, &parser, dataset);
}

Status ReadDatasetCsv(const std::string& path, Dataset* dataset,
                      const CsvReadLimits& limits) {
  if (dataset == nullptr) {
    return Status::InvalidArgument("ReadDatasetCsv: dataset is null");
  }
  Parser parser(path, limits);
  return StreamFile(path, &parser, dataset);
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

namespace {

// Parses into a DatasetRows with `parse(parser, dataset)`.
template <typename ParseFn>
Status ParseRows(std::string_view source_name, const CsvReadLimits& limits,
                 DatasetRows* rows, ParseFn parse) {
  DatasetRows staged;
  staged.source = std::string(source_name);
  Parser parser(source_name, limits, Mode::kRows, &staged);
  Status status = parse(&parser, &staged.dataset);
  if (!status.ok()) return status;
  std::swap(*rows, staged);
  return Status::Ok();
}

}  // namespace

Status ParseDatasetCsvRows(std::string_view text, std::string_view source_name,
                           DatasetRows* rows, const CsvReadLimits& limits) {
  if (rows == nullptr) {
    return Status::InvalidArgument("ParseDatasetCsvRows: rows is null");
  }
  return ParseRows(source_name, limits, rows,
                   [text](Parser* parser, Dataset* dataset) {
                     return parser->Parse(text, dataset);
                   });
}

Status ReadDatasetCsvRowsStream(const CsvChunkReader& read,
                                std::string_view source_name, DatasetRows* rows,
                                const CsvReadLimits& limits) {
  if (rows == nullptr) {
    return Status::InvalidArgument("ReadDatasetCsvRowsStream: rows is null");
  }
  return ParseRows(source_name, limits, rows,
                   [&read](Parser* parser, Dataset* dataset) {
                     return Stream(read, /*size_hint=*/0, parser, dataset);
                   });
}

Status ReadDatasetCsvRows(const std::string& path, DatasetRows* rows,
                          const CsvReadLimits& limits) {
  if (rows == nullptr) {
    return Status::InvalidArgument("ReadDatasetCsvRows: rows is null");
  }
  return ParseRows(path, limits, rows,
                   [&path](Parser* parser, Dataset* dataset) {
                     return StreamFile(path, parser, dataset);
                   });
}

Status CheckCsvFileLimits(const std::string& path,
                          const CsvReadLimits& limits) {
  Parser parser(path, limits, Mode::kCount);
  return StreamFile(path, &parser, nullptr);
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
