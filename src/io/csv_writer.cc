// Writing datasets as CSV (FormatDatasetCsv, WriteDatasetCsv).
#include <charconv>
#include <cstddef>
#include <string>

#include "probecal/io/atomic_file.h"
#include "probecal/io/csv.h"  // IWYU pragma: associated

namespace probecal {
namespace {

// Longest shortest-form double: "-2.2250738585072014e-308" is 24 characters.
constexpr std::size_t kMaxRowChars = 6 * 25 + 2 * 12 + 1;

char* AppendRow(const Dataset& dataset, std::size_t i, char* out) {
  const Eigen::Vector3d& s = dataset.scale_in_machine[i];
  const Eigen::Vector3d& p = dataset.deflection_in_probe[i];
  const double values[6] = {s.x(), s.y(), s.z(), p.x(), p.y(), p.z()};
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

}  // namespace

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

}  // namespace probecal
