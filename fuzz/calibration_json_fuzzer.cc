// libFuzzer target: the calibration JSON reader
// (include/probecal/io/calibration_json.h).
//
// Besides the sanitizers, it traps on: an accepted file whose calibration
// does not survive writing and reading again unchanged, and a failed read
// that touched its output or gave no message. What apply and export do with
// an accepted calibration runs too.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <string_view>

#include "probecal/calibration/calibration.h"
#include "probecal/io/c_header_export.h"
#include "probecal/io/calibration_json.h"
#include "probecal/io/core_calibration.h"
#include "probecal/status.h"

namespace {

void Check(bool condition, const char* what) {
  if (!condition) {
    std::fprintf(stderr, "calibration_json_fuzzer: %s\n", what);
    std::abort();
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data,
                                      std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  probecal::CalibrationResult result;
  result.summary.message = "untouched";
  const probecal::Status status =
      probecal::ParseCalibrationJson(text, "fuzz.json", &result);
  if (!status.ok()) {
    Check(!status.message().empty(), "an error without a message");
    Check(result.summary.message == "untouched",
          "a failed read touched its output");
    return 0;
  }
  // Written and read again, an accepted calibration is the same.
  const std::string json = probecal::CalibrationToJson(result);
  probecal::CalibrationResult again;
  const probecal::Status reread =
      probecal::ParseCalibrationJson(json, "again.json", &again);
  if (!reread.ok()) {
    std::fprintf(stderr, "%s\n", reread.message().c_str());
  }
  Check(reread.ok(), "CalibrationToJson output does not read back");
  Check(probecal::CalibrationToJson(again) == json,
        "calibration does not round-trip");
  // What apply and export do with it.
  auto calibration = std::make_unique<probecal::FullProbeCalibration>();
  (void)probecal::ToProbeCalibration(result.parameters, calibration.get());
  // Both precisions, forced past the exportability check so that every
  // calibration that reads reaches the formatting.
  probecal::CHeaderOptions options;
  options.source_name = "fuzz.json";
  options.header_name = "cal.h";
  options.calibration_id = probecal::CalibrationId(text);
  options.force = true;
  for (const probecal::CHeaderPrecision precision :
       {probecal::CHeaderPrecision::kDouble,
        probecal::CHeaderPrecision::kFloat}) {
    options.precision = precision;
    std::string header;
    (void)probecal::CalibrationToCHeader(result, options, &header);
  }
  return 0;
}
