// The calibration JSON (io/calibration_json.h): the reader against its
// writer, and what the reader rejects.
#include "probecal/io/calibration_json.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <nlohmann/json.hpp>
#include <ostream>
#include <string>

#include "probecal/core/probe_model.h"
#include "probecal/io/csv.h"
#include "support/calibration_example.h"
#include "support/temp_file.h"

namespace probecal {
namespace {

using nlohmann::json;
using test::Example;
using test::Same;
using test::TempFile;

constexpr char kSource[] = "cal.json";

void ExpectSameCalibration(const CalibrationResult& a,
                           const CalibrationResult& b) {
  EXPECT_EQ(a.parameters.model, b.parameters.model);
  EXPECT_TRUE(Same(a.parameters.sphere_radius, b.parameters.sphere_radius));
  EXPECT_TRUE(
      Same(a.parameters.frame().tip_radius, b.parameters.frame().tip_radius));
  EXPECT_TRUE(Same(a.parameters.sphere_center, b.parameters.sphere_center));
  EXPECT_TRUE(Same(a.parameters.frame().machine_from_probe,
                   b.parameters.frame().machine_from_probe));
  EXPECT_TRUE(
      Same(a.parameters.frame().unit_axes, b.parameters.frame().unit_axes));
  ASSERT_EQ(a.parameters.offsets.size(), b.parameters.offsets.size());
  for (std::size_t k = 0; k < a.parameters.offsets.size(); ++k) {
    EXPECT_TRUE(Same(a.parameters.offsets[k], b.parameters.offsets[k])) << k;
  }
  ASSERT_EQ(a.parameters.frame().model_parameters.size(),
            b.parameters.frame().model_parameters.size());
  for (std::size_t i = 0; i < a.parameters.frame().model_parameters.size();
       ++i) {
    EXPECT_TRUE(Same(a.parameters.frame().model_parameters[i],
                     b.parameters.frame().model_parameters[i]))
        << i;
  }
  EXPECT_EQ(a.residuals.count, b.residuals.count);
  EXPECT_TRUE(Same(a.residuals.rms, b.residuals.rms));
  EXPECT_TRUE(Same(a.residuals.max_abs, b.residuals.max_abs));
  EXPECT_TRUE(Same(a.residuals.form, b.residuals.form));
  EXPECT_TRUE(Same(a.uncertainty.frame().tip_radius_sd,
                   b.uncertainty.frame().tip_radius_sd));
  EXPECT_TRUE(
      Same(a.uncertainty.sphere_center_sd, b.uncertainty.sphere_center_sd));
  EXPECT_TRUE(
      Same(a.uncertainty.frame().matrix_sd, b.uncertainty.frame().matrix_sd));
  EXPECT_TRUE(Same(a.uncertainty.frame().unit_axes_sd,
                   b.uncertainty.frame().unit_axes_sd));
  ASSERT_EQ(a.uncertainty.offsets_sd.size(), b.uncertainty.offsets_sd.size());
  for (std::size_t k = 0; k < a.uncertainty.offsets_sd.size(); ++k) {
    EXPECT_TRUE(Same(a.uncertainty.offsets_sd[k], b.uncertainty.offsets_sd[k]))
        << k;
  }
  EXPECT_TRUE(Same(a.residuals.sigma, b.residuals.sigma));
  EXPECT_TRUE(Same(a.max_deflection, b.max_deflection));
  EXPECT_EQ(a.uncertainty.num_unknowns, b.uncertainty.num_unknowns);
  EXPECT_EQ(a.uncertainty.rank, b.uncertainty.rank);
  EXPECT_TRUE(
      Same(a.uncertainty.condition_number, b.uncertainty.condition_number));
  EXPECT_EQ(a.uncertainty.determined, b.uncertainty.determined);
  ASSERT_EQ(a.uncertainty.undetermined.size(),
            b.uncertainty.undetermined.size());
  for (std::size_t i = 0; i < a.uncertainty.undetermined.size(); ++i) {
    EXPECT_EQ(a.uncertainty.undetermined[i].quantity,
              b.uncertainty.undetermined[i].quantity);
    EXPECT_EQ(a.uncertainty.undetermined[i].reason,
              b.uncertainty.undetermined[i].reason);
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
  written.uncertainty.frame().tip_radius_sd =
      std::numeric_limits<double>::infinity();
  written.uncertainty.condition_number =
      std::numeric_limits<double>::quiet_NaN();
  written.uncertainty.frame().matrix_sd(1, 2) =
      std::numeric_limits<double>::infinity();
  const std::string text = CalibrationToJson(written);
  CalibrationResult read;
  const Status status = ParseCalibrationJson(text, kSource, &read);
  ASSERT_TRUE(status.ok()) << status.message();
  EXPECT_TRUE(std::isnan(read.uncertainty.frame().tip_radius_sd));
  EXPECT_TRUE(std::isnan(read.uncertainty.condition_number));
  EXPECT_TRUE(std::isnan(read.uncertainty.frame().matrix_sd(1, 2)));
  EXPECT_EQ(CalibrationToJson(read), text);
}

// --- Rejections ------------------------------------------------------------

// A sentinel the reader must leave untouched when it fails.
CalibrationResult Sentinel() {
  CalibrationResult r;
  r.parameters.frame().tip_radius = 99.0;
  r.summary.message = "sentinel";
  return r;
}

Status ParseText(const std::string& text) {
  CalibrationResult result = Sentinel();
  Status status = ParseCalibrationJson(text, kSource, &result);
  EXPECT_EQ(result.parameters.frame().tip_radius, 99.0)
      << "result changed on error";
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
        BadCase{"unknown_solver",
                [](json& d) { d["solver"]["name"] = "cramer-rao"; },
                "key 'solver.name': unknown solver 'cramer-rao'; expected "
                "ceres, simplex-ga"},
        BadCase{"unknown_progressive",
                [](json& d) { d["solver"]["progressive"] = "all"; },
                "key 'solver.progressive': unknown progressive order 'all'; "
                "expected none, paper, spread"},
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

}  // namespace
}  // namespace probecal
