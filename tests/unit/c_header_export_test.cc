// The C header export (io/c_header_export.h): its exact text in both
// precisions, numbers that read back bit for bit, the C API's capacity, the
// name rules, the refusals and comment-safe provenance.
#include "probecal/io/c_header_export.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "probecal/core/c_api.h"
#include "probecal/core/probe_model.h"
#include "probecal/io/atomic_file.h"
#include "support/calibration_example.h"
#include "support/temp_file.h"

namespace probecal {
namespace {

using test::Example;
using test::Same;
using test::TempFile;

CalibrationResult Simple() {
  CalibrationResult r;
  r.parameters.model = core::ModelType::kLinear;
  r.parameters.frame().model_parameters = {0, -1, 0, 1, 0, 0, 0, 0, 1};
  r.parameters.frame().machine_from_probe << 0, -1, 0, 1, 0, 0, 0, 0, 1;
  r.parameters.frame().tip_radius = 2.5;
  r.parameters.sphere_radius = 12.5;
  r.parameters.offsets = {Eigen::Vector3d::Zero(),
                          Eigen::Vector3d(0.1, -0.25, 2)};
  r.residuals.count = 4;
  r.residuals.rms = 1e-4;
  r.uncertainty.determined = true;
  r.summary.solver = SolverType::kCeres;
  r.summary.termination = TerminationType::kConvergence;
  return r;
}

CHeaderOptions Options(CHeaderPrecision precision) {
  CHeaderOptions o;
  o.precision = precision;
  o.source_name = "/some/where/rot90.json";
  o.header_name = "build/include/probe_cal.h";
  o.calibration_id = 0x0123456789abcdefULL;
  o.calibrated_at = "2026-12-17T11:42:28Z";
  return o;
}

std::string Header(const CalibrationResult& r, const CHeaderOptions& o) {
  std::string text;
  const Status status = CalibrationToCHeader(r, o, &text);
  EXPECT_TRUE(status.ok()) << status.message();
  return text;
}

// The text both precisions share, up to the struct's type.
std::string CommonHead(const std::string& precision_line,
                       const std::string& functions,
                       const std::string& rounding) {
  return "/* probe_cal.h: a probe calibration as constants for the probecal "
         "C API\n"
         " * (probecal/core/c_api.h, PROBECAL_C_API_VERSION 3), written by\n"
         " * `probecal export --format c-header`. It is C99 (designated\n"
         " * initialisers), not C++: include it from a C file.\n"
         " * Do not edit: export the calibration file again instead.\n"
         " *\n"
         " *   source        rot90.json\n"
         " *   id            0x0123456789abcdef (FNV-1a 64 of the file's "
         "bytes)\n"
         " *   date          2026-12-17T11:42:28Z\n"
         " *   model         linear\n"
         " *   determined    yes\n"
         " *   adequate      yes\n"
         " *   sphere radius 12.5 mm\n"
         " *   residuals     4 points, rms 0.0001 mm\n"
         " *   solver        ceres, CONVERGENCE\n"
         " *   orientations  2 (orientation model offset: one frame and tip "
         "radius, shared)\n"
         " *   precision     " +
         precision_line +
         "\n"
         " *\n"
         " * tip = scale + A deflection + offset[k] (mm), k the orientation, "
         "with\n" +
         functions + rounding +
         " */\n"
         "#ifndef PROBECAL_PROBE_CAL_H_\n"
         "#define PROBECAL_PROBE_CAL_H_\n"
         "\n"
         "#ifdef __cplusplus\n"
         "#error \"probe_cal.h is C99 (designated initialisers), not C++: "
         "include it from a C file\"\n"
         "#endif\n"
         "\n"
         "#include <stdint.h>\n"
         "\n"
         "#include \"probecal/core/c_api.h\"\n"
         "\n"
         "#if !defined(PROBECAL_C_API_VERSION) || PROBECAL_C_API_VERSION != "
         "3\n"
         "#error \"probe_cal.h was exported for the probecal C API version 3; "
         "this probecal/core/c_api.h defines another PROBECAL_C_API_VERSION "
         "or none: export the calibration again with the probecal whose "
         "c_api.h you build with (probecal export CAL.json --format "
         "c-header)\"\n"
         "#endif\n"
         "#if PROBECAL_C_MAX_ORIENTATIONS < 2\n"
         "#error \"probe_cal.h holds 2 head orientations; "
         "PROBECAL_C_MAX_ORIENTATIONS is smaller: build with "
         "-DPROBECAL_C_MAX_ORIENTATIONS=2 or more\"\n"
         "#endif\n"
         "\n"
         "#define PROBECAL_CALIBRATION_ID UINT64_C(0x0123456789abcdef)\n"
         "#define PROBECAL_CALIBRATION_MODEL \"linear\"\n"
         "#define PROBECAL_CALIBRATION_CALIBRATED_AT \"2026-12-17T11:42:28Z\" "
         "/* \"\": not recorded */\n"
         "\n";
}

// The struct's first lines, up to the matrix.
std::string StructHead(const std::string& type) {
  return "static const " + type + " PROBECAL_CALIBRATION = {\n" +
         "    .struct_size = sizeof(" + type + "),\n" +
         "    .api_version = PROBECAL_C_API_VERSION,\n"
         "    .max_orientations = PROBECAL_C_MAX_ORIENTATIONS,\n"
         "    .flags = 0,\n"
         "    .num_orientations = 2,\n"
         "    .calibration_id = UINT64_C(0x0123456789abcdef),\n"
         "    /* A, row-major; [0] serves every orientation */\n";
}

TEST(CHeaderExportTest, ExactTextDouble) {
  EXPECT_EQ(
      Header(Simple(), Options(CHeaderPrecision::kDouble)),
      CommonHead("double",
                 " * probecal_tip_center() and probecal_surface_point(); "
                 "link\n"
                 " * probecal::core_c.\n",
                 " * Rounding: double. Below 2048 mm a double's spacing is "
                 "2^-42 mm\n"
                 " * (0.2 pm): rounding is far below any probe's noise.\n") +
          StructHead("probecal_calibration") +
          "    .machine_from_probe = {[0] = {0, -1, 0,\n"
          "                                  1, 0, 0,\n"
          "                                  0, 0, 1}},\n"
          "    .tip_radius = {[0] = 2.5}, /* mm */\n"
          "    /* mm; [0], the reference orientation's, is zero */\n"
          "    .offset_in_machine = {[0] = {0, 0, 0},\n"
          "                          [1] = {0.10000000000000001, -0.25, "
          "2}}};\n"
          "\n"
          "#endif /* PROBECAL_PROBE_CAL_H_ */\n");
}

TEST(CHeaderExportTest, ExactTextFloat) {
  EXPECT_EQ(
      Header(Simple(), Options(CHeaderPrecision::kFloat)),
      CommonHead(
          "float",
          " * probecal_tip_center_f() and probecal_surface_point_f(); link\n"
          " * probecal::core_c.\n",
          " * Rounding: float. Below 2048 mm a float's spacing is 2^-13 mm\n"
          " * (0.12 um), so each rounding of a machine coordinate errs by up\n"
          " * to 0.06 um; the all-float functions (probecal_tip_center_f(),\n"
          " * probecal_surface_point_f()) were measured off by up to 0.15 um\n"
          " * (tip) and 0.21 um (surface) at 1000 mm, 0.32 and 0.45 um at\n"
          " * 2000 mm. For 0.1 um work keep the scale reading in double:\n"
          " * probecal_tip_center_mixed() and probecal_surface_point_mixed()\n"
          " * take it with this float calibration (within 0.081 um with\n"
          " * offsets up to 300 mm, see probecal/core/c_api.h).\n") +
          StructHead("probecal_calibration_f") +
          "    .machine_from_probe = {[0] = {0.0f, -1.0f, 0.0f,\n"
          "                                  1.0f, 0.0f, 0.0f,\n"
          "                                  0.0f, 0.0f, 1.0f}},\n"
          "    .tip_radius = {[0] = 2.5f}, /* mm */\n"
          "    /* mm; [0], the reference orientation's, is zero */\n"
          "    .offset_in_machine = {[0] = {0.0f, 0.0f, 0.0f},\n"
          "                          [1] = {0.100000001f, -0.25f, "
          "2.0f}}};\n"
          "\n"
          "#endif /* PROBECAL_PROBE_CAL_H_ */\n");
}

// The numbers after `begin` in `text` (comments skipped), parsed with
// strtod; `float_suffix`: each ends in f.
std::vector<double> Numbers(const std::string& text, const char* begin,
                            bool float_suffix) {
  std::vector<double> values;
  const std::size_t at = text.find(begin);
  EXPECT_NE(at, std::string::npos) << begin;
  if (at == std::string::npos) return values;
  const char* p = text.c_str() + at + std::strlen(begin);
  while (*p != '\0') {
    if (*p == '/' && p[1] == '*') {  // Skip comments.
      p = std::strstr(p, "*/");
      if (p == nullptr) break;
      p += 2;
      continue;
    }
    if (*p == '[') {  // Skip designators.
      p = std::strchr(p, ']');
      if (p == nullptr) break;
      ++p;
      continue;
    }
    if (std::isdigit(static_cast<unsigned char>(*p)) || *p == '-') {
      char* end = nullptr;
      values.push_back(std::strtod(p, &end));
      EXPECT_EQ(*end == 'f', float_suffix) << p;
      p = *end == 'f' ? end + 1 : end;
      continue;
    }
    ++p;
  }
  return values;
}

// Each value as written: the double exactly, or the float nearest it.
void ExpectReadBack(const std::vector<double>& values,
                    const std::vector<double>& expected, bool is_float) {
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (is_float) {
      EXPECT_EQ(static_cast<float>(values[i]), static_cast<float>(expected[i]))
          << i;
    } else {
      EXPECT_TRUE(Same(values[i], expected[i])) << i;
    }
  }
}

// 17 significant digits for double: they read back exactly; 9 and an f for
// float: they read back as the float nearest each double.
TEST(CHeaderExportTest, NumbersReadBackBitForBit) {
  CalibrationResult r = Example(core::ModelType::kPaper5, 3);
  CHeaderOptions o = Options(CHeaderPrecision::kDouble);
  o.force = true;  // the example is not determined
  for (const CHeaderPrecision precision :
       {CHeaderPrecision::kDouble, CHeaderPrecision::kFloat}) {
    o.precision = precision;
    const bool is_float = precision == CHeaderPrecision::kFloat;
    const std::vector<double> values =
        Numbers(Header(r, o), "    .machine_from_probe = ", is_float);
    // 9 matrix entries, the radius, 3 offsets.
    ASSERT_EQ(values.size(), 9u + 1u + 9u);
    std::vector<double> expected;
    for (int i = 0; i < 9; ++i) {
      expected.push_back(r.parameters.frame().machine_from_probe(i / 3, i % 3));
    }
    expected.push_back(r.parameters.frame().tip_radius);
    for (int k = 0; k < 3; ++k) {
      for (int j = 0; j < 3; ++j) {
        expected.push_back(r.parameters.offsets[k](j));
      }
    }
    ExpectReadBack(values, expected, is_float);
  }
}

TEST(CHeaderExportTest, FramePerOrientationAndQuadraticTerms) {
  // A star stylus of three tips on a non-linear probe: each tip its own
  // matrix, radius and Q.
  CalibrationResult r = Example(core::ModelType::kLinear, 3);
  r.parameters.model = core::ModelType::kQuadratic;
  r.parameters.orientation_model = OrientationModel::kTip;
  r.parameters.frames.resize(3, r.parameters.frame());
  for (int k = 0; k < 3; ++k) {
    ProbeFrame& f = r.parameters.frames[static_cast<std::size_t>(k)];
    f.machine_from_probe *= 1.0 + 0.125 * k;
    f.tip_radius = 1.0 / 3.0 + k;
    for (int i = 0; i < 18; ++i) f.quadratic(i / 6, i % 6) = 1e-3 * (i - 7 * k);
  }
  CHeaderOptions o = Options(CHeaderPrecision::kDouble);
  o.force = true;  // the example's residuals are not a fit
  for (const CHeaderPrecision precision :
       {CHeaderPrecision::kDouble, CHeaderPrecision::kFloat}) {
    o.precision = precision;
    const bool is_float = precision == CHeaderPrecision::kFloat;
    const std::string h = Header(r, o);
    EXPECT_NE(h.find("    .flags = "
                     "PROBECAL_CALIBRATION_PER_ORIENTATION_FRAME |\n"
                     "              PROBECAL_CALIBRATION_QUADRATIC,\n"),
              std::string::npos)
        << h;
    EXPECT_NE(h.find(" *   orientations  3 (orientation model tip: a frame and "
                     "tip radius per orientation)\n"),
              std::string::npos);
    EXPECT_NE(h.find(" * tip = scale + A[k] p + Q[k] m(p) + offset[k] (mm), k "
                     "the orientation, m(p) =\n"),
              std::string::npos);
    // In the struct's order: the matrices, the radii, the offsets, Q.
    std::vector<double> expected;
    for (int k = 0; k < 3; ++k) {
      const Eigen::Matrix3d& a = r.parameters.frames[k].machine_from_probe;
      for (int i = 0; i < 9; ++i) expected.push_back(a(i / 3, i % 3));
    }
    for (int k = 0; k < 3; ++k) {
      expected.push_back(r.parameters.frames[k].tip_radius);
    }
    for (int k = 0; k < 3; ++k) {
      for (int j = 0; j < 3; ++j) {
        expected.push_back(r.parameters.offsets[k](j));
      }
    }
    for (int k = 0; k < 3; ++k) {
      for (int i = 0; i < 18; ++i) {
        expected.push_back(r.parameters.frames[k].quadratic(i / 6, i % 6));
      }
    }
    const std::vector<double> values =
        Numbers(h, "    .machine_from_probe = ", is_float);
    ASSERT_EQ(values.size(), expected.size());
    ExpectReadBack(values, expected, is_float);
  }
}

TEST(CHeaderExportTest, FloatBeyondItsRangeIsRefused) {
  CalibrationResult r = Simple();
  r.parameters.offsets[1](2) = 1e39;
  CHeaderOptions o = Options(CHeaderPrecision::kFloat);
  std::string text = "unchanged";
  const Status status = CalibrationToCHeader(r, o, &text);
  ASSERT_FALSE(status.ok());
  EXPECT_NE(status.message().find("--precision float: the calibration holds "
                                  "values beyond float's range"),
            std::string::npos)
      << status.message();
  EXPECT_EQ(text, "unchanged");
  o.precision = CHeaderPrecision::kDouble;
  EXPECT_TRUE(CalibrationToCHeader(r, o, &text).ok());
}

TEST(CHeaderExportTest, AtMostTheCApisOrientations) {
  CalibrationResult r = Simple();
  r.parameters.offsets.resize(PROBECAL_C_MAX_ORIENTATIONS,
                              Eigen::Vector3d(1, 2, 3));
  r.parameters.offsets[0].setZero();
  const CHeaderOptions o = Options(CHeaderPrecision::kDouble);
  std::string text;
  EXPECT_TRUE(CalibrationToCHeader(r, o, &text).ok());
  EXPECT_NE(text.find("#if PROBECAL_C_MAX_ORIENTATIONS < 16\n"),
            std::string::npos);
  r.parameters.offsets.emplace_back(4, 5, 6);
  text = "unchanged";
  const Status status = CalibrationToCHeader(r, o, &text);
  ASSERT_FALSE(status.ok());
  EXPECT_NE(status.message().find("17 head orientations; the C API "
                                  "(probecal/core/c_api.h) holds at most "
                                  "PROBECAL_C_MAX_ORIENTATIONS = 16"),
            std::string::npos)
      << status.message();
  EXPECT_EQ(text, "unchanged");
}

TEST(CHeaderExportTest, CalibrationIdIsFnv1a64) {
  // The FNV-1a reference values (offset basis, "a", "foobar").
  EXPECT_EQ(CalibrationId(""), 0xcbf29ce484222325ULL);
  EXPECT_EQ(CalibrationId("a"), 0xaf63dc4c8601ec8cULL);
  EXPECT_EQ(CalibrationId("foobar"), 0x85944171f73967e8ULL);
  // Bytes above 0x7F count as unsigned.
  EXPECT_NE(CalibrationId("\xC2\xB5"), CalibrationId("\x42\x35"));
}

TEST(CHeaderExportTest, NameIsACIdentifierOfItsOwn) {
  for (const char* good : {"PROBECAL_CALIBRATION", "stylus_a", "S2", "x",
                           "Probecal_x", "PROBECAL_STYLUS_2"}) {
    EXPECT_TRUE(CheckCHeaderName(good).ok()) << good;
  }
  struct Bad {
    std::string name;
    const char* why;
  };
  for (const Bad& bad : std::vector<Bad>{
           {"", "is empty"},
           {"2nd", "starts with a digit"},
           {"a-b", "is not a C identifier"},
           {"caf\xC3\xA9", "is not a C identifier"},
           {"a b", "is not a C identifier"},
           {"_x", "starts with an underscore"},
           {"__x", "starts with an underscore"},
           {"_X", "starts with an underscore"},
           {"int", "is a C keyword"},
           {"static", "is a C keyword"},
           {"bool", "is a C keyword"},
           {"probecal_calibration", "is in the C API's namespace"},
           {"PROBECAL_C_API_VERSION", "is in the C API's namespace"},
           {std::string(kMaxCHeaderName + 1, 'a'), "characters; at most 48"}}) {
    const Status status = CheckCHeaderName(bad.name);
    ASSERT_FALSE(status.ok()) << bad.name;
    EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
    EXPECT_NE(status.message().find(bad.why), std::string::npos)
        << status.message();
    EXPECT_EQ(status.message().rfind("--name '", 0), 0u) << status.message();
  }
  EXPECT_TRUE(CheckCHeaderName(std::string(kMaxCHeaderName, 'a')).ok());
  // The header refuses a bad name too.
  CHeaderOptions o = Options(CHeaderPrecision::kDouble);
  o.name = "float";
  std::string text;
  EXPECT_FALSE(CalibrationToCHeader(Simple(), o, &text).ok());
}

TEST(CHeaderExportTest, NameNamesTheConstantAndItsMacros) {
  CHeaderOptions o = Options(CHeaderPrecision::kFloat);
  o.name = "stylus_b";
  const std::string text = Header(Simple(), o);
  EXPECT_NE(text.find("static const probecal_calibration_f stylus_b = {\n"),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("#define stylus_b_ID UINT64_C(0x0123456789abcdef)\n"),
            std::string::npos);
  EXPECT_NE(text.find("#define stylus_b_MODEL \"linear\"\n"),
            std::string::npos);
  EXPECT_NE(text.find("#define stylus_b_CALIBRATED_AT "
                      "\"2026-12-17T11:42:28Z\""),
            std::string::npos);
  EXPECT_EQ(text.find("PROBECAL_CALIBRATION"), std::string::npos);
}

TEST(CHeaderExportTest, DateNotRecorded) {
  CHeaderOptions o = Options(CHeaderPrecision::kDouble);
  o.calibrated_at.clear();
  const std::string text = Header(Simple(), o);
  EXPECT_NE(text.find(" *   date          not recorded\n"), std::string::npos)
      << text;
  EXPECT_NE(text.find("#define PROBECAL_CALIBRATION_CALIBRATED_AT \"\" "),
            std::string::npos);
}

TEST(CHeaderExportTest, RefusesWhatIsUnfitUnlessForced) {
  CalibrationResult r = Simple();
  r.uncertainty.determined = false;
  r.uncertainty.undetermined = {{"tip_radius", ""}, {"offsets[1][2]", ""}};
  r.adequacy.adequate = false;
  AdequacyCheck check;
  check.check = "orientation_means";
  check.detail = "orientation 1 is 0.4 um off";
  r.adequacy.inadequacies = {check};
  const Status fitness = CheckExportable(r);
  ASSERT_FALSE(fitness.ok());
  EXPECT_EQ(fitness.message(),
            "the data do not determine it (tip_radius, offsets[1][2]); the "
            "model does not fit the data (failed: orientation_means "
            "(orientation 1 is 0.4 um off))");
  CHeaderOptions o = Options(CHeaderPrecision::kDouble);
  std::string text = "unchanged";
  const Status status = CalibrationToCHeader(r, o, &text);
  ASSERT_FALSE(status.ok());
  EXPECT_EQ(status.message(),
            "refusing to export a calibration unfit for measurement: " +
                fitness.message() + " (CHeaderOptions::force exports it)");
  EXPECT_EQ(text, "unchanged");
  o.force = true;
  text = Header(r, o);
  EXPECT_NE(text.find(" *   determined    NO (not determined by the data: "
                      "tip_radius, offsets[1][2])\n"
                      " *   adequate      NO (failed: orientation_means)\n"),
            std::string::npos)
      << text;
  // The note, wrapped to lines of at most 72 columns.
  const std::size_t note = text.find(" * EXPORTED WITH --force: ");
  const std::size_t note_end = text.find("\n *\n", note);
  ASSERT_NE(note_end, std::string::npos) << text;
  std::string unwrapped = text.substr(note, note_end - note);
  for (std::size_t at = 0, next = 0; at < unwrapped.size(); at = next + 1) {
    next = std::min(unwrapped.find('\n', at), unwrapped.size());
    EXPECT_LE(next - at, 72u) << unwrapped.substr(at, next - at);
  }
  for (std::size_t at; (at = unwrapped.find("\n * ")) != std::string::npos;) {
    unwrapped.replace(at, 4, " ");
  }
  EXPECT_EQ(unwrapped, " * EXPORTED WITH --force: unfit for measurement: " +
                           fitness.message() + ".");
  // Each alone.
  r.adequacy = ModelAdequacy();
  EXPECT_EQ(CheckExportable(r).message(),
            "the data do not determine it (tip_radius, offsets[1][2])");
  r.uncertainty.determined = true;
  EXPECT_TRUE(CheckExportable(r).ok());
  EXPECT_EQ(Header(r, o).find("--force"), std::string::npos);
}

TEST(CHeaderExportTest, UnsafeNamesInTheCommentAndStrings) {
  CalibrationResult r = Simple();
  r.uncertainty.determined = false;
  r.uncertainty.undetermined = {{"tip_radius", ""}, {"matrix*/[0][1]", ""}};
  CHeaderOptions o = Options(CHeaderPrecision::kDouble);
  o.force = true;
  o.source_name = "dir/na*me\n.json";
  o.header_name = "9 \"lives\".h";
  const std::string text = Header(r, o);
  EXPECT_NE(text.find(" *   source        na*me?.json\n"), std::string::npos)
      << text;
  EXPECT_NE(text.find("determined    NO (not determined by the data: "
                      "tip_radius, matrix* /[0][1])"),
            std::string::npos)
      << text;
  // One comment close in the provenance block, none before it.
  const std::size_t close = text.find("*/");
  EXPECT_EQ(close, text.find(" */\n#ifndef") + 1);
  EXPECT_NE(text.find("#ifndef PROBECAL_9__LIVES__H_\n"), std::string::npos);
  // No quote inside the #error strings.
  EXPECT_NE(text.find("#error \"9 ?lives?.h is C99"), std::string::npos)
      << text;
}

TEST(CHeaderExportTest, SameCalibrationSameBytes) {
  CHeaderOptions o = Options(CHeaderPrecision::kFloat);
  o.force = true;
  EXPECT_EQ(Header(Example(core::ModelType::kRigid, 2), o),
            Header(Example(core::ModelType::kRigid, 2), o));
}

TEST(CHeaderExportTest, WriteIsWholeOrNothing) {
  CalibrationResult r = Simple();
  r.parameters.frame().tip_radius = -1.0;
  TempFile file;
  ASSERT_TRUE(WriteFileAtomically(file.path(), "before").ok());
  EXPECT_FALSE(
      WriteCalibrationCHeader(file.path(), r, CHeaderOptions()).ok());
  std::string content;
  ASSERT_TRUE(ReadFile(file.path(), &content).ok());
  EXPECT_EQ(content, "before");
  ASSERT_TRUE(
      WriteCalibrationCHeader(file.path(), Simple(), CHeaderOptions()).ok());
  ASSERT_TRUE(ReadFile(file.path(), &content).ok());
  EXPECT_NE(content.find("PROBECAL_CALIBRATION"), std::string::npos);
}

}  // namespace
}  // namespace probecal
