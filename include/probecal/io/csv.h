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

#include <string>
#include <string_view>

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

}  // namespace probecal

#endif  // PROBECAL_IO_CSV_H_
