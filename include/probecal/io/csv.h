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
#ifndef PROBECAL_IO_CSV_H_
#define PROBECAL_IO_CSV_H_

#include <Eigen/Core>
#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include "probecal/dataset.h"
#include "probecal/status.h"

namespace probecal {

// Reads a dataset from `path`.
Status ReadDatasetCsv(const std::string& path, Dataset* dataset);

// Parses dataset CSV held in memory; `source_name` is used in messages.
Status ParseDatasetCsv(std::string_view text, std::string_view source_name,
                       Dataset* dataset);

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
// number, so that a tool can append columns and keep everything else.
// Comment and blank lines are dropped. Fields are split at every comma: no
// quoting, as in the dataset format.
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

Status ReadDatasetCsvRows(const std::string& path, DatasetRows* rows);
Status ParseDatasetCsvRows(std::string_view text, std::string_view source_name,
                           DatasetRows* rows);

// What probecal apply computed for each row of a DatasetRows.
struct AppliedColumns {
  std::vector<Eigen::Vector3d> tip_in_machine;  // x, y, z
  bool with_surface = false;                    // qx, qy, qz columns
  std::vector<Eigen::Vector3d> surface_in_machine;
  std::vector<char> surface_defined;  // 0: the row's q fields are left empty
};

// The rows as read followed by x,y,z (and qx,qy,qz): the header line
// verbatim plus the new names, each row's text verbatim plus its values in
// the shortest form that reads back to the same bits; LF line endings.
// Rejects input columns named like an output column (the names would be
// ambiguous), sizes that disagree and non-finite values.
Status FormatAppliedCsv(const DatasetRows& rows, const AppliedColumns& applied,
                        std::string* csv);

// Writes FormatAppliedCsv(rows, applied) to `path`, whole or not at all.
Status WriteAppliedCsv(const std::string& path, const DatasetRows& rows,
                       const AppliedColumns& applied);

}  // namespace probecal

#endif  // PROBECAL_IO_CSV_H_
