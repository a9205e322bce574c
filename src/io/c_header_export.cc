#include "probecal/io/c_header_export.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <iterator>
#include <limits>
#include <string>
#include <vector>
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

// A C constant of the precision: for float the float nearest `v` with 9
// significant digits (it reads back as that float) and an f suffix, which
// needs a decimal point or an exponent before it.
std::string Literal(double v, CHeaderPrecision precision) {
  if (precision == CHeaderPrecision::kDouble) return Digits(v);
  const float f = static_cast<float>(v);
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof(buffer), f,
                                    std::chars_format::general, 9);
  std::string text(buffer, result.ptr);
  if (text.find_first_of(".e") == std::string::npos) text += ".0";
  return text + "f";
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

// Text safe inside a C string literal as well: no quote, no backslash.
std::string StringSafe(std::string_view s) {
  std::string out = CommentSafe(s);
  std::replace_if(
      out.begin(), out.end(), [](char c) { return c == '"' || c == '\\'; },
      '?');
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


std::string Hex64(std::uint64_t v) {
  static constexpr char kHex[] = "0123456789abcdef";
  std::string text = "0x";
  for (int shift = 60; shift >= 0; shift -= 4) {
    text += kHex[(v >> shift) & 0xF];
  }
  return text;
}

// C99, C11 and C23 keywords (C23's spellings of bool, true, false, ...
// included: a header should survive the next standard too).
constexpr std::string_view kCKeywords[] = {
    "alignas",   "alignof",   "auto",         "bool",
    "break",     "case",      "char",         "const",
    "constexpr", "continue",  "default",      "do",
    "double",    "else",      "enum",         "extern",
    "false",     "float",     "for",          "goto",
    "if",        "inline",    "int",          "long",
    "nullptr",   "register",  "restrict",     "return",
    "short",     "signed",    "sizeof",       "static",
    "static_assert", "struct", "switch",      "thread_local",
    "true",      "typedef",   "typeof",       "typeof_unqual",
    "union",     "unsigned",  "void",         "volatile",
    "while"};

bool StartsWith(std::string_view s, std::string_view prefix) {
  return s.substr(0, prefix.size()) == prefix;
}

// What makes the calibration unfit to export, "" when nothing does.
std::string Unfitness(const CalibrationResult& r) {
  std::string why;
  if (!r.uncertainty.determined) {
    // The first few by name (a calibration with a frame per orientation can
    // leave a hundred undetermined), then how many more.
    constexpr std::size_t kNamed = 6;
    const std::vector<Undetermined>& all = r.uncertainty.undetermined;
    std::string quantities;
    for (std::size_t i = 0; i < all.size() && i < kNamed; ++i) {
      quantities += (quantities.empty() ? "" : ", ") + all[i].quantity;
    }
    if (all.size() > kNamed) {
      quantities += " and " + std::to_string(all.size() - kNamed) + " more";
    }
    why = "the data do not determine it (" +
          (quantities.empty() ? std::string("no quantity named")
                              : quantities) +
          ")";
  }
  if (!r.adequacy.adequate) {
    std::string checks;
    for (const AdequacyCheck& c : r.adequacy.inadequacies) {
      checks += (checks.empty() ? "" : "; ") + c.check +
                (c.detail.empty() ? "" : " (" + c.detail + ")");
    }
    why += std::string(why.empty() ? "" : "; ") +
           "the model does not fit the data (failed: " +
           (checks.empty() ? std::string("no check named") : checks) + ")";
  }
  return why;
}

// `text` as comment lines " * ..." of at most 72 columns, broken at spaces.
std::string Wrapped(const std::string& text) {
  constexpr std::size_t kWidth = 72 - 3;
  std::string out;
  std::string line;
  std::size_t at = 0;
  while (at < text.size()) {
    std::size_t end = text.find(' ', at);
    if (end == std::string::npos) end = text.size();
    const std::string word = text.substr(at, end - at);
    if (!line.empty() && line.size() + 1 + word.size() > kWidth) {
      out += " * " + line + "\n";
      line.clear();
    }
    line += (line.empty() ? "" : " ") + word;
    at = end + 1;
  }
  return out + " * " + line + "\n";
}

// The comment's lines on rounding at machine coordinates.
std::string RoundingNote(CHeaderPrecision precision) {
  if (precision == CHeaderPrecision::kDouble) {
    return " * Rounding: double. Below 2048 mm a double's spacing is 2^-42 mm\n"
           " * (0.2 pm): rounding is far below any probe's noise.\n";
  }
  return " * Rounding: float. Below 2048 mm a float's spacing is 2^-13 mm\n"
         " * (0.12 um), so each rounding of a machine coordinate errs by up\n"
         " * to 0.06 um; the all-float functions (probecal_tip_center_f(),\n"
         " * probecal_surface_point_f()) were measured off by up to 0.15 um\n"
         " * (tip) and 0.21 um (surface) at 1000 mm, 0.32 and 0.45 um at\n"
         " * 2000 mm. For 0.1 um work keep the scale reading in double:\n"
         " * probecal_tip_center_mixed() and probecal_surface_point_mixed()\n"
         " * take it with this float calibration (within 0.081 um with\n"
         " * offsets up to 300 mm, see probecal/core/c_api.h).\n";
}

}  // namespace

std::uint64_t CalibrationId(std::string_view bytes) {
  std::uint64_t hash = 0xcbf29ce484222325ULL;  // FNV-1a 64 offset basis
  for (const char c : bytes) {
    hash ^= static_cast<unsigned char>(c);
    hash *= 0x100000001b3ULL;  // FNV 64 prime
  }
  return hash;
}

Status CheckCHeaderName(std::string_view name) {
  const auto bad = [&](const std::string& why) {
    return Status::InvalidArgument("--name '" + CommentSafe(name) + "' " +
                                   why);
  };
  if (name.empty()) return bad("is empty; expected a C identifier");
  const auto is_ascii_alnum = [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') ||
           (c >= '0' && c <= '9');
  };
  if (name[0] >= '0' && name[0] <= '9') {
    return bad("starts with a digit; a C identifier starts with a letter");
  }
  if (!std::all_of(name.begin(), name.end(),
                   [&](char c) { return is_ascii_alnum(c) || c == '_'; })) {
    return bad("is not a C identifier (ASCII letters, digits and _)");
  }
  if (name.size() > kMaxCHeaderName) {
    return bad("has " + std::to_string(name.size()) +
               " characters; at most " + std::to_string(kMaxCHeaderName) +
               " (C99 compilers need only tell apart the first 63, and " +
               std::string(name) + "_CALIBRATED_AT is defined too)");
  }
  if (name[0] == '_') {
    return bad(
        "starts with an underscore: such names at file scope are reserved "
        "to the C implementation");
  }
  if (std::find(std::begin(kCKeywords), std::end(kCKeywords), name) !=
      std::end(kCKeywords)) {
    return bad("is a C keyword");
  }
  if (StartsWith(name, "probecal_") || StartsWith(name, "PROBECAL_C_")) {
    return bad("is in the C API's namespace (probecal_..., PROBECAL_C_...)");
  }
  return Status::Ok();
}

Status CheckExportable(const CalibrationResult& result) {
  const std::string why = Unfitness(result);
  if (why.empty()) return Status::Ok();
  return Status::InvalidArgument(why);
}

Status CalibrationToCHeader(const CalibrationResult& r,
                            const CHeaderOptions& o, std::string* text) {
  if (text == nullptr) {
    return Status::InvalidArgument("CalibrationToCHeader: text is null");
  }
  Status status = CheckCHeaderName(o.name);
  if (!status.ok()) return status;
  if (!o.force) {
    status = CheckExportable(r);
    if (!status.ok()) {
      return Status::InvalidArgument(
          "refusing to export a calibration unfit for measurement: " +
          status.message() + " (CHeaderOptions::force exports it)");
    }
  }
  const CalibrationParameters& p = r.parameters;
  status = internal::CheckApplicable(
      p, PROBECAL_C_MAX_ORIENTATIONS,
      "the C API (probecal/core/c_api.h) holds at most "
      "PROBECAL_C_MAX_ORIENTATIONS =");
  if (!status.ok()) return status;
  const bool is_float = o.precision == CHeaderPrecision::kFloat;
  if (is_float) {
    const auto in_range = [](double v) {
      return std::abs(v) <= std::numeric_limits<float>::max();
    };
    bool all = true;
    for (const ProbeFrame& f : p.frames) {
      const Eigen::Matrix3d& a = f.machine_from_probe;
      all = all && std::all_of(a.data(), a.data() + 9, in_range) &&
            in_range(f.tip_radius) &&
            std::all_of(f.quadratic.data(), f.quadratic.data() + 18, in_range);
    }
    for (const Eigen::Vector3d& v : p.offsets) {
      all = all && std::all_of(v.data(), v.data() + 3, in_range);
    }
    if (!all) {
      return Status::InvalidArgument(
          "--precision float: the calibration holds values beyond float's "
          "range");
    }
  }
  const std::string& name = o.name;
  const std::string guard = IncludeGuard(o.header_name);
  const std::string_view base = BaseName(o.header_name);
  const bool named = !base.empty() && base != "-";
  const std::string file = named ? StringSafe(base) : "probecal calibration";
  // The header as the #error messages name it.
  const std::string header = named ? file : "the header of " + o.name;
  const char* model_name = core::ModelName(p.model);
  const std::string model = model_name ? model_name : "unknown";
  const std::string version = std::to_string(PROBECAL_C_API_VERSION);
  const std::string type =
      is_float ? "probecal_calibration_f" : "probecal_calibration";
  const std::string id = Hex64(o.calibration_id);
  std::string undetermined;
  for (const Undetermined& u : r.uncertainty.undetermined) {
    undetermined += (undetermined.empty() ? "" : ", ") + u.quantity;
  }
  std::string failed;
  for (const AdequacyCheck& c : r.adequacy.inadequacies) {
    failed += (failed.empty() ? "" : ", ") + c.check;
  }
  const std::string unfit = Unfitness(r);
  const int n = static_cast<int>(p.offsets.size());
  const std::string count = std::to_string(n);
  // A frame per orientation only when the parameters hold one; entry 0
  // serves every orientation otherwise (c_api.h, flags).
  const bool per_orientation = p.frames.size() > 1;
  const bool quadratic = core::HasQuadratic(p.model);
  const int num_frames = per_orientation ? n : 1;
  std::string flags;
  if (per_orientation) flags = "PROBECAL_CALIBRATION_PER_ORIENTATION_FRAME";
  if (quadratic) {
    flags += (flags.empty() ? "" : " |\n              ") +
             std::string("PROBECAL_CALIBRATION_QUADRATIC");
  }
  if (flags.empty()) flags = "0";
  const auto literal = [&](double v) { return Literal(v, o.precision); };

  std::string h;
  h += "/* " + file +
       ": a probe calibration as constants for the probecal C API\n";
  h += " * (probecal/core/c_api.h, PROBECAL_C_API_VERSION " + version +
       "), written by\n";
  h += " * `probecal export --format c-header`. It is C99 (designated\n";
  h += " * initialisers), not C++: include it from a C file.\n";
  h += " * Do not edit: export the calibration file again instead.\n *\n";
  h += " *   source        " + CommentSafe(BaseName(o.source_name)) + "\n";
  h += " *   id            " + id + " (FNV-1a 64 of the file's bytes)\n";
  h += " *   date          " +
       (o.calibrated_at.empty() ? std::string("not recorded")
                                : CommentSafe(o.calibrated_at)) +
       "\n";
  h += " *   model         " + model + "\n";
  h += " *   determined    " +
       std::string(r.uncertainty.determined ? "yes" : "NO") +
       (undetermined.empty() ? ""
                             : " (not determined by the data: " +
                                   CommentSafe(undetermined) + ")") +
       "\n";
  h += " *   adequate      " +
       std::string(r.adequacy.adequate ? "yes" : "NO") +
       (failed.empty() ? "" : " (failed: " + CommentSafe(failed) + ")") + "\n";
  h += " *   sphere radius " + Digits(p.sphere_radius) + " mm\n";
  h += " *   residuals     " + std::to_string(r.residuals.count) +
       " points, rms " +
       (std::isfinite(r.residuals.rms) ? Digits(r.residuals.rms, 4) + " mm"
                                       : std::string("n/a")) +
       "\n";
  h += " *   solver        " + CommentSafe(SolverTypeName(r.summary.solver)) +
       ", " + TerminationTypeName(r.summary.termination) + "\n";
  h += " *   orientations  " + count + " (orientation model " +
       OrientationModelName(p.orientation_model) + ": " +
       (!per_orientation ? "one frame and tip radius, shared"
        : HasTipPerOrientation(p.orientation_model)
            ? "a frame and tip radius per orientation"
            : "a frame per orientation, one tip radius") +
       ")\n";
  h += " *   precision     " + std::string(is_float ? "float" : "double") +
       "\n *\n";
  if (!unfit.empty()) {
    h += Wrapped("EXPORTED WITH --force: unfit for measurement: " +
                 CommentSafe(unfit) + ".") +
         " *\n";
  }
  const std::string k = per_orientation ? "[k]" : "";
  h += quadratic ? " * tip = scale + A" + k + " p + Q" + k +
                       " m(p) + offset[k] (mm), k the orientation, m(p) =\n"
                       " * (px^2, py^2, pz^2, px py, px pz, py pz), with\n"
                 : " * tip = scale + A" + k +
                       " deflection + offset[k] (mm), k the orientation, "
                       "with\n";
  h += std::string(is_float ? " * probecal_tip_center_f() and "
                              "probecal_surface_point_f()"
                            : " * probecal_tip_center() and "
                              "probecal_surface_point()") +
       "; link\n * probecal::core_c.\n";
  h += RoundingNote(o.precision);
  h += " */\n";
  h += "#ifndef " + guard + "\n#define " + guard + "\n\n";
  h += "#ifdef __cplusplus\n#error \"" + header +
       " is C99 (designated initialisers), not C++: include it from a C "
       "file\"\n#endif\n\n";
  h += "#include <stdint.h>\n\n#include \"probecal/core/c_api.h\"\n\n";
  h += "#if !defined(PROBECAL_C_API_VERSION) || PROBECAL_C_API_VERSION != " +
       version + "\n";
  h += "#error \"" + header + " was exported for the probecal C API version " +
       version +
       "; this probecal/core/c_api.h defines another PROBECAL_C_API_VERSION "
       "or none: export the calibration again with the probecal whose "
       "c_api.h you build with (probecal export CAL.json --format "
       "c-header)\"\n#endif\n";
  h += "#if PROBECAL_C_MAX_ORIENTATIONS < " + count + "\n";
  h += "#error \"" + header + " holds " + count +
       " head orientations; PROBECAL_C_MAX_ORIENTATIONS is smaller: build "
       "with -DPROBECAL_C_MAX_ORIENTATIONS=" +
       count + " or more\"\n#endif\n\n";
  h += "#define " + name + "_ID UINT64_C(" + id + ")\n";
  h += "#define " + name + "_MODEL \"" + model + "\"\n";
  h += "#define " + name + "_CALIBRATED_AT \"" + StringSafe(o.calibrated_at) +
       "\" /* \"\": not recorded */\n\n";
  h += "static const " + type + " " + name + " = {\n";
  h += "    .struct_size = sizeof(" + type + "),\n";
  h += "    .api_version = PROBECAL_C_API_VERSION,\n";
  h += "    .max_orientations = PROBECAL_C_MAX_ORIENTATIONS,\n";
  h += "    .flags = " + flags + ",\n";
  h += "    .num_orientations = " + count + ",\n";
  h += "    .calibration_id = UINT64_C(" + id + "),\n";
  h += per_orientation ? "    /* A per orientation, row-major */\n"
                       : "    /* A, row-major; [0] serves every orientation "
                         "*/\n";
  h += "    .machine_from_probe = {";
  const std::string indent(std::string("    .machine_from_probe = {").size(),
                           ' ');
  // "[k] = {" and the entries of a row-major matrix, rows on their own lines.
  const auto matrix = [&](int k, const auto& m, const std::string& at) {
    const std::string head = "[" + std::to_string(k) + "] = {";
    std::string text = head;
    for (int row = 0; row < m.rows(); ++row) {
      text += row ? ",\n" + at + std::string(head.size(), ' ') : "";
      for (int col = 0; col < m.cols(); ++col) {
        text += (col ? ", " : "") + literal(m(row, col));
      }
    }
    return text + "}";
  };
  for (int k = 0; k < num_frames; ++k) {
    h += (k ? ",\n" + indent : "") +
         matrix(k, p.FrameOf(k).machine_from_probe, indent);
  }
  h += "},\n";
  h += "    .tip_radius = {";
  for (int k = 0; k < num_frames; ++k) {
    h += (k ? ", " : "") + std::string("[") + std::to_string(k) +
         "] = " + literal(p.FrameOf(k).tip_radius);
  }
  h += "}, /* mm */\n";
  h += "    /* mm; [0], the reference orientation's, is zero */\n";
  h += "    .offset_in_machine = {";
  const std::string offset_indent(
      std::string("    .offset_in_machine = {").size(), ' ');
  for (int k = 0; k < n; ++k) {
    const Eigen::Vector3d& v = p.offsets[k];
    h += (k ? ",\n" + offset_indent : "") + "[" + std::to_string(k) +
         "] = {" + literal(v(0)) + ", " + literal(v(1)) + ", " +
         literal(v(2)) + "}";
  }
  h += "}";
  if (quadratic) {
    h += ",\n    /* Q, 3 rows of 6 in the order of m(p), mm^-1 */\n";
    h += "    .quadratic = {";
    const std::string q_indent(std::string("    .quadratic = {").size(), ' ');
    for (int k = 0; k < num_frames; ++k) {
      h += (k ? ",\n" + q_indent : "") +
           matrix(k, p.FrameOf(k).quadratic, q_indent);
    }
    h += "}";
  }
  h += "};\n\n#endif /* " + guard + " */\n";
  *text = std::move(h);
  return Status::Ok();
}

Status WriteCalibrationCHeader(const std::string& path,
                               const CalibrationResult& result,
                               CHeaderOptions options) {
  options.header_name = path;
  std::string text;
  const Status status = CalibrationToCHeader(result, options, &text);
  if (!status.ok()) return status;
  return WriteFileAtomically(path, text);
}

}  // namespace probecal
