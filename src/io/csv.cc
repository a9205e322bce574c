// The dataset column mapper: the dataset format (Dataset) and apply's
// pass-through of it (DatasetRows), over the CSV line reader.
#include "probecal/io/csv.h"

#include <algorithm>
#include <array>
#include <charconv>
#include <climits>
#include <cmath>
#include <cstddef>
#include <cstring>
#include <string>
#include <string_view>
#include <system_error>
#include <type_traits>
#include <utility>
#include <vector>

#include "io/csv_lines.h"

namespace probecal {
namespace {

using internal::CsvFieldAt;
using internal::CsvLineReader;
using internal::IsCsvBlank;
using internal::QuoteCsvField;

// Column slots, in the order FormatDatasetCsv writes them.
enum Slot { kSx, kSy, kSz, kPx, kPy, kPz, kGroup, kOrientation, kNumSlots };
constexpr int kNumRequired = 6;
constexpr std::array<std::string_view, kNumSlots> kSlotNames = {
    "sx", "sy", "sz", "px", "py", "pz", "group", "orientation"};
constexpr char kAllColumns[] = "sx, sy, sz, px, py, pz, group, orientation";
// A column kept as text (DatasetRows): not one of the slots.
constexpr int kExtraSlot = kNumSlots;

// Parses a Dataset or, with `rows`, a DatasetRows (other columns kept as
// text, each row's text and line number recorded; `rows` starts empty).
class DatasetParser final : public internal::CsvWindowParser {
 public:
  // With `line_numbers`, each row's 1-based line number too.
  DatasetParser(std::string_view source_name, const CsvReadLimits& limits,
                Dataset* out, DatasetRows* rows = nullptr,
                DatasetLines* line_numbers = nullptr)
      : lines_(source_name, internal::CsvLineOptionsFor(limits)),
        max_points_(limits.max_points),
        out_(out),
        rows_(rows),
        line_numbers_out_(line_numbers) {}

  Status Feed(std::string_view window, bool at_end, std::size_t remaining,
              std::size_t* consumed) override;
  Status Finish() override;

 private:
  // Reserves the dataset's arrays from the density of lines at the line.
  void Reserve(std::size_t remaining);
  Status ParseHeader();
  Status ParseRow();
  Status ParseId(std::string_view field, int slot, int* value) const;

  CsvLineReader lines_;
  std::size_t max_points_;
  int num_columns_ = 0;
  // slot_of_column_[i]: which quantity the i-th field holds (kExtraSlot: a
  // column kept as text).
  std::vector<int> slot_of_column_;
  Dataset* out_;
  DatasetRows* rows_;  // Non-null: keep other columns and the rows' text.
  DatasetLines* line_numbers_out_;  // Non-null: fill on success.
  DatasetLines line_numbers_;
  Dataset dataset_;
  bool reserved_ = false;
};

Status DatasetParser::ParseHeader() {
  const std::string_view line = lines_.line();
  std::array<const char*, kNumSlots> seen_at{};  // Where each name appeared.
  const char* const end = line.data() + line.size();
  const char* field_begin = line.data();
  while (true) {
    const char* comma = static_cast<const char*>(
        std::memchr(field_begin, ',', end - field_begin));
    const std::string_view name = CsvFieldAt(field_begin, end);
    const char* where = name.data();
    if (name.empty()) {
      return lines_.Error(where,
                          "empty column name in the header; expected one of " +
                              std::string(kAllColumns));
    }
    using internal::NameCase;
    const int slot = internal::FindCsvName(kSlotNames, name, NameCase::kExact);
    const bool known_but_for_case =
        slot < 0 && internal::FindCsvName(kSlotNames, name,
                                          NameCase::kIgnoreAsciiCase) >= 0;
    if (slot < 0 && rows_ != nullptr && !known_but_for_case) {
      // Kept as text; a name given twice would be ambiguous downstream.
      for (std::size_t c = 0; c < rows_->columns.size(); ++c) {
        if (rows_->columns[c] == name) {
          return lines_.Error(where, "duplicated column " +
                                         QuoteCsvField(name) +
                                         " (first at field " +
                                         std::to_string(c + 1) + ")");
        }
      }
      slot_of_column_.push_back(kExtraSlot);
      ++num_columns_;
      rows_->columns.emplace_back(name);
      if (comma == nullptr) break;
      field_begin = comma + 1;
      continue;
    }
    if (slot < 0) {
      std::string hint;
      if (internal::LooksLikeNumber(name)) {
        hint = " (is the header row missing?)";
      } else if (std::any_of(name.begin(), name.end(),
                             [](char c) { return c >= 'A' && c <= 'Z'; })) {
        hint = " (column names are lower case)";
      }
      return lines_.Error(where, "unknown column " + QuoteCsvField(name) +
                                     "; expected one of " + kAllColumns +
                                     hint);
    }
    if (seen_at[slot] != nullptr) {
      return lines_.DuplicateColumnError(where, name, seen_at[slot]);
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
    const bool numeric = rows_ != nullptr && !rows_->columns.empty() &&
                         internal::LooksLikeNumber(rows_->columns.front());
    return lines_.Error(line.data(),
                        "header lacks required column(s) " + missing +
                            "; a dataset needs sx, sy, sz, px, py, pz" +
                            (numeric ? " (is the header row missing?)" : ""));
  }
  if (rows_ != nullptr) {
    rows_->header.assign(line.data(), line.size());
    rows_->header_line = lines_.line_number();
  }
  return Status::Ok();
}

Status DatasetParser::ParseId(std::string_view field, int slot,
                              int* value) const {
  const std::string column(kSlotNames[slot]);
  if (field.empty()) {
    return lines_.Error(field.data(), "empty field in column " + column +
                                          "; expected a non-negative integer");
  }
  const char* const last = field.data() + field.size();
  const auto [ptr, ec] = internal::FromCharsAfterPlus(field, value);
  const bool parsed = ec == std::errc() && ptr == last;
  const bool out_of_range = ec == std::errc::result_out_of_range && ptr == last;
  if ((parsed && *value < 0) || (out_of_range && field.front() == '-')) {
    return lines_.Error(field.data(), "negative value " + QuoteCsvField(field) +
                                          " in column " + column +
                                          "; expected a non-negative integer");
  }
  if (out_of_range) {
    return lines_.Error(field.data(), "integer " + QuoteCsvField(field) +
                                          " in column " + column +
                                          " is out of range (at most " +
                                          std::to_string(INT_MAX) + ")");
  }
  if (!parsed) {
    return lines_.Error(field.data(),
                        "expected a non-negative integer in column " + column +
                            ", got " + QuoteCsvField(field));
  }
  return Status::Ok();
}

// Parses one field starting at `p`, stores it and returns the end of the
// field (its comma or `end`), or nullptr if the field is bad. The fast path
// lets from_chars find the end of the number: no separate comma search, no
// trimming, no allocation.
template <typename T>
const char* ParseFieldFast(const char* p, const char* end, T* value) {
  while (p < end && IsCsvBlank(*p)) ++p;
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
  while (q < end && IsCsvBlank(*q)) ++q;
  return q == end || *q == ',' ? q : nullptr;
}

Status DatasetParser::ParseRow() {
  const std::string_view line = lines_.line();
  double values[kNumRequired];
  int ids[2] = {0, 0};  // group, orientation: 0 when the column is absent.
  const char* const end = line.data() + line.size();
  const char* field_begin = line.data();
  bool more_fields = true;  // False once the last field was read.
  for (int column = 0; column < num_columns_; ++column) {
    if (!more_fields) {
      return lines_.FieldCountError(end, /*too_many=*/false,
                                    std::to_string(num_columns_),
                                    static_cast<std::size_t>(column));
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
      const std::string_view field = CsvFieldAt(field_begin, end);
      double unused_double = 0.0;
      int unused_int = 0;
      Status status =
          slot < kNumRequired
              ? lines_.ParseDouble(field, kSlotNames[slot], &unused_double)
              : ParseId(field, slot, &unused_int);
      if (status.ok()) {  // Cannot happen: both paths accept the same text.
        status = lines_.Error(field.data(),
                              "unexpected field " + QuoteCsvField(field));
      }
      return status;
    }
    if (slot == kOrientation && ids[1] > kMaxOrientationId) {
      while (field_begin < end && IsCsvBlank(*field_begin)) ++field_begin;
      return lines_.Error(field_begin,
                          "orientation " + std::to_string(ids[1]) +
                              " is out of range: head orientations are "
                              "numbered 0 to " +
                              std::to_string(kMaxOrientationId));
    }
    more_fields = field_end != end;
    field_begin = more_fields ? field_end + 1 : end;
  }
  if (more_fields) {
    const std::size_t found =
        num_columns_ + 1 + std::count(field_begin, end, ',');
    return lines_.FieldCountError(field_begin, /*too_many=*/true,
                                  std::to_string(num_columns_), found);
  }
  dataset_.scale_in_machine.emplace_back(values[kSx], values[kSy],
                                         values[kSz]);
  dataset_.deflection_in_probe.emplace_back(values[kPx], values[kPy],
                                            values[kPz]);
  dataset_.group.push_back(ids[0]);
  dataset_.orientation.push_back(ids[1]);
  if (rows_ != nullptr) {
    rows_->text.append(line.data(), line.size());
    rows_->row_end.push_back(rows_->text.size());
    rows_->line.push_back(lines_.line_number());
  }
  if (line_numbers_out_ != nullptr) {
    line_numbers_.Append(lines_.line_number());
  }
  return Status::Ok();
}

void DatasetParser::Reserve(std::size_t remaining) {
  // At most one row a line, and a row takes at least two bytes a column: the
  // window's count of lines, scaled to the input, saves the vectors
  // regrowing, and the caps keep a file of blank lines from reserving 56
  // bytes for each of them, and a huge file from reserving past the limit.
  const std::string_view text = lines_.window();
  const std::size_t offset = lines_.line().data() - text.data();
  const std::size_t rest = text.size() - offset;
  remaining = std::max(remaining > offset ? remaining - offset : 0, rest);
  const double lines =
      static_cast<double>(std::count(text.end() - rest, text.end(), '\n'));
  const double scaled =
      rest == 0 ? 0.0 : lines * static_cast<double>(remaining) / rest;
  const std::size_t estimate =
      std::min(static_cast<std::size_t>(scaled),
               remaining / (2 * static_cast<std::size_t>(num_columns_))) +
      1;
  dataset_.Reserve(std::min(estimate, max_points_));
}

Status DatasetParser::Feed(std::string_view window, bool at_end,
                           std::size_t remaining, std::size_t* consumed) {
  return lines_.ReadWindow(window, at_end, consumed, [this, remaining] {
    if (lines_.at_header()) return ParseHeader();
    if (!reserved_) {
      reserved_ = true;
      Reserve(remaining);
    }
    return ParseRow();
  });
}

Status DatasetParser::Finish() {
  if (lines_.header_line() == 0) {
    return lines_.NoHeaderError(
        std::string("a header row naming the columns (") + kAllColumns + ")");
  }
  if (lines_.num_rows() == 0 && rows_ == nullptr) return lines_.NoRowsError();
  if (out_ != nullptr) std::swap(*out_, dataset_);
  if (line_numbers_out_ != nullptr) std::swap(*line_numbers_out_, line_numbers_);
  return Status::Ok();
}

// Counts the rows of any CSV against the limits (CheckCsvFileLimits).
class RowCounter final : public internal::CsvWindowParser {
 public:
  RowCounter(std::string_view source_name, const CsvReadLimits& limits)
      : lines_(source_name, Options(limits)) {}

  Status Feed(std::string_view window, bool at_end, std::size_t /*remaining*/,
              std::size_t* consumed) override {
    return lines_.ReadWindow(window, at_end, consumed, [] {
      return Status::Ok();  // The reader checks the limits.
    });
  }
  Status Finish() override { return Status::Ok(); }  // The real reader says.

 private:
  static internal::CsvLineOptions Options(const CsvReadLimits& limits) {
    internal::CsvLineOptions options = internal::CsvLineOptionsFor(limits);
    options.check_bytes = false;  // The limits only.
    return options;
  }

  CsvLineReader lines_;
};

// Parses into a DatasetRows with `parse(parser)`.
template <typename ParseFn>
Status ParseRows(std::string_view source_name, const CsvReadLimits& limits,
                 DatasetRows* rows, ParseFn parse) {
  DatasetRows staged;
  staged.source = std::string(source_name);
  DatasetParser parser(source_name, limits, &staged.dataset, &staged);
  Status status = parse(&parser);
  if (!status.ok()) return status;
  std::swap(*rows, staged);
  return Status::Ok();
}

}  // namespace

Status ParseDatasetCsv(std::string_view text, std::string_view source_name,
                       Dataset* dataset, const CsvReadLimits& limits,
                       DatasetLines* lines) {
  if (dataset == nullptr) {
    return Status::InvalidArgument("ParseDatasetCsv: dataset is null");
  }
  DatasetParser parser(source_name, limits, dataset, nullptr, lines);
  return internal::ParseCsvText(text, &parser);
}

Status ReadDatasetCsvStream(const CsvChunkReader& read,
                            std::string_view source_name, Dataset* dataset,
                            const CsvReadLimits& limits) {
  if (dataset == nullptr) {
    return Status::InvalidArgument("ReadDatasetCsvStream: dataset is null");
  }
  DatasetParser parser(source_name, limits, dataset);
  return internal::StreamCsv(read, /*size_hint=*/0, &parser);
}

Status ReadDatasetCsv(const std::string& path, Dataset* dataset,
                      const CsvReadLimits& limits,
                      DatasetLines* lines) {
  if (dataset == nullptr) {
    return Status::InvalidArgument("ReadDatasetCsv: dataset is null");
  }
  DatasetParser parser(path, limits, dataset, nullptr, lines);
  return internal::StreamCsvFile(path, &parser);
}

std::string_view DatasetRows::Row(std::size_t i) const {
  const std::size_t begin = i == 0 ? 0 : row_end[i - 1];
  return std::string_view(text).substr(begin, row_end[i] - begin);
}

std::string DatasetRows::Location(std::size_t i, int field) const {
  std::string where = source + ":" + std::to_string(line[i]);
  if (field >= 0) {
    where += ":" + std::to_string(internal::CsvFieldColumn(Row(i), field));
  }
  return where;
}

Status ParseDatasetCsvRows(std::string_view text, std::string_view source_name,
                           DatasetRows* rows, const CsvReadLimits& limits) {
  if (rows == nullptr) {
    return Status::InvalidArgument("ParseDatasetCsvRows: rows is null");
  }
  return ParseRows(source_name, limits, rows, [text](DatasetParser* parser) {
    return internal::ParseCsvText(text, parser);
  });
}

Status ReadDatasetCsvRowsStream(const CsvChunkReader& read,
                                std::string_view source_name, DatasetRows* rows,
                                const CsvReadLimits& limits) {
  if (rows == nullptr) {
    return Status::InvalidArgument("ReadDatasetCsvRowsStream: rows is null");
  }
  return ParseRows(source_name, limits, rows, [&read](DatasetParser* parser) {
    return internal::StreamCsv(read, /*size_hint=*/0, parser);
  });
}

Status ReadDatasetCsvRows(const std::string& path, DatasetRows* rows,
                          const CsvReadLimits& limits) {
  if (rows == nullptr) {
    return Status::InvalidArgument("ReadDatasetCsvRows: rows is null");
  }
  return ParseRows(path, limits, rows, [&path](DatasetParser* parser) {
    return internal::StreamCsvFile(path, parser);
  });
}

Status CheckCsvFileLimits(const std::string& path,
                          const CsvReadLimits& limits) {
  RowCounter counter(path, limits);
  return internal::StreamCsvFile(path, &counter);
}

}  // namespace probecal
