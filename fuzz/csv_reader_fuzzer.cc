// libFuzzer target: the CSV readers over the one line reader
// (src/io/csv_lines.h): the dataset reader (include/probecal/io/csv.h) in
// both of its modes (Dataset, and DatasetRows as probecal apply reads), from
// memory and streamed in small pieces, which must agree byte for byte, and
// the points reader (include/probecal/io/points_csv.h).
//
// Besides the sanitizers, it traps on: a streamed read that differs from the
// whole-text parse, an accepted file whose dataset does not round-trip
// through FormatDatasetCsv, a DatasetRows whose arrays disagree, an accepted
// file with more rows than the limit, an error without its location, and
// accepted points that are not finite or do not read back.
#include <Eigen/Core>
#include <algorithm>
#include <charconv>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <string_view>
#include <vector>

#include "probecal/dataset.h"
#include "probecal/io/applied_csv.h"
#include "probecal/io/csv.h"
#include "probecal/io/points_csv.h"
#include "probecal/status.h"

namespace {

using probecal::CsvChunkReader;
using probecal::CsvReadLimits;
using probecal::Dataset;
using probecal::DatasetRows;
using probecal::Status;

void Check(bool condition, const char* what) {
  if (!condition) {
    std::fprintf(stderr, "csv_reader_fuzzer: %s\n", what);
    std::abort();
  }
}

bool SameBits(const Dataset& a, const Dataset& b) {
  if (a.size() != b.size() || a.group != b.group ||
      a.orientation != b.orientation) {
    return false;
  }
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (std::memcmp(a.scale_in_machine[i].data(), b.scale_in_machine[i].data(),
                    3 * sizeof(double)) != 0 ||
        std::memcmp(a.deflection_in_probe[i].data(),
                    b.deflection_in_probe[i].data(), 3 * sizeof(double)) != 0) {
      return false;
    }
  }
  return true;
}

bool SameStatus(const Status& a, const Status& b) {
  return a.code() == b.code() && a.message() == b.message();
}

// Delivers `text` in pieces of 1 to 13 bytes, sizes cycling from `seed`.
CsvChunkReader Pieces(std::string_view text, unsigned seed) {
  return [text, seed, pos = std::size_t{0}, n = 0u](
             char* buffer, std::size_t capacity, std::size_t* size) mutable {
    const std::size_t want = 1 + (seed + 7 * n++) % 13;
    *size = std::min({want, capacity, text.size() - pos});
    std::memcpy(buffer, text.data() + pos, *size);
    pos += *size;
    return Status::Ok();
  };
}

void FuzzDataset(std::string_view text, const CsvReadLimits& limits,
                 unsigned seed) {
  Dataset whole;
  const Status parsed = ParseDatasetCsv(text, "fuzz.csv", &whole, limits);
  Dataset streamed;
  const Status read = probecal::ReadDatasetCsvStream(
      Pieces(text, seed), "fuzz.csv", &streamed, limits);
  Check(SameStatus(parsed, read), "streamed status differs");
  Check(SameBits(whole, streamed), "streamed dataset differs");
  if (!parsed.ok()) {
    Check(whole.empty(), "a failed parse touched its output");
    Check(!parsed.message().empty(), "an error without a message");
    return;
  }
  Check(whole.size() <= limits.max_points, "more points than the limit");
  Check(whole.deflection_in_probe.size() == whole.size() &&
            whole.group.size() == whole.size() &&
            whole.orientation.size() == whole.size(),
        "dataset arrays differ in length");
  Dataset again;
  const Status reparsed =
      ParseDatasetCsv(probecal::FormatDatasetCsv(whole), "again.csv", &again);
  Check(reparsed.ok(), "FormatDatasetCsv output does not parse");
  Check(SameBits(whole, again), "dataset does not round-trip");
}

void FuzzRows(std::string_view text, const CsvReadLimits& limits,
              unsigned seed) {
  DatasetRows whole;
  const Status parsed =
      probecal::ParseDatasetCsvRows(text, "fuzz.csv", &whole, limits);
  DatasetRows streamed;
  const Status read = probecal::ReadDatasetCsvRowsStream(
      Pieces(text, seed), "fuzz.csv", &streamed, limits);
  Check(SameStatus(parsed, read), "streamed rows status differs");
  Check(SameBits(whole.dataset, streamed.dataset) &&
            whole.text == streamed.text && whole.header == streamed.header &&
            whole.line == streamed.line && whole.columns == streamed.columns,
        "streamed rows differ");
  if (!parsed.ok()) return;
  const std::size_t n = whole.size();
  Check(whole.dataset.size() == n && whole.row_end.size() == n,
        "rows arrays differ in length");
  Check(n <= limits.max_points, "more rows than the limit");
  for (std::size_t i = 0; i < n; ++i) {
    Check(whole.Row(i).size() <= whole.text.size(), "row out of the text");
    for (int field = -1; field <= static_cast<int>(whole.columns.size());
         ++field) {
      Check(!whole.Location(i, field).empty(), "empty location");
    }
  }
  // What apply writes reads back, rows and text unchanged.
  probecal::AppliedColumns applied;
  applied.tip_in_machine.assign(n, Eigen::Vector3d(1.5, -2.0, 0.0));
  std::string csv;
  if (!probecal::FormatAppliedCsv(whole, applied, &csv).ok()) return;
  DatasetRows back;
  const Status reread = probecal::ParseDatasetCsvRows(csv, "applied.csv", &back,
                                                      CsvReadLimits{n + 1});
  Check(reread.ok(), "FormatAppliedCsv output does not parse");
  Check(back.size() == n && SameBits(back.dataset, whole.dataset),
        "FormatAppliedCsv output reads back different rows");
}

bool SameBits(const std::vector<Eigen::Vector3d>& a,
              const std::vector<Eigen::Vector3d>& b) {
  return a.size() == b.size() &&
         (a.empty() || std::memcmp(a.data(), b.data(),
                                   a.size() * sizeof(Eigen::Vector3d)) == 0);
}

void FuzzPoints(std::string_view text) {
  std::vector<Eigen::Vector3d> points;
  const Status parsed = probecal::ParsePointsCsv(text, "fuzz.csv", &points);
  if (!parsed.ok()) {
    Check(points.empty(), "a failed points parse touched its output");
    Check(parsed.message().rfind("fuzz.csv:", 0) == 0,
          "a points error without its location");
    return;
  }
  Check(!points.empty(), "accepted points file without points");
  // Written in the shortest form, they read back to the same bits.
  std::string csv = "x,y,z\n";
  for (const Eigen::Vector3d& p : points) {
    Check(p.allFinite(), "accepted a non-finite point");
    char buffer[3 * 26];
    char* out = buffer;
    for (int j = 0; j < 3; ++j) {
      out = std::to_chars(out, buffer + sizeof(buffer), p(j)).ptr;
      *out++ = j < 2 ? ',' : '\n';
    }
    csv.append(buffer, out);
  }
  std::vector<Eigen::Vector3d> again;
  Check(probecal::ParsePointsCsv(csv, "again.csv", &again).ok(),
        "written points do not parse");
  Check(SameBits(points, again), "points do not round-trip");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data,
                                      std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  const unsigned seed = size > 0 ? data[size / 2] : 0;
  // The default limits, and a small one to reach the limit's path.
  const CsvReadLimits small{3, "--max-points"};
  FuzzDataset(text, CsvReadLimits(), seed);
  FuzzDataset(text, small, seed + 1);
  FuzzRows(text, CsvReadLimits(), seed + 2);
  FuzzRows(text, small, seed + 3);
  FuzzPoints(text);
  return 0;
}
