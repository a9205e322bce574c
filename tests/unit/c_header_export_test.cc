// The C header export (io/c_header_export.h): its exact text, numbers that
// read back bit for bit, the C API's capacity, comment-safe provenance.
#include "probecal/io/c_header_export.h"

#include <gtest/gtest.h>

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

TEST(CHeaderExportTest, ExactText) {
  std::string text;
  const Status status = CalibrationToCHeader(
      Simple(), "/some/where/rot90.json", "build/include/probe_cal.h", &text);
  ASSERT_TRUE(status.ok()) << status.message();
  EXPECT_EQ(text,
            "/* probe_cal.h: a probe calibration as constants for the "
            "probecal C API\n"
            " * (probecal/core/c_api.h), written by `probecal export "
            "--format c-header`.\n"
            " * Do not edit: export the calibration file again instead.\n"
            " *\n"
            " *   source        rot90.json\n"
            " *   model         linear\n"
            " *   determined    yes\n"
            " *   sphere radius 12.5 mm\n"
            " *   residuals     4 points, rms 0.0001 mm\n"
            " *   solver        ceres, CONVERGENCE\n"
            " *   orientations  2\n"
            " *\n"
            " * tip = scale + A deflection + offset[orientation] (mm), with\n"
            " * probecal_tip_center() and probecal_surface_point(); link\n"
            " * probecal::core_c.\n"
            " */\n"
            "#ifndef PROBECAL_PROBE_CAL_H_\n"
            "#define PROBECAL_PROBE_CAL_H_\n"
            "\n"
            "#include \"probecal/core/c_api.h\"\n"
            "\n"
            "static const probecal_calibration PROBECAL_CALIBRATION = {\n"
            "    /* machine_from_probe A, row-major */\n"
            "    {0, -1, 0,\n"
            "     1, 0, 0,\n"
            "     0, 0, 1},\n"
            "    /* tip_radius, mm */\n"
            "    2.5,\n"
            "    /* num_orientations */\n"
            "    2,\n"
            "    /* offset_in_machine[orientation], mm; [0] is the "
            "reference */\n"
            "    {{0, 0, 0},\n"
            "     {0.10000000000000001, -0.25, 2}}};\n"
            "\n"
            "#endif /* PROBECAL_PROBE_CAL_H_ */\n");
}

// The header's numbers have 17 significant digits: they read back exactly.
TEST(CHeaderExportTest, NumbersReadBackBitForBit) {
  const CalibrationResult r = Example(core::ModelType::kPaper5, 3);
  std::string text;
  ASSERT_TRUE(CalibrationToCHeader(r, "cal.json", "probe_cal.h", &text).ok());
  const std::size_t begin = text.find("PROBECAL_CALIBRATION = {");
  ASSERT_NE(begin, std::string::npos);
  std::vector<double> values;
  const char* p = text.c_str() + begin;
  while (*p != '\0') {
    if (*p == '/' && p[1] == '*') {  // Skip comments.
      p = std::strstr(p, "*/");
      if (p == nullptr) break;
      p += 2;
      continue;
    }
    if (std::isdigit(static_cast<unsigned char>(*p)) || *p == '-') {
      char* end = nullptr;
      values.push_back(std::strtod(p, &end));
      p = end;
      continue;
    }
    ++p;
  }
  // 9 matrix entries, the radius, the count, 3 offsets.
  ASSERT_EQ(values.size(), 9u + 1u + 1u + 9u);
  for (int i = 0; i < 9; ++i) {
    EXPECT_TRUE(
        Same(values[i], r.parameters.frame().machine_from_probe(i / 3, i % 3)))
        << i;
  }
  EXPECT_TRUE(Same(values[9], r.parameters.frame().tip_radius));
  EXPECT_EQ(values[10], 3.0);
  for (int k = 0; k < 3; ++k) {
    for (int j = 0; j < 3; ++j) {
      EXPECT_TRUE(Same(values[11 + 3 * k + j], r.parameters.offsets[k](j)));
    }
  }
}

TEST(CHeaderExportTest, AtMostTheCApisOrientations) {
  CalibrationResult r = Simple();
  r.parameters.offsets.resize(PROBECAL_C_MAX_ORIENTATIONS,
                              Eigen::Vector3d(1, 2, 3));
  r.parameters.offsets[0].setZero();
  std::string text;
  EXPECT_TRUE(CalibrationToCHeader(r, "cal.json", "probe_cal.h", &text).ok());
  r.parameters.offsets.emplace_back(4, 5, 6);
  text = "unchanged";
  const Status status =
      CalibrationToCHeader(r, "cal.json", "probe_cal.h", &text);
  ASSERT_FALSE(status.ok());
  EXPECT_NE(status.message().find("17 head orientations; the C API "
                                  "(probecal/core/c_api.h) holds at most "
                                  "PROBECAL_C_MAX_ORIENTATIONS = 16"),
            std::string::npos)
      << status.message();
  EXPECT_EQ(text, "unchanged");
}

TEST(CHeaderExportTest, UndeterminedAndUnsafeNamesInTheComment) {
  CalibrationResult r = Simple();
  r.uncertainty.determined = false;
  r.uncertainty.undetermined = {{"tip_radius", ""}, {"matrix*/[0][1]", ""}};
  std::string text;
  ASSERT_TRUE(
      CalibrationToCHeader(r, "dir/na*me\n.json", "9 lives.h", &text).ok());
  EXPECT_NE(text.find(" *   source        na*me?.json\n"), std::string::npos)
      << text;
  EXPECT_NE(text.find("determined    NO (not determined by the data: "
                      "tip_radius, matrix* /[0][1])"),
            std::string::npos)
      << text;
  // One comment close in the provenance block, none before it.
  const std::size_t close = text.find("*/");
  EXPECT_EQ(close, text.find(" */\n#ifndef") + 1);
  EXPECT_NE(text.find("#ifndef PROBECAL_9_LIVES_H_\n"), std::string::npos);
}

TEST(CHeaderExportTest, SameCalibrationSameBytes) {
  std::string a, b;
  ASSERT_TRUE(
      CalibrationToCHeader(Example(core::ModelType::kRigid, 2), "a", "x.h", &a)
          .ok());
  ASSERT_TRUE(
      CalibrationToCHeader(Example(core::ModelType::kRigid, 2), "a", "x.h", &b)
          .ok());
  EXPECT_EQ(a, b);
}

TEST(CHeaderExportTest, WriteIsWholeOrNothing) {
  CalibrationResult r = Simple();
  r.parameters.frame().tip_radius = -1.0;
  TempFile file;
  ASSERT_TRUE(WriteFileAtomically(file.path(), "before").ok());
  EXPECT_FALSE(WriteCalibrationCHeader(file.path(), r, "cal.json").ok());
  std::string content;
  ASSERT_TRUE(ReadFile(file.path(), &content).ok());
  EXPECT_EQ(content, "before");
  ASSERT_TRUE(WriteCalibrationCHeader(file.path(), Simple(), "cal.json").ok());
  ASSERT_TRUE(ReadFile(file.path(), &content).ok());
  EXPECT_NE(content.find("PROBECAL_CALIBRATION"), std::string::npos);
}

}  // namespace
}  // namespace probecal
