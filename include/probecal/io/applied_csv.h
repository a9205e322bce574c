// The CSV that `probecal apply` writes: the rows of a dataset file as read
// (DatasetRows, csv.h) followed by the computed columns x,y,z and, with
// surface points, qx,qy,qz.
#ifndef PROBECAL_IO_APPLIED_CSV_H_
#define PROBECAL_IO_APPLIED_CSV_H_

#include <Eigen/Core>
#include <string>
#include <vector>

#include "probecal/io/csv.h"
#include "probecal/status.h"

namespace probecal {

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

#endif  // PROBECAL_IO_APPLIED_CSV_H_
