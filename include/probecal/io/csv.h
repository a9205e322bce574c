// Dataset CSV files.
//
// Format: a header row naming the columns, in any order. Required columns
// `sx,sy,sz,px,py,pz` (mm); optional `group` and `orientation` (non-negative
// integers, default 0; orientation at most kMaxOrientationId). Comma
// separated, CRLF accepted, a UTF-8 byte order mark accepted, blank lines and
// lines whose first non-blank character is `#` ignored; numbers may carry a
// leading `+`; values that overflow or underflow a double are rejected. Any
// other column is an error (a typo in a column name must not silently drop
// data).
//
// Reading is all or nothing: on error the output dataset is left untouched
// and the message names `file:line:column` and what was expected there.
//
// Reading is bounded: a file is read in pieces, not whole, a line may be at
// most kMaxCsvLineBytes long and a file may hold at most
// CsvReadLimits::max_points data rows; past either the reader stops there
// with an error naming the line, so that no file exhausts the machine.
#ifndef PROBECAL_IO_CSV_H_
#define PROBECAL_IO_CSV_H_

#include <algorithm>
#include <cstddef>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "probecal/dataset.h"
#include "probecal/status.h"

namespace probecal {

// --- Limits ------------------------------------------------------------------

// The default cap on the points (data rows) a file may hold. Reading takes 56
// bytes a point (Dataset) and `probecal calibrate` about 200 in all (the
// Jacobian, residuals, per-point statistics; docs/performance.md): 5,000,000
// points is about 1 GB, within a CMM workstation's memory, and 5 times the
// largest scan the performance targets name (10^6 points; a sphere
// calibration scan is 10^3 to 10^5). A
// bigger file is far more likely a mistake (a whole part program's log) than
// a calibration; whoever means it raises the limit.
inline constexpr std::size_t kDefaultMaxPoints = 5'000'000;

// The longest line a reader accepts, bytes (a CR before the LF counted, the
// LF not). A dataset row is under 200 bytes; 1 MiB leaves
// room for any columns apply passes through, and keeps a file without line
// breaks (a binary, a mangled export) from being buffered whole.
inline constexpr std::size_t kMaxCsvLineBytes = std::size_t{1} << 20;

struct CsvReadLimits {
  // Data rows accepted; the row after the last one allowed is an error.
  std::size_t max_points = kDefaultMaxPoints;
  // How to raise the limit, named in the message (the tool's option).
  std::string_view max_points_option = "--max-points";
};

// Fills buffer[0, *size) with the next bytes of an input, at most
// `capacity`; *size = 0 at its end. An error stops the reading.
using CsvChunkReader = std::function<Status(char* buffer, std::size_t capacity,
                                            std::size_t* size)>;

// --- Datasets ----------------------------------------------------------------

// Each point's 1-based line number in its file, held as runs of consecutive
// lines (a comment or blank line between rows starts a new run): a few bytes
// a file, not 8 a point, so that asking for them does not raise what a large
// file costs.
class DatasetLines {
 public:
  // Appends the next point's line; lines increase from point to point.
  void Append(std::size_t line) {
    if (runs_.empty() ||
        line != runs_.back().line + (size_ - runs_.back().first_point)) {
      runs_.push_back({size_, line});
    }
    ++size_;
  }
  std::size_t size() const { return size_; }
  bool empty() const { return size_ == 0; }
  // The line of point `i`, i < size().
  std::size_t operator[](std::size_t i) const {
    const auto run = std::upper_bound(
        runs_.begin(), runs_.end(), i,
        [](std::size_t point, const Run& r) { return point < r.first_point; });
    const Run& r = *(run - 1);
    return r.line + (i - r.first_point);
  }

 private:
  struct Run {
    std::size_t first_point;
    std::size_t line;
  };
  std::vector<Run> runs_;
  std::size_t size_ = 0;
};

// Reads a dataset from `path`, in pieces. With `lines`, also each point's
// 1-based line number in the file (dataset order; comments and blank lines
// counted), so that a tool can name a point where the user finds it.
Status ReadDatasetCsv(const std::string& path, Dataset* dataset,
                      const CsvReadLimits& limits = CsvReadLimits(),
                      DatasetLines* lines = nullptr);

// Parses dataset CSV held in memory; `source_name` is used in messages;
// `lines` as ReadDatasetCsv's.
Status ParseDatasetCsv(std::string_view text, std::string_view source_name,
                       Dataset* dataset,
                       const CsvReadLimits& limits = CsvReadLimits(),
                       DatasetLines* lines = nullptr);

// Parses dataset CSV as `read` delivers it, in pieces of any size (what
// ReadDatasetCsv does with a file); the same result and messages as
// ParseDatasetCsv on the whole text.
Status ReadDatasetCsvStream(const CsvChunkReader& read,
                            std::string_view source_name, Dataset* dataset,
                            const CsvReadLimits& limits = CsvReadLimits());

// Formats a dataset as CSV: columns sx,sy,sz,px,py,pz,group,orientation,
// doubles in the shortest form that reads back to the same bits.
std::string FormatDatasetCsv(const Dataset& dataset);

// Writes FormatDatasetCsv(dataset) to `path`, whole or not at all.
Status WriteDatasetCsv(const std::string& path, const Dataset& dataset);

// --- Passing a dataset file through (probecal apply) ----------------------
//
// The same format read the same way, except that a column the dataset does
// not know is kept as text instead of rejected (a name differing from a known
// one only in case is still an error), and a file may hold no data rows.
// Every row keeps its text verbatim (less a CR before LF) and its line
// number, so that a tool can append columns and keep everything else
// (probecal/io/applied_csv.h). Comment and blank lines are dropped. Fields
// are split at every comma: no quoting, as in the dataset format.
struct DatasetRows {
  Dataset dataset;
  std::string source;                // As in messages.
  std::string header;                // The header line, verbatim.
  std::size_t header_line = 0;       // 1-based.
  std::vector<std::string> columns;  // Header names, trimmed, file order.
  int orientation_column = -1;       // Index in `columns`; -1 if absent.
  std::vector<std::size_t> line;     // Per row, its 1-based line number.
  std::string text;                  // The rows' text, concatenated.
  std::vector<std::size_t> row_end;  // Per row, its end in `text`.

  std::size_t size() const { return line.size(); }
  // Row i's text, verbatim.
  std::string_view Row(std::size_t i) const;
  // "SOURCE:LINE:COLUMN" of field `field` of row i (where its text starts),
  // or "SOURCE:LINE" when `field` is negative.
  std::string Location(std::size_t i, int field) const;
};

Status ReadDatasetCsvRows(const std::string& path, DatasetRows* rows,
                          const CsvReadLimits& limits = CsvReadLimits());
Status ParseDatasetCsvRows(std::string_view text, std::string_view source_name,
                           DatasetRows* rows,
                           const CsvReadLimits& limits = CsvReadLimits());
Status ReadDatasetCsvRowsStream(const CsvChunkReader& read,
                                std::string_view source_name, DatasetRows* rows,
                                const CsvReadLimits& limits = CsvReadLimits());

// --- Other CSV files ---------------------------------------------------------

// Checks the limits on a CSV file of this kind (a header line, then a row a
// line; blank lines and `#` lines ignored) without holding it in memory: for
// readers that read a file whole (ReadPointsCsv), called first. Neither the
// header nor the rows are parsed.
Status CheckCsvFileLimits(const std::string& path,
                          const CsvReadLimits& limits = CsvReadLimits());

}  // namespace probecal

#endif  // PROBECAL_IO_CSV_H_
