// `probecal export --format c-header`: a calibration as constants for the
// firmware C API (core/c_api.h).
#ifndef PROBECAL_IO_C_HEADER_EXPORT_H_
#define PROBECAL_IO_C_HEADER_EXPORT_H_

#include <string>
#include <string_view>

#include "probecal/calibration/calibration.h"
#include "probecal/status.h"

namespace probecal {

// A C header defining
//
//   static const probecal_calibration PROBECAL_CALIBRATION = {...};
//
// with the matrix row-major, doubles with 17 significant digits (they read
// back bit for bit), an include guard made from `header_name`'s file name
// and a comment naming the source file (its file name only, so that the
// output does not depend on where it was made), the model, the determined
// flag and the undetermined quantities; no date, so the same calibration
// gives the same bytes. Rejects what ToProbeCalibration
// (io/core_calibration.h) rejects and more orientations than
// PROBECAL_C_MAX_ORIENTATIONS.
Status CalibrationToCHeader(const CalibrationResult& result,
                            std::string_view source_name,
                            std::string_view header_name, std::string* text);

// Writes CalibrationToCHeader(result, source_name, path) to `path`, whole or
// not at all.
Status WriteCalibrationCHeader(const std::string& path,
                               const CalibrationResult& result,
                               std::string_view source_name);

}  // namespace probecal

#endif  // PROBECAL_IO_C_HEADER_EXPORT_H_
