// `probecal export --format c-header`: a calibration as constants for the
// firmware C API (core/c_api.h), versioned against it.
#ifndef PROBECAL_IO_C_HEADER_EXPORT_H_
#define PROBECAL_IO_C_HEADER_EXPORT_H_

#include <cstdint>
#include <string>
#include <string_view>

#include "probecal/calibration/calibration.h"
#include "probecal/status.h"

namespace probecal {

enum class CHeaderPrecision {
  kDouble,  // probecal_calibration, 17 significant digits
  kFloat,   // probecal_calibration_f, 9 significant digits and an f suffix
};

struct CHeaderOptions {
  CHeaderPrecision precision = CHeaderPrecision::kDouble;
  // The constant's name (CheckCHeaderName); NAME_ID, NAME_MODEL and
  // NAME_CALIBRATED_AT are defined beside it.
  std::string name = "PROBECAL_CALIBRATION";
  // For the comment: its file name only, so that the output does not depend
  // on where it was made.
  std::string source_name;
  // For the first line and the include guard; empty or "-": standard output.
  std::string header_name;
  // CalibrationId of the calibration file's bytes.
  std::uint64_t calibration_id = 0;
  // The file's "calibrated_at" (io/calibration_json.h); empty: not recorded.
  std::string calibrated_at;
  // Export what CheckExportable refuses; the comment then says so.
  bool force = false;
};

// FNV-1a 64 of `bytes`: the calibration file's id in the header.
std::uint64_t CalibrationId(std::string_view bytes);

// `name` can name the constant: a C identifier of at most kMaxCHeaderName
// characters, not a C keyword (C99 to C23), not reserved (a leading
// underscore), not in the C API's namespace (probecal_..., PROBECAL_C_...).
// kInvalidArgument saying which rule it breaks.
inline constexpr std::size_t kMaxCHeaderName = 48;
Status CheckCHeaderName(std::string_view name);

// kInvalidArgument, its message naming the quantities the data do not
// determine and the model-adequacy checks that failed; OK when there are
// none.
Status CheckExportable(const CalibrationResult& result);

// A C99 header defining
//
//   static const probecal_calibration NAME = {.struct_size = ..., ...};
//
// (probecal_calibration_f for kFloat) with designated initialisers, the
// matrix row-major; an `#error` unless c_api.h's PROBECAL_C_API_VERSION is
// the one it was written for and PROBECAL_C_MAX_ORIENTATIONS holds its
// orientations; an include guard made from the header's file name; and a
// comment with the source file, id, date, model, what the data determine,
// the model's adequacy and the precision's rounding error. The same
// calibration and options give the same bytes. Rejects a bad name, what
// CheckExportable rejects (unless options.force), what ToProbeCalibration
// (io/core_calibration.h) rejects, more orientations than
// PROBECAL_C_MAX_ORIENTATIONS and, for kFloat, values beyond float's range.
Status CalibrationToCHeader(const CalibrationResult& result,
                            const CHeaderOptions& options, std::string* text);

// Writes CalibrationToCHeader(result, options) to `path` (which also sets
// the header name), whole or not at all.
Status WriteCalibrationCHeader(const std::string& path,
                               const CalibrationResult& result,
                               CHeaderOptions options);

}  // namespace probecal

#endif  // PROBECAL_IO_C_HEADER_EXPORT_H_
