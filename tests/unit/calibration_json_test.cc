// The calibration JSON reader against its writer, and the C header export.
#include "probecal/io/calibration_json.h"

#include <gtest/gtest.h>
#include <stdlib.h>
#include <unistd.h>

#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <limits>
#include <memory>
#include <nlohmann/json.hpp>
#include <ostream>
#include <string>
#include <vector>

#include "probecal/core/c_api.h"
#include "probecal/core/probe_model.h"
#include "probecal/io/atomic_file.h"
#include "probecal/io/csv.h"

namespace probecal {
namespace {

using nlohmann::json;

constexpr char kSource[] = "cal.json";

// A calibration with every field set to a value that is awkward to print:
// thirds, tiny and huge magnitudes, a subnormal, a negative zero.
CalibrationResult Example(core::ModelType model, int num_orientations) {
  CalibrationResult r;
  r.model = model;
  switch (model) {
    case core::ModelType::kPaper5:
      r.model_parameters = {0.99, 0.02, 0.05, 1.0 / 3.0, 0.03};
      break;
    case core::ModelType::kRigid:
      r.model_parameters = {0.99, 0.01, -0.02, 0.03};
      break;
    case core::ModelType::kLinear:
      r.model_parameters = {1.01,      -0.02, 0.05,   0.021, 0.99,
                            1.0 / 3.0, 0.06,  -0.034, 1.002};
      break;
  }
  EXPECT_EQ(core::MatrixFromParameters(model, r.model_parameters.data(),
                                       &r.machine_from_probe),
            core::CoreStatus::kOk);
  EXPECT_EQ(core::UnitAxes<double>(r.machine_from_probe, &r.unit_axes),
            core::CoreStatus::kOk);
  r.sphere_radius = 12.700000000000001;
  r.tip_radius = 1.0 / 3.0;
  r.sphere_center = Eigen::Vector3d(312.5 + 1e-7, -148.25, -402.75);
  r.offsets.assign(1, Eigen::Vector3d::Zero());
  r.offsets_sd.assign(1, Eigen::Vector3d::Zero());
  for (int k = 1; k < num_orientations; ++k) {
    r.offsets.emplace_back(0.1 * k, -0.0, 1.0 / (k + 2));
    r.offsets_sd.emplace_back(1e-300 * k, 5e-324, 2e-6);
  }
  r.residuals.count = 1234;
  r.residuals.rms = 1.4726175493753638e-4;
  r.residuals.max_abs = std::numeric_limits<double>::max();
  r.residuals.form = 1e-17;
  r.tip_radius_sd = 1.4299421303062207e-05;
  r.sphere_center_sd = Eigen::Vector3d(1e-5, 2e-5, 3e-5);
  r.matrix_sd = Eigen::Matrix3d::Constant(1.0 / 7.0);
  r.matrix_sd(2, 1) = 6e-4;
  r.unit_axes_sd = Eigen::Matrix3d::Constant(2.0 / 7.0);
  r.residual_sigma = 0.1;
  r.max_deflection = 0.3089037879787977;
  r.num_unknowns = 13;
  r.rank = 12;
  r.condition_number = 7.477879641129431e5;
  r.determined = false;
  r.undetermined = {{"matrix[0][1]", "sd 2 um > 1 um"},
                    {"tip_radius", "\"quoted\", \xC2\xB5m, tab\there"}};
  r.outliers = {3, 1233};
  r.summary.solver = "simplex-ga";
  r.summary.progressive = "spread";
  StageSummary stage;
  stage.points = 64;
  stage.iterations = 7;
  stage.evaluations = 1000;
  stage.seconds = 0.125;
  stage.cost = 1e-12;
  r.summary.stages = {stage, stage};
  r.summary.stages[1].points = 1234;
  r.summary.stages[1].iterations = -1;
  r.summary.start = StartKind::kClosedForm;
  r.summary.termination = TerminationType::kNoConvergence;
  r.summary.message = "line one\nline two";
  r.summary.iterations = 42;
  r.summary.evaluations = -1;
  r.summary.seconds = 0.011412988;
  r.summary.initial_cost = 6.766602425274239e-06;
  r.summary.final_cost = 6.766039633791631e-06;
  return r;
}

// Bit-for-bit equality of doubles (distinguishes -0 from 0).
bool Same(double a, double b) {
  return std::memcmp(&a, &b, sizeof(double)) == 0;
}

template <typename Derived>
bool Same(const Eigen::MatrixBase<Derived>& a,
          const Eigen::MatrixBase<Derived>& b) {
  for (Eigen::Index i = 0; i < a.size(); ++i) {
    if (!Same(a.derived().data()[i], b.derived().data()[i])) return false;
  }
  return true;
}

void ExpectSameCalibration(const CalibrationResult& a,
                           const CalibrationResult& b) {
  EXPECT_EQ(a.model, b.model);
  EXPECT_TRUE(Same(a.sphere_radius, b.sphere_radius));
  EXPECT_TRUE(Same(a.tip_radius, b.tip_radius));
  EXPECT_TRUE(Same(a.sphere_center, b.sphere_center));
  EXPECT_TRUE(Same(a.machine_from_probe, b.machine_from_probe));
  EXPECT_TRUE(Same(a.unit_axes, b.unit_axes));
  ASSERT_EQ(a.offsets.size(), b.offsets.size());
  for (std::size_t k = 0; k < a.offsets.size(); ++k) {
    EXPECT_TRUE(Same(a.offsets[k], b.offsets[k])) << k;
  }
  ASSERT_EQ(a.model_parameters.size(), b.model_parameters.size());
  for (std::size_t i = 0; i < a.model_parameters.size(); ++i) {
    EXPECT_TRUE(Same(a.model_parameters[i], b.model_parameters[i])) << i;
  }
  EXPECT_EQ(a.residuals.count, b.residuals.count);
  EXPECT_TRUE(Same(a.residuals.rms, b.residuals.rms));
  EXPECT_TRUE(Same(a.residuals.max_abs, b.residuals.max_abs));
  EXPECT_TRUE(Same(a.residuals.form, b.residuals.form));
  EXPECT_TRUE(Same(a.tip_radius_sd, b.tip_radius_sd));
  EXPECT_TRUE(Same(a.sphere_center_sd, b.sphere_center_sd));
  EXPECT_TRUE(Same(a.matrix_sd, b.matrix_sd));
  EXPECT_TRUE(Same(a.unit_axes_sd, b.unit_axes_sd));
  ASSERT_EQ(a.offsets_sd.size(), b.offsets_sd.size());
  for (std::size_t k = 0; k < a.offsets_sd.size(); ++k) {
    EXPECT_TRUE(Same(a.offsets_sd[k], b.offsets_sd[k])) << k;
  }
  EXPECT_TRUE(Same(a.residual_sigma, b.residual_sigma));
  EXPECT_TRUE(Same(a.max_deflection, b.max_deflection));
  EXPECT_EQ(a.num_unknowns, b.num_unknowns);
  EXPECT_EQ(a.rank, b.rank);
  EXPECT_TRUE(Same(a.condition_number, b.condition_number));
  EXPECT_EQ(a.determined, b.determined);
  ASSERT_EQ(a.undetermined.size(), b.undetermined.size());
  for (std::size_t i = 0; i < a.undetermined.size(); ++i) {
    EXPECT_EQ(a.undetermined[i].quantity, b.undetermined[i].quantity);
    EXPECT_EQ(a.undetermined[i].reason, b.undetermined[i].reason);
  }
  EXPECT_EQ(a.outliers, b.outliers);
  const SolverSummary& s = a.summary;
  const SolverSummary& t = b.summary;
  EXPECT_EQ(s.solver, t.solver);
  EXPECT_EQ(s.progressive, t.progressive);
  ASSERT_EQ(s.stages.size(), t.stages.size());
  for (std::size_t i = 0; i < s.stages.size(); ++i) {
    EXPECT_EQ(s.stages[i].points, t.stages[i].points);
    EXPECT_EQ(s.stages[i].iterations, t.stages[i].iterations);
    EXPECT_EQ(s.stages[i].evaluations, t.stages[i].evaluations);
    EXPECT_TRUE(Same(s.stages[i].seconds, t.stages[i].seconds));
    EXPECT_TRUE(Same(s.stages[i].cost, t.stages[i].cost));
  }
  EXPECT_EQ(s.start, t.start);
  EXPECT_EQ(s.termination, t.termination);
  EXPECT_EQ(s.message, t.message);
  EXPECT_EQ(s.iterations, t.iterations);
  EXPECT_EQ(s.evaluations, t.evaluations);
  EXPECT_TRUE(Same(s.seconds, t.seconds));
  EXPECT_TRUE(Same(s.initial_cost, t.initial_cost));
  EXPECT_TRUE(Same(s.final_cost, t.final_cost));
}

class RoundTripTest : public ::testing::TestWithParam<core::ModelType> {};

TEST_P(RoundTripTest, WriteThenReadIsBitForBit) {
  const CalibrationResult written = Example(GetParam(), 4);
  const std::string text = CalibrationToJson(written);
  CalibrationResult read;
  const Status status = ParseCalibrationJson(text, kSource, &read);
  ASSERT_TRUE(status.ok()) << status.message();
  ExpectSameCalibration(written, read);
  EXPECT_EQ(CalibrationToJson(read), text);
  // Fields the file does not hold stay empty.
  EXPECT_TRUE(read.point_residuals.empty());
  EXPECT_TRUE(read.summary.ceres_report.empty());
}

INSTANTIATE_TEST_SUITE_P(Models, RoundTripTest,
                         ::testing::Values(core::ModelType::kPaper5,
                                           core::ModelType::kRigid,
                                           core::ModelType::kLinear));

// A fresh file path, removed at the end of the test.
class TempFile {
 public:
  TempFile() {
    std::string pattern = ::testing::TempDir() + "calibration_json_XXXXXX";
    std::vector<char> buffer(pattern.begin(), pattern.end());
    buffer.push_back('\0');
    const int fd = ::mkstemp(buffer.data());
    EXPECT_GE(fd, 0);
    if (fd >= 0) ::close(fd);
    path_ = buffer.data();
  }
  ~TempFile() { std::remove(path_.c_str()); }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

TEST(CalibrationJsonTest, RoundTripThroughAFile) {
  const CalibrationResult written = Example(core::ModelType::kLinear, 1);
  TempFile file;
  ASSERT_TRUE(WriteCalibrationJson(file.path(), written).ok());
  CalibrationResult read;
  const Status status = ReadCalibrationJson(file.path(), &read);
  ASSERT_TRUE(status.ok()) << status.message();
  ExpectSameCalibration(written, read);
}

// What `probecal calibrate` writes, from the real engine, reads back.
TEST(CalibrationJsonTest, RoundTripOfARealCalibration) {
  Dataset dataset;
  const Status read_data = ReadDatasetCsv(
      std::string(PROBECAL_SOURCE_DIR) + "/data/sample.csv", &dataset);
  ASSERT_TRUE(read_data.ok()) << read_data.message();
  CalibrationOptions options;
  options.sphere_radius = 25.0;
  CalibrationResult written;
  const Status calibrated = Calibrate(dataset, options, &written);
  ASSERT_TRUE(calibrated.ok()) << calibrated.message();
  const std::string text = CalibrationToJson(written);
  CalibrationResult read;
  const Status status = ParseCalibrationJson(text, kSource, &read);
  ASSERT_TRUE(status.ok()) << status.message();
  ExpectSameCalibration(written, read);
}

TEST(CalibrationJsonTest, NullStatisticsReadAsNaN) {
  CalibrationResult written = Example(core::ModelType::kRigid, 2);
  written.tip_radius_sd = std::numeric_limits<double>::infinity();
  written.condition_number = std::numeric_limits<double>::quiet_NaN();
  written.matrix_sd(1, 2) = std::numeric_limits<double>::infinity();
  const std::string text = CalibrationToJson(written);
  CalibrationResult read;
  const Status status = ParseCalibrationJson(text, kSource, &read);
  ASSERT_TRUE(status.ok()) << status.message();
  EXPECT_TRUE(std::isnan(read.tip_radius_sd));
  EXPECT_TRUE(std::isnan(read.condition_number));
  EXPECT_TRUE(std::isnan(read.matrix_sd(1, 2)));
  EXPECT_EQ(CalibrationToJson(read), text);
}

// --- Rejections ------------------------------------------------------------

// A sentinel the reader must leave untouched when it fails.
CalibrationResult Sentinel() {
  CalibrationResult r;
  r.tip_radius = 99.0;
  r.summary.message = "sentinel";
  return r;
}

Status ParseText(const std::string& text) {
  CalibrationResult result = Sentinel();
  Status status = ParseCalibrationJson(text, kSource, &result);
  EXPECT_EQ(result.tip_radius, 99.0) << "result changed on error";
  EXPECT_EQ(result.summary.message, "sentinel") << "result changed on error";
  return status;
}

// The example's JSON changed by `mutate`, parsed.
Status ParseMutated(const std::function<void(json&)>& mutate) {
  json doc =
      json::parse(CalibrationToJson(Example(core::ModelType::kLinear, 3)));
  mutate(doc);
  return ParseText(doc.dump(2));
}

struct BadCase {
  const char* name;
  std::function<void(json&)> mutate;
  const char* message;  // A part of the expected message.
};

void PrintTo(const BadCase& c, std::ostream* os) { *os << c.name; }

class RejectTest : public ::testing::TestWithParam<BadCase> {};

TEST_P(RejectTest, NamesTheFileAndTheKey) {
  const Status status = ParseMutated(GetParam().mutate);
  ASSERT_FALSE(status.ok());
  EXPECT_EQ(status.code(), StatusCode::kParseError);
  EXPECT_EQ(status.message().rfind(std::string(kSource) + ": ", 0), 0u)
      << status.message();
  EXPECT_NE(status.message().find(GetParam().message), std::string::npos)
      << status.message();
}

INSTANTIATE_TEST_SUITE_P(
    Cases, RejectTest,
    ::testing::Values(
        BadCase{"top_level_array",
                [](json& d) {
                  d = json::array({1, 2});
                },
                "expected a JSON object (a probecal calibration), got an "
                "array of 2 elements"},
        BadCase{"missing_format", [](json& d) { d.erase("format"); },
                "missing key 'format': not a probecal calibration file"},
        BadCase{"other_format", [](json& d) { d["format"] = "probecal-truth"; },
                "key 'format': expected 'probecal-calibration', got "
                "'probecal-truth' (a simulation truth file"},
        BadCase{"version_2", [](json& d) { d["version"] = 2; },
                "key 'version': version 2 is not supported"},
        BadCase{"missing_key", [](json& d) { d.erase("tip_radius"); },
                "missing key 'tip_radius'"},
        BadCase{"misspelt_key",
                [](json& d) {
                  d["tip_radus"] = d["tip_radius"];
                  d.erase("tip_radius");
                },
                "missing key 'tip_radius' (found unknown key 'tip_radus')"},
        BadCase{"missing_nested_key",
                [](json& d) { d["std_dev"].erase("matrix"); },
                "missing key 'std_dev.matrix'"},
        BadCase{"unknown_key", [](json& d) { d["comment"] = "hello"; },
                "unknown key 'comment'; expected only format, version"},
        BadCase{"unknown_nested_key",
                [](json& d) { d["solver"]["threads"] = 4; },
                "unknown key 'solver.threads'"},
        BadCase{"matrix_two_rows", [](json& d) { d["matrix"].erase(2); },
                "key 'matrix': expected 3 rows of 3 numbers, got an array of "
                "2 elements"},
        BadCase{"matrix_row_of_four",
                [](json& d) { d["matrix"][1].push_back(0.0); },
                "key 'matrix[1]': expected an array of 3 numbers, got an "
                "array of 4 elements"},
        BadCase{"matrix_not_array", [](json& d) { d["matrix"] = 1.0; },
                "key 'matrix': expected 3 rows of 3 numbers, got the number "
                "1.0"},
        BadCase{"centre_of_two", [](json& d) { d["sphere_center"].erase(0); },
                "key 'sphere_center': expected an array of 3 numbers"},
        BadCase{"axes_missing_y", [](json& d) { d["axes"].erase("y"); },
                "missing key 'axes.y'"},
        BadCase{"null_matrix_entry",
                [](json& d) { d["matrix"][2][0] = nullptr; },
                "key 'matrix[2][0]': expected a finite number, got null"},
        BadCase{"null_tip_radius", [](json& d) { d["tip_radius"] = nullptr; },
                "key 'tip_radius': expected a finite number, got null"},
        BadCase{"null_offset", [](json& d) { d["offsets"][2][1] = nullptr; },
                "key 'offsets[2][1]': expected a finite number, got null"},
        BadCase{"string_number", [](json& d) { d["sphere_radius"] = "25"; },
                "key 'sphere_radius': expected a finite number, got the "
                "string '25'"},
        BadCase{"unknown_model", [](json& d) { d["model"] = "quadratic"; },
                "key 'model': unknown model 'quadratic'; expected paper5, "
                "rigid or linear"},
        BadCase{"offset0_not_zero", [](json& d) { d["offsets"][0][2] = 1e-9; },
                "key 'offsets[0]': the reference orientation's offset must "
                "be [0, 0, 0]"},
        BadCase{"no_offsets", [](json& d) { d["offsets"] = json::array(); },
                "key 'offsets': expected at least the reference"},
        BadCase{"tip_radius_zero", [](json& d) { d["tip_radius"] = 0.0; },
                "key 'tip_radius': must be positive (mm), got 0.0"},
        BadCase{"tip_radius_negative", [](json& d) { d["tip_radius"] = -2.5; },
                "key 'tip_radius': must be positive (mm), got -2.5"},
        BadCase{"sphere_radius_negative",
                [](json& d) { d["sphere_radius"] = -25; },
                "key 'sphere_radius': must be positive"},
        BadCase{"matrix_not_the_parameters",
                [](json& d) { d["matrix"][0][0] = 1.02; },
                "key 'matrix': does not match the linear model's parameters"},
        BadCase{"parameter_count",
                [](json& d) { d["model_parameters"].erase(8); },
                "key 'model_parameters': the linear model has 9 parameters, "
                "got an array of 8 elements"},
        BadCase{"axes_not_the_matrix", [](json& d) { d["axes"]["z"][2] = 0.5; },
                "key 'axes': are not the unit columns of the matrix"},
        BadCase{"offsets_sd_count",
                [](json& d) { d["std_dev"]["offsets"].erase(1); },
                "key 'std_dev.offsets': expected one per orientation (3), "
                "got 2"},
        BadCase{"fractional_count",
                [](json& d) { d["residuals"]["count"] = 1.5; },
                "key 'residuals.count': expected an integer, got the number "
                "1.5"},
        BadCase{"negative_count", [](json& d) { d["residuals"]["count"] = -1; },
                "key 'residuals.count': integer -1 is out of range"},
        BadCase{"outlier_beyond_count",
                [](json& d) { d["outliers"][1] = 1234; },
                "key 'outliers[1]': point index 1234 is not below "
                "residuals.count 1234"},
        BadCase{"unknown_termination",
                [](json& d) { d["solver"]["termination"] = "DONE"; },
                "key 'solver.termination': unknown termination 'DONE'; "
                "expected CONVERGENCE, NO_CONVERGENCE, FAILURE"},
        BadCase{"unknown_start",
                [](json& d) { d["solver"]["start"] = "random"; },
                "key 'solver.start': unknown start 'random'"},
        BadCase{"determined_as_string",
                [](json& d) { d["determined"] = "yes"; },
                "key 'determined': expected true or false, got the string "
                "'yes'"},
        BadCase{"reasons_disagree",
                [](json& d) {
                  d["undetermined_reasons"][1]["quantity"] = "offsets[1][0]";
                },
                "key 'undetermined_reasons[1].quantity': 'offsets[1][0]' "
                "differs from undetermined[1] 'tip_radius'"},
        BadCase{"stage_missing_cost",
                [](json& d) { d["solver"]["stages"][0].erase("cost"); },
                "missing key 'solver.stages[0].cost'"},
        BadCase{"rank_above_unknowns",
                [](json& d) { d["identifiability"]["rank"] = 14; },
                "key 'identifiability.rank': rank 14 exceeds the 13 "
                "unknowns"}),
    [](const ::testing::TestParamInfo<BadCase>& info) {
      return std::string(info.param.name);
    });

TEST(CalibrationJsonTest, NotJsonGivesLineAndColumn) {
  const Status status = ParseText("{\n  \"format\": probecal\n}\n");
  ASSERT_FALSE(status.ok());
  EXPECT_EQ(status.code(), StatusCode::kParseError);
  EXPECT_EQ(status.message().rfind("cal.json:2:13: not valid JSON: ", 0), 0u)
      << status.message();
}

TEST(CalibrationJsonTest, EmptyTextIsNotJson) {
  const Status status = ParseText("");
  ASSERT_FALSE(status.ok());
  EXPECT_NE(status.message().find("cal.json:1:1: not valid JSON: "),
            std::string::npos)
      << status.message();
}

TEST(CalibrationJsonTest, TrailingContentIsNotJson) {
  const std::string text =
      CalibrationToJson(Example(core::ModelType::kLinear, 1));
  const Status status = ParseText(text + "{}");
  ASSERT_FALSE(status.ok());
  EXPECT_NE(status.message().find("not valid JSON"), std::string::npos)
      << status.message();
}

TEST(CalibrationJsonTest, NumberOverflowIsNotJson) {
  std::string text = CalibrationToJson(Example(core::ModelType::kLinear, 1));
  const std::string key = "\"tip_radius\": ";
  const std::size_t at = text.find(key);
  ASSERT_NE(at, std::string::npos);
  const std::size_t end = text.find(',', at);
  text.replace(at + key.size(), end - at - key.size(), "1e400");
  const Status status = ParseText(text);
  ASSERT_FALSE(status.ok());
  EXPECT_NE(status.message().find("number overflow parsing '1e400'"),
            std::string::npos)
      << status.message();
}

TEST(CalibrationJsonTest, KeyGivenTwiceIsRejected) {
  const Status top = ParseText(
      R"({"format": "probecal-calibration", "format": "probecal-calibration"})");
  ASSERT_FALSE(top.ok());
  EXPECT_NE(top.message().find("cal.json: key 'format' appears twice"),
            std::string::npos)
      << top.message();
  std::string text = CalibrationToJson(Example(core::ModelType::kLinear, 1));
  const std::string key = "\"max_abs\":";
  text.insert(text.find(key), "\"rms\": 1.0, ");
  const Status nested = ParseText(text);
  ASSERT_FALSE(nested.ok());
  EXPECT_NE(nested.message().find("key 'residuals.rms' appears twice"),
            std::string::npos)
      << nested.message();
}

TEST(CalibrationJsonTest, MissingFileNamesThePath) {
  CalibrationResult result;
  const Status status =
      ReadCalibrationJson("/nonexistent/dir/cal.json", &result);
  ASSERT_FALSE(status.ok());
  EXPECT_EQ(status.code(), StatusCode::kIoError);
  EXPECT_NE(status.message().find("/nonexistent/dir/cal.json"),
            std::string::npos)
      << status.message();
}

TEST(CalibrationJsonTest, NullOutputIsAnError) {
  EXPECT_EQ(ParseCalibrationJson("{}", kSource, nullptr).code(),
            StatusCode::kInvalidArgument);
}

// --- The core's struct -----------------------------------------------------

TEST(ToProbeCalibrationTest, CopiesMatrixRadiusAndOffsets) {
  const CalibrationResult r = Example(core::ModelType::kRigid, 3);
  auto calibration = std::make_unique<FullProbeCalibration>();
  ASSERT_TRUE(ToProbeCalibration(r, calibration.get()).ok());
  EXPECT_TRUE(Same(Eigen::Matrix3d(calibration->machine_from_probe),
                   r.machine_from_probe));
  EXPECT_TRUE(Same(calibration->tip_radius, r.tip_radius));
  EXPECT_EQ(calibration->num_orientations, 3);
  for (int k = 0; k < 3; ++k) {
    EXPECT_TRUE(
        Same(Eigen::Vector3d(calibration->offset_in_machine[k]), r.offsets[k]));
  }
  // The tip centre through the core, as probecal apply computes it.
  Eigen::Vector3d tip;
  const Eigen::Vector3d s(1, 2, 3), p(0.1, -0.2, 0.05);
  ASSERT_EQ(calibration->TipCenter(s, p, 2, &tip), core::CoreStatus::kOk);
  const Eigen::Vector3d expected = s + r.machine_from_probe * p + r.offsets[2];
  EXPECT_LT((tip - expected).norm(), 1e-12);
  EXPECT_EQ(calibration->TipCenter(s, p, 3, &tip),
            core::CoreStatus::kBadOrientation);
}

TEST(ToProbeCalibrationTest, RejectsUnusableCalibrations) {
  auto calibration = std::make_unique<FullProbeCalibration>();
  CalibrationResult r = Example(core::ModelType::kLinear, 2);
  r.offsets[0].x() = 1e-3;
  EXPECT_FALSE(ToProbeCalibration(r, calibration.get()).ok());
  r = Example(core::ModelType::kLinear, 2);
  r.tip_radius = 0.0;
  EXPECT_FALSE(ToProbeCalibration(r, calibration.get()).ok());
  r = Example(core::ModelType::kLinear, 2);
  r.offsets.clear();
  EXPECT_FALSE(ToProbeCalibration(r, calibration.get()).ok());
  r = Example(core::ModelType::kLinear, 2);
  r.offsets.resize(kMaxCalibrationOrientations + 1, Eigen::Vector3d::Zero());
  const Status status = ToProbeCalibration(r, calibration.get());
  EXPECT_FALSE(status.ok());
  EXPECT_NE(status.message().find("1025 head orientations"), std::string::npos)
      << status.message();
}

// --- The C header ----------------------------------------------------------

CalibrationResult Simple() {
  CalibrationResult r;
  r.model = core::ModelType::kLinear;
  r.model_parameters = {0, -1, 0, 1, 0, 0, 0, 0, 1};
  r.machine_from_probe << 0, -1, 0, 1, 0, 0, 0, 0, 1;
  r.tip_radius = 2.5;
  r.sphere_radius = 12.5;
  r.offsets = {Eigen::Vector3d::Zero(), Eigen::Vector3d(0.1, -0.25, 2)};
  r.residuals.count = 4;
  r.residuals.rms = 1e-4;
  r.determined = true;
  r.summary.solver = "ceres";
  r.summary.termination = TerminationType::kConvergence;
  return r;
}

TEST(CHeaderTest, ExactText) {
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
            " * probecal_tip_centre() and probecal_surface_point(); link\n"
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
TEST(CHeaderTest, NumbersReadBackBitForBit) {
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
    EXPECT_TRUE(Same(values[i], r.machine_from_probe(i / 3, i % 3))) << i;
  }
  EXPECT_TRUE(Same(values[9], r.tip_radius));
  EXPECT_EQ(values[10], 3.0);
  for (int k = 0; k < 3; ++k) {
    for (int j = 0; j < 3; ++j) {
      EXPECT_TRUE(Same(values[11 + 3 * k + j], r.offsets[k](j)));
    }
  }
}

TEST(CHeaderTest, AtMostTheCApisOrientations) {
  CalibrationResult r = Simple();
  r.offsets.resize(PROBECAL_C_MAX_ORIENTATIONS, Eigen::Vector3d(1, 2, 3));
  r.offsets[0].setZero();
  std::string text;
  EXPECT_TRUE(CalibrationToCHeader(r, "cal.json", "probe_cal.h", &text).ok());
  r.offsets.emplace_back(4, 5, 6);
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

TEST(CHeaderTest, UndeterminedAndUnsafeNamesInTheComment) {
  CalibrationResult r = Simple();
  r.determined = false;
  r.undetermined = {{"tip_radius", ""}, {"matrix*/[0][1]", ""}};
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

TEST(CHeaderTest, SameCalibrationSameBytes) {
  std::string a, b;
  ASSERT_TRUE(
      CalibrationToCHeader(Example(core::ModelType::kRigid, 2), "a", "x.h", &a)
          .ok());
  ASSERT_TRUE(
      CalibrationToCHeader(Example(core::ModelType::kRigid, 2), "a", "x.h", &b)
          .ok());
  EXPECT_EQ(a, b);
}

TEST(CHeaderTest, WriteIsWholeOrNothing) {
  CalibrationResult r = Simple();
  r.tip_radius = -1.0;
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
