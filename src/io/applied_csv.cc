#include "probecal/io/applied_csv.h"

#include <charconv>
#include <cstddef>
#include <string>
#include <string_view>
#include <utility>

#include "io/csv_lines.h"
#include "probecal/io/atomic_file.h"

namespace probecal {
namespace {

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
            std::to_string(internal::CsvFieldColumn(rows.header,
                                                    static_cast<int>(c))) +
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
