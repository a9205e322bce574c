// Point files: one point x,y,z (mm) a row, as `probecal fit-sphere` reads
// them and as other metrology software (and the NIST reference sets) write
// them.
//
// Format: a header row naming the columns x, y and z, in any order, each
// once (upper case accepted: other software writes X,Y,Z); no other column.
// Comma separated, CRLF accepted, a UTF-8 byte order mark accepted, blank
// lines and lines whose first non-blank character is `#` ignored, blanks
// around fields ignored; numbers may carry a leading `+`; values that are
// not finite or overflow a double are rejected.
//
// Reading is all or nothing: on error the output is left untouched and the
// message names `file:line:column` and what was expected there.
//
// A file is read whole, with no limit on its lines or rows: a caller that
// needs one checks the file first (CheckCsvFileLimits in csv.h).
#ifndef PROBECAL_IO_POINTS_CSV_H_
#define PROBECAL_IO_POINTS_CSV_H_

#include <Eigen/Core>
#include <string>
#include <string_view>
#include <vector>

#include "probecal/status.h"

namespace probecal {

// Parses a point file held in memory; `source_name` is used in messages.
Status ParsePointsCsv(std::string_view text, std::string_view source_name,
                      std::vector<Eigen::Vector3d>* points);

// Reads a point file from `path`.
Status ReadPointsCsv(const std::string& path,
                     std::vector<Eigen::Vector3d>* points);

}  // namespace probecal

#endif  // PROBECAL_IO_POINTS_CSV_H_
