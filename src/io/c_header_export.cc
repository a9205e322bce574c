#include "probecal/io/c_header_export.h"

#include <cctype>
#include <charconv>
#include <cmath>
#include <cstddef>
#include <string>
#include <utility>

#include "probecal/core/c_api.h"
#include "probecal/core/probe_model.h"
#include "probecal/io/atomic_file.h"
#include "probecal/io/core_calibration.h"

namespace probecal {
namespace {

// %.17g, without the locale's say in the decimal point.
std::string Digits(double v, int precision = 17) {
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof(buffer), v,
                                    std::chars_format::general, precision);
  return std::string(buffer, result.ptr);
}

// Text safe inside a C block comment: no "*/", no control characters.
std::string CommentSafe(std::string_view s) {
  std::string out;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const unsigned char c = static_cast<unsigned char>(s[i]);
    if (c < 0x20 || c == 0x7F) {
      out += '?';
    } else {
      out += s[i];
      if (s[i] == '*' && i + 1 < s.size() && s[i + 1] == '/') out += ' ';
    }
  }
  return out;
}

std::string_view BaseName(std::string_view path) {
  const std::size_t slash = path.find_last_of('/');
  return slash == std::string_view::npos ? path : path.substr(slash + 1);
}

std::string IncludeGuard(std::string_view header_name) {
  std::string guard = "PROBECAL_";
  const std::string_view base = BaseName(header_name);
  if (base.empty() || base == "-") return guard + "CALIBRATION_H_";
  for (const char c : base) {
    guard +=
        std::isalnum(static_cast<unsigned char>(c)) &&
                static_cast<unsigned char>(c) < 0x80
            ? static_cast<char>(std::toupper(static_cast<unsigned char>(c)))
            : '_';
  }
  return guard + "_";
}

std::string Triple(const Eigen::Vector3d& v) {
  return "{" + Digits(v(0)) + ", " + Digits(v(1)) + ", " + Digits(v(2)) + "}";
}

}  // namespace

Status CalibrationToCHeader(const CalibrationResult& r,
                            std::string_view source_name,
                            std::string_view header_name, std::string* text) {
  if (text == nullptr) {
    return Status::InvalidArgument("CalibrationToCHeader: text is null");
  }
  const CalibrationParameters& p = r.parameters;
  const Status status = internal::CheckApplicable(
      p, PROBECAL_C_MAX_ORIENTATIONS,
      "the C API (probecal/core/c_api.h) holds at most "
      "PROBECAL_C_MAX_ORIENTATIONS =");
  if (!status.ok()) return status;
  const std::string guard = IncludeGuard(header_name);
  const std::string_view base = BaseName(header_name);
  const char* model = core::ModelName(p.model);
  std::string undetermined;
  for (const Undetermined& u : r.uncertainty.undetermined) {
    undetermined += (undetermined.empty() ? "" : ", ") + u.quantity;
  }
  const int n = static_cast<int>(p.offsets.size());

  std::string h;
  h +=
      "/* " +
      CommentSafe(base.empty() || base == "-" ? "probecal calibration" : base) +
      ": a probe calibration as constants for the probecal C API\n";
  h += " * (probecal/core/c_api.h), written by `probecal export --format "
       "c-header`.\n";
  h += " * Do not edit: export the calibration file again instead.\n *\n";
  h += " *   source        " + CommentSafe(BaseName(source_name)) + "\n";
  h += " *   model         " + std::string(model ? model : "unknown") + "\n";
  h += " *   determined    " +
       std::string(r.uncertainty.determined ? "yes" : "NO") +
       (undetermined.empty() ? ""
                             : " (not determined by the data: " +
                                   CommentSafe(undetermined) + ")") +
       "\n";
  h += " *   sphere radius " + Digits(p.sphere_radius) + " mm\n";
  h += " *   residuals     " + std::to_string(r.residuals.count) +
       " points, rms " +
       (std::isfinite(r.residuals.rms) ? Digits(r.residuals.rms, 4) + " mm"
                                       : std::string("n/a")) +
       "\n";
  h += " *   solver        " + CommentSafe(SolverTypeName(r.summary.solver)) +
       ", " + TerminationTypeName(r.summary.termination) + "\n";
  h += " *   orientations  " + std::to_string(n) + "\n *\n";
  h += " * tip = scale + A deflection + offset[orientation] (mm), with\n";
  h += " * probecal_tip_center() and probecal_surface_point(); link\n";
  h += " * probecal::core_c.\n */\n";
  h += "#ifndef " + guard + "\n#define " + guard + "\n\n";
  h += "#include \"probecal/core/c_api.h\"\n\n";
  h += "static const probecal_calibration PROBECAL_CALIBRATION = {\n";
  h += "    /* machine_from_probe A, row-major */\n    {";
  for (int row = 0; row < 3; ++row) {
    h += row ? ",\n     " : "";
    for (int col = 0; col < 3; ++col) {
      h += (col ? ", " : "") + Digits(p.frame().machine_from_probe(row, col));
    }
  }
  h += "},\n";
  h += "    /* tip_radius, mm */\n    " + Digits(p.frame().tip_radius) + ",\n";
  h += "    /* num_orientations */\n    " + std::to_string(n) + ",\n";
  h += "    /* offset_in_machine[orientation], mm; [0] is the reference */\n";
  h += "    {";
  for (int k = 0; k < n; ++k) {
    h += (k ? ",\n     " : "") + Triple(p.offsets[k]);
  }
  h += "}};\n\n#endif /* " + guard + " */\n";
  *text = std::move(h);
  return Status::Ok();
}

Status WriteCalibrationCHeader(const std::string& path,
                               const CalibrationResult& result,
                               std::string_view source_name) {
  std::string text;
  const Status status = CalibrationToCHeader(result, source_name, path, &text);
  if (!status.ok()) return status;
  return WriteFileAtomically(path, text);
}

}  // namespace probecal
