// A 3x3 matrix written as text, row-major: "a11,a12,a13,a21,...,a33".
#ifndef PROBECAL_IO_MATRIX_TEXT_H_
#define PROBECAL_IO_MATRIX_TEXT_H_

#include <Eigen/Core>
#include <string_view>

#include "probecal/status.h"

namespace probecal {

// Nine comma-separated finite numbers (spaces allowed around them). The error
// names the column (1-based character position) of the bad entry.
Status ParseMatrixText(std::string_view text, Eigen::Matrix3d* matrix);

}  // namespace probecal

#endif  // PROBECAL_IO_MATRIX_TEXT_H_
