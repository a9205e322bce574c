// The points column mapper, over the CSV line reader.
#include "probecal/io/points_csv.h"

#include <array>
#include <cstddef>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "io/csv_lines.h"
#include "probecal/io/atomic_file.h"

namespace probecal {
namespace {

constexpr std::array<std::string_view, 3> kNames = {"x", "y", "z"};
constexpr char kColumns[] = "; a point file has the columns x, y, z";

// Point files have no line limit and name no control byte.
internal::CsvLineOptions PointsOptions() {
  internal::CsvLineOptions options;
  options.max_line_bytes = 0;
  options.name_control_bytes = false;
  return options;
}

class PointsParser final : public internal::CsvWindowParser {
 public:
  PointsParser(std::string_view source_name,
               std::vector<Eigen::Vector3d>* out)
      : lines_(source_name, PointsOptions()), out_(out) {}

  Status Feed(std::string_view window, bool at_end, std::size_t /*remaining*/,
              std::size_t* consumed) override {
    return lines_.ReadWindow(window, at_end, consumed, [this] {
      if (lines_.at_header()) return ParseHeader();
      Eigen::Vector3d p;
      Status status = ParseRow(&p);
      if (status.ok()) points_.push_back(p);
      return status;
    });
  }

  Status Finish() override {
    if (lines_.header_line() == 0) {
      return lines_.NoHeaderError(
          "a header row naming the columns x, y, z");
    }
    if (points_.empty()) return lines_.NoRowsError();
    out_->swap(points_);
    return Status::Ok();
  }

 private:
  Status ParseHeader();
  Status ParseRow(Eigen::Vector3d* point) const;

  internal::CsvLineReader lines_;
  std::vector<Eigen::Vector3d>* out_;
  std::vector<Eigen::Vector3d> points_;
  int slot_of_column_[3] = {0, 1, 2};
};

Status PointsParser::ParseHeader() {
  const std::string_view line = lines_.line();
  std::array<const char*, 3> seen{};  // Where each name appeared.
  std::size_t begin = 0;
  int column = 0;
  while (true) {
    const std::size_t comma = line.find(',', begin);
    const std::string_view name =
        internal::CsvFieldAt(line.data() + begin, line.data() + line.size());
    const char* where = name.data();
    const int slot = internal::FindCsvName(
        kNames, name, internal::NameCase::kIgnoreAsciiCase);
    if (slot < 0) {
      const std::string hint =
          internal::LooksLikeNumber(name) ? " (is the header row missing?)"
                                          : "";
      return lines_.Error(
          where, (name.empty() ? std::string("empty column name")
                               : "unknown column " +
                                     internal::QuoteCsvField(name)) +
                     " in the header" + kColumns + hint);
    }
    if (seen[slot] != nullptr) {
      return lines_.DuplicateColumnError(where, name, seen[slot]);
    }
    seen[slot] = where;
    slot_of_column_[column++] = slot;
    if (comma == std::string_view::npos) break;
    if (column == 3) {
      return lines_.Error(line.data() + comma + 1,
                          std::string("too many columns in the header") +
                              kColumns);
    }
    begin = comma + 1;
  }
  std::string missing;
  for (int slot = 0; slot < 3; ++slot) {
    if (seen[slot] == nullptr) {
      missing += (missing.empty() ? "" : ", ") + std::string(kNames[slot]);
    }
  }
  if (!missing.empty()) {
    return lines_.Error(line.data(),
                        "header lacks column(s) " + missing + kColumns);
  }
  return Status::Ok();
}

// The field count is checked before each field's value.
Status PointsParser::ParseRow(Eigen::Vector3d* point) const {
  const std::string_view line = lines_.line();
  const char* const end = line.data() + line.size();
  std::size_t begin = 0;
  for (int column = 0; column < 3; ++column) {
    const std::size_t comma = line.find(',', begin);
    if (comma == std::string_view::npos && column < 2) {
      return lines_.FieldCountError(end, /*too_many=*/false, "3 (x, y, z)",
                                    static_cast<std::size_t>(column) + 1);
    }
    if (comma != std::string_view::npos && column == 2) {
      std::size_t found = 4;
      for (std::size_t c = comma + 1; c < line.size(); ++c) {
        found += line[c] == ',';
      }
      return lines_.FieldCountError(line.data() + comma + 1,
                                    /*too_many=*/true, "3 (x, y, z)", found);
    }
    const int slot = slot_of_column_[column];
    Status status = lines_.ParseDouble(
        internal::CsvFieldAt(line.data() + begin, end), kNames[slot],
        &(*point)(slot));
    if (!status.ok()) return status;
    begin = comma + 1;
  }
  return Status::Ok();
}

}  // namespace

Status ParsePointsCsv(std::string_view text, std::string_view source_name,
                      std::vector<Eigen::Vector3d>* points) {
  if (points == nullptr) {
    return Status::InvalidArgument("ParsePointsCsv: points is null");
  }
  PointsParser parser(source_name, points);
  return internal::ParseCsvText(text, &parser);
}

Status ReadPointsCsv(const std::string& path,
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
