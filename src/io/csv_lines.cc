#include "io/csv_lines.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <memory>
#include <system_error>
#include <utility>

namespace probecal::internal {
namespace {

bool IsContinuationByte(char c) {
  return (static_cast<unsigned char>(c) & 0xC0) == 0x80;
}

// Characters in [begin, end): bytes less UTF-8 continuation bytes.
std::size_t CountChars(const char* begin, const char* end) {
  std::size_t chars = 0;
  for (const char* p = begin; p < end; ++p) chars += !IsContinuationByte(*p);
  return chars;
}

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

const char* ControlName(unsigned char c) {
  static constexpr const char* kNames[32] = {
      "NUL", "SOH", "STX", "ETX", "EOT", "ENQ", "ACK", "BEL",
      "BS",  "HT",  "LF",  "VT",  "FF",  "CR",  "SO",  "SI",
      "DLE", "DC1", "DC2", "DC3", "DC4", "NAK", "SYN", "ETB",
      "CAN", "EM",  "SUB", "ESC", "FS",  "GS",  "RS",  "US"};
  return c < 32 ? kNames[c] : "DEL";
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

std::size_t LineLimit(const CsvLineOptions& options) {
  return options.max_line_bytes == 0 ? std::numeric_limits<std::size_t>::max()
                                     : options.max_line_bytes;
}

}  // namespace

// --- Fields ------------------------------------------------------------------

std::string_view TrimCsvBlanks(std::string_view s) {
  while (!s.empty() && IsCsvBlank(s.front())) s.remove_prefix(1);
  while (!s.empty() && IsCsvBlank(s.back())) s.remove_suffix(1);
  return s;
}

std::string_view CsvFieldAt(const char* begin, const char* end) {
  const char* comma =
      static_cast<const char*>(std::memchr(begin, ',', end - begin));
  const std::string_view field = TrimCsvBlanks(
      std::string_view(begin, (comma ? comma : end) - begin));
  return field.empty() ? std::string_view(begin, 0) : field;
}

std::string QuoteCsvField(std::string_view s) {
  constexpr std::size_t kMax = 40;
  if (s.size() <= kMax) return "'" + std::string(s) + "'";
  std::size_t cut = kMax;
  while (cut > 0 && IsContinuationByte(s[cut])) --cut;
  return "'" + std::string(s.substr(0, cut)) + "...'";
}

bool LooksLikeNumber(std::string_view name) {
  if (name.empty()) return false;
  const char c = name.front();
  return std::isdigit(static_cast<unsigned char>(c)) || c == '-' || c == '+' ||
         c == '.';
}

int FindCsvName(const std::string_view* names, std::size_t count,
                std::string_view name, NameCase name_case) {
  for (std::size_t i = 0; i < count; ++i) {
    if (name_case == NameCase::kExact ? names[i] == name
                                      : EqualsIgnoringCase(names[i], name)) {
      return static_cast<int>(i);
    }
  }
  return -1;
}

std::size_t CsvColumn(std::string_view line, const char* where) {
  return 1 + CountChars(line.data(), where);
}

std::size_t CsvFieldColumn(std::string_view line, int field) {
  std::size_t i = 0;
  for (int f = 0; f < field && i < line.size(); ++i) {
    if (line[i] == ',') ++f;
  }
  while (i < line.size() && IsCsvBlank(line[i])) ++i;
  return CsvColumn(line, line.data() + i);
}

// --- Lines -------------------------------------------------------------------

CsvLineOptions CsvLineOptionsFor(const CsvReadLimits& limits) {
  CsvLineOptions options;
  options.max_rows = limits.max_points;
  options.max_rows_option = limits.max_points_option;
  return options;
}

void CsvLineReader::StartWindow(std::string_view window, bool at_end) {
  text_ = window;
  at_end_ = at_end;
  pos_ = 0;
}

std::size_t CsvLineReader::EndWindow() {
  const std::size_t consumed = std::min(pos_, text_.size());
  input_bytes_ += consumed;
  if (consumed > 0) last_byte_ = text_[consumed - 1];
  text_ = std::string_view();
  pos_ = 0;
  return consumed;
}

bool CsvLineReader::NextLine() {
  if (pos_ >= text_.size()) return false;
  const char* begin = text_.data() + pos_;
  const std::size_t rest = text_.size() - pos_;
  const void* newline = std::memchr(begin, '\n', rest);
  // A line without its LF yet waits for the next window, unless it is
  // already too long (NextContentLine says so).
  if (newline == nullptr && !at_end_ && rest <= LineLimit(options_)) {
    return false;
  }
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

bool CsvLineReader::NextContentLine(Status* status) {
  while (NextLine()) {
    if (line_bytes_ > LineLimit(options_)) {
      *status = Error(line_.data(),
                      "line longer than " +
                          std::to_string(options_.max_line_bytes) +
                          " bytes; a CSV row is far shorter (is this a text "
                          "file with line breaks?)");
      return true;
    }
    if (!line_.empty() && line_.back() == '\r') line_.remove_suffix(1);
    if (options_.check_bytes) {
      Status checked = CheckLine();
      if (!checked.ok()) {
        *status = std::move(checked);
        return true;
      }
    }
    const char* c = line_.data();
    const char* const end = c + line_.size();
    while (c < end && IsCsvBlank(*c)) ++c;
    if (c == end || *c == '#') continue;
    if (header_line_ == 0) {
      header_line_ = line_number_;
    } else if (num_rows_ == options_.max_rows) {
      *status = Error(line_.data(),
                      "more than " + std::to_string(options_.max_rows) +
                          " points (data rows): the limit that keeps a file "
                          "from exhausting memory (calibrating takes about "
                          "450 bytes a point); raise it with " +
                          std::string(options_.max_rows_option) +
                          " N if this machine has the memory");
    } else {
      ++num_rows_;
    }
    return true;
  }
  return false;
}

Status CsvLineReader::CheckBytes(const char* begin, const char* end) const {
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
    std::string message = std::string("not a text file: control byte ") + hex;
    if (options_.name_control_bytes) {
      message += std::string(" (") + ControlName(u) + ")";
    }
    return Error(c, message);
  }
  return Status::Ok();
}

Status CsvLineReader::CheckLine() const {
  // Eight bytes at a time, the common case (no tab, no bad byte) without a
  // branch a byte.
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

Status CsvLineReader::Error(const char* where,
                            const std::string& message) const {
  return Status::ParseError(std::string(source_) + ":" +
                            std::to_string(line_number_) + ":" +
                            std::to_string(CsvColumn(line_, where)) + ": " +
                            message);
}

Status CsvLineReader::ErrorAtEnd(const std::string& message) const {
  // The bytes read: the windows before, and this one as far as read.
  const std::size_t in_window = std::min(pos_, text_.size());
  const std::size_t bytes = input_bytes_ + in_window;
  const char last = in_window > 0 ? text_[in_window - 1] : last_byte_;
  const bool ends_with_newline = bytes > 0 && last == '\n';
  const std::size_t line =
      line_number_ == 0 ? 1 : line_number_ + (ends_with_newline ? 1 : 0);
  const std::size_t column =
      ends_with_newline || line_number_ == 0
          ? 1
          : CsvColumn(line_, line_.data() + line_.size());
  return Status::ParseError(std::string(source_) + ":" + std::to_string(line) +
                            ":" + std::to_string(column) + ": " + message);
}

Status CsvLineReader::NoHeaderError(const std::string& expected) const {
  const bool empty = input_bytes_ + std::min(pos_, text_.size()) == 0;
  return ErrorAtEnd(
      std::string(empty ? "empty file" : "only comments and blank lines") +
      "; expected " + expected);
}

Status CsvLineReader::NoRowsError() const {
  return ErrorAtEnd("no data rows after the header on line " +
                    std::to_string(header_line_));
}

Status CsvLineReader::DuplicateColumnError(const char* where,
                                           std::string_view name,
                                           const char* first) const {
  return Error(where, "duplicated column " + QuoteCsvField(name) +
                          " (first at column " +
                          std::to_string(CsvColumn(line_, first)) + ")");
}

Status CsvLineReader::FieldCountError(const char* where, bool too_many,
                                      const std::string& expected,
                                      std::size_t found) const {
  return Error(where, std::string(too_many ? "too many" : "too few") +
                          " fields: expected " + expected +
                          " as in the header on line " +
                          std::to_string(header_line_) + ", found " +
                          std::to_string(found));
}

// Messages are built on the error paths only.
Status CsvLineReader::ParseDouble(std::string_view field,
                                  std::string_view column,
                                  double* value) const {
  if (field.empty()) {
    return Error(field.data(), "empty field in column " + std::string(column) +
                                   "; expected a number");
  }
  const auto [ptr, ec] = FromCharsAfterPlus(field, value);
  if (ec == std::errc::result_out_of_range) {
    return Error(field.data(), "number " + QuoteCsvField(field) +
                                   " in column " + std::string(column) +
                                   " is out of the range of a double");
  }
  if (ec != std::errc() || ptr != field.data() + field.size()) {
    return Error(field.data(), "expected a number in column " +
                                   std::string(column) + ", got " +
                                   QuoteCsvField(field));
  }
  if (!std::isfinite(*value)) {
    return Error(field.data(), "non-finite value " + QuoteCsvField(field) +
                                   " in column " + std::string(column) +
                                   "; expected a finite number");
  }
  return Status::Ok();
}

// --- Input -------------------------------------------------------------------

namespace {

// The read buffer: at first the input's size if known (to see its end at
// once) or kFirstBufferBytes, doubled while a line does not fit, up to a
// read and the longest line.
constexpr std::size_t kFirstBufferBytes = std::size_t{64} << 10;
constexpr std::size_t kMaxBufferBytes =
    (std::size_t{1} << 20) + kMaxCsvLineBytes;

std::string ErrnoMessage(const char* what, const std::string& path, int error) {
  return std::string(what) + " '" + path + "': " + std::strerror(error);
}

}  // namespace

Status StreamCsv(const CsvChunkReader& read, std::size_t size_hint,
                 CsvWindowParser* parser) {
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
        // Never past kMaxBufferBytes: a parser refuses a line longer than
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
  return parser->Finish();
}

Status StreamCsvFile(const std::string& path, CsvWindowParser* parser) {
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
  return StreamCsv(read, size_hint, parser);
}

Status ParseCsvText(std::string_view text, CsvWindowParser* parser) {
  std::size_t consumed = 0;
  Status status = parser->Feed(text, /*at_end=*/true, text.size(), &consumed);
  return status.ok() ? parser->Finish() : status;
}

}  // namespace probecal::internal
