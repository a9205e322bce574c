// The calibration JSON (io/calibration_json.h): the reader against its
// writer, and what the reader rejects.
#include "probecal/io/calibration_json.h"

#include <gtest/gtest.h>

#include <stdlib.h>  // setenv, unsetenv

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <functional>
#include <limits>
#include <nlohmann/json.hpp>
#include <ostream>
#include <string>
#include <vector>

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
  EXPECT_EQ(s.loss, t.loss);
  EXPECT_TRUE(Same(s.loss_scale, t.loss_scale));
  EXPECT_EQ(s.loss_scale_from_data, t.loss_scale_from_data);
  EXPECT_EQ(s.excluded_points, t.excluded_points);
  EXPECT_EQ(s.noise_weighted, t.noise_weighted);
  EXPECT_EQ(s.noise.scale, t.noise.scale);
  EXPECT_EQ(s.noise.probe, t.noise.probe);
  EXPECT_TRUE(Same(a.residuals.rms_inliers, b.residuals.rms_inliers));
  EXPECT_TRUE(Same(a.probe_noise_bias_sd, b.probe_noise_bias_sd));
  const ModelAdequacy& p = a.adequacy;
  const ModelAdequacy& q = b.adequacy;
  EXPECT_EQ(p.adequate, q.adequate);
  EXPECT_TRUE(Same(p.p_threshold, q.p_threshold));
  auto same_checks = [](const std::vector<AdequacyCheck>& x,
                        const std::vector<AdequacyCheck>& y) {
    ASSERT_EQ(x.size(), y.size());
    for (std::size_t i = 0; i < x.size(); ++i) {
      EXPECT_EQ(x[i].check, y[i].check) << i;
      EXPECT_EQ(x[i].detail, y[i].detail) << i;
      EXPECT_TRUE(Same(x[i].statistic, y[i].statistic)) << i;
      EXPECT_TRUE(Same(x[i].p_value, y[i].p_value)) << i;
      EXPECT_EQ(x[i].failed, y[i].failed) << i;
    }
  };
  same_checks(p.checks, q.checks);
  same_checks(p.inadequacies, q.inadequacies);
  auto same_parts = [](const std::vector<ResidualBreakdown>& x,
                       const std::vector<ResidualBreakdown>& y, bool depth) {
    ASSERT_EQ(x.size(), y.size());
    for (std::size_t i = 0; i < x.size(); ++i) {
      EXPECT_EQ(x[i].id, y[i].id) << i;
      EXPECT_EQ(x[i].count, y[i].count) << i;
      EXPECT_TRUE(Same(x[i].mean, y[i].mean)) << i;
      EXPECT_TRUE(Same(x[i].rms, y[i].rms)) << i;
      EXPECT_TRUE(Same(x[i].se, y[i].se)) << i;
      // Only the depth bands carry their |p| range into the file.
      if (depth) {
        EXPECT_TRUE(Same(x[i].depth_min, y[i].depth_min)) << i;
        EXPECT_TRUE(Same(x[i].depth_max, y[i].depth_max)) << i;
      }
    }
  };
  same_parts(p.by_orientation, q.by_orientation, false);
  same_parts(p.by_depth, q.by_depth, true);
  same_parts(p.by_group, q.by_group, false);
}

// An example with every model-adequacy field filled.
CalibrationResult AdequacyExample() {
  CalibrationResult r = Example(core::ModelType::kLinear, 2);
  test::AddAdequacyExample(&r);
  return r;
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

TEST(CalibrationJsonTest, ModelAdequacyRoundTripsBitForBit) {
  const CalibrationResult written = AdequacyExample();
  const std::string text = CalibrationToJson(written);
  CalibrationResult read;
  const Status status = ParseCalibrationJson(text, kSource, &read);
  ASSERT_TRUE(status.ok()) << status.message();
  ExpectSameCalibration(written, read);
  EXPECT_EQ(CalibrationToJson(read), text);
  const json doc = json::parse(text);
  EXPECT_EQ(doc["adequate"], false);
  EXPECT_EQ(doc["inadequacies"][0]["check"], "depth_means");
  EXPECT_FALSE(doc["inadequacies"][0].contains("failed"));
  EXPECT_EQ(doc["residuals"]["by_orientation"][1]["orientation"], 1);
  EXPECT_EQ(doc["residuals"]["by_group"][1]["group"], 7);
  EXPECT_EQ(doc["residuals"]["by_depth"][2]["depth_max"], 0.5);
  EXPECT_EQ(doc["solver"]["loss"], "huber");
  EXPECT_EQ(doc["solver"]["probe_noise"], 0.0);
}

TEST(CalibrationJsonTest, NoiseNotGivenIsNull) {
  CalibrationResult written = AdequacyExample();
  written.summary.noise = NoiseOptions();
  const std::string text = CalibrationToJson(written);
  const json doc = json::parse(text);
  EXPECT_TRUE(doc["solver"]["scale_noise"].is_null());
  EXPECT_TRUE(doc["solver"]["probe_noise"].is_null());
  CalibrationResult read;
  ASSERT_TRUE(ParseCalibrationJson(text, kSource, &read).ok());
  EXPECT_FALSE(read.summary.noise.given());
}

TEST(CalibrationJsonTest, OutlierLinesFromThePointLines) {
  const CalibrationResult written = AdequacyExample();  // outliers 3, 1233
  DatasetLines point_lines;
  for (std::size_t i = 0; i < written.residuals.count; ++i) {
    point_lines.Append(2 * i + 5);
  }
  const std::string text = CalibrationToJson(written, point_lines);
  EXPECT_EQ(json::parse(text)["outlier_lines"], json::array({11, 2471}));
  CalibrationResult read;
  std::vector<std::size_t> lines;
  const Status status = ParseCalibrationJson(text, kSource, &read, &lines);
  ASSERT_TRUE(status.ok()) << status.message();
  EXPECT_EQ(lines, (std::vector<std::size_t>{11, 2471}));
  // Without point lines, or too few for the outliers, the key is left out.
  EXPECT_FALSE(json::parse(CalibrationToJson(written)).contains("outlier_lines"));
  DatasetLines too_few;
  for (std::size_t i = 0; i < 1000; ++i) too_few.Append(2 * i + 5);
  EXPECT_FALSE(json::parse(CalibrationToJson(written, too_few))
                   .contains("outlier_lines"));
  ASSERT_TRUE(
      ParseCalibrationJson(CalibrationToJson(written), kSource, &read, &lines)
          .ok());
  EXPECT_TRUE(lines.empty());
}

// The version 1 form of a version 2 document: without the per-orientation
// list, the orientation model and the undetermined quantities' orientation.
json VersionOne(json doc) {
  doc["version"] = 1;
  doc.erase("format_version");
  doc.erase("orientation_model");
  doc.erase("orientations");
  for (json& reason : doc["undetermined_reasons"]) reason.erase("orientation");
  return doc;
}

// A file written before the model-adequacy keys existed (version 1) still
// reads, with a result's defaults for them.
TEST(CalibrationJsonTest, FileWithoutModelAdequacyKeysReads) {
  json doc = VersionOne(json::parse(CalibrationToJson(AdequacyExample())));
  for (const char* key : {"adequate", "inadequacies", "adequacy",
                          "probe_noise_bias_sd", "outlier_lines"}) {
    doc.erase(key);
  }
  for (const char* key :
       {"rms_inliers", "by_orientation", "by_depth", "by_group"}) {
    doc["residuals"].erase(key);
  }
  for (const char* key :
       {"loss", "loss_scale", "loss_scale_from_data", "excluded_points",
        "noise_weighted", "scale_noise", "probe_noise"}) {
    doc["solver"].erase(key);
  }
  CalibrationResult read;
  const Status status = ParseCalibrationJson(doc.dump(2), kSource, &read);
  ASSERT_TRUE(status.ok()) << status.message();
  EXPECT_TRUE(read.adequacy.adequate);
  EXPECT_TRUE(read.adequacy.checks.empty());
  EXPECT_TRUE(read.adequacy.by_depth.empty());
  EXPECT_EQ(read.summary.loss, LossType::kNone);
  EXPECT_FALSE(read.summary.noise.given());
  EXPECT_EQ(read.probe_noise_bias_sd, 0.0);
  EXPECT_EQ(read.parameters.frame().tip_radius,
            AdequacyExample().parameters.frame().tip_radius);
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
        BadCase{"version_3", [](json& d) { d["version"] = 3; },
                "key 'version': version 3 is not supported"},
        BadCase{"format_version_disagrees",
                [](json& d) { d["format_version"] = 1; },
                "key 'format_version': format_version 1 does not match "
                "version 2"},
        BadCase{"missing_format_version",
                [](json& d) { d.erase("format_version"); },
                "missing key 'format_version'"},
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
        BadCase{"unknown_model", [](json& d) { d["model"] = "cubic"; },
                "key 'model': unknown model 'cubic'; expected paper5, "
                "rigid, linear or quadratic"},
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

// The model-adequacy example's JSON (with outlier lines) changed by
// `mutate`, parsed.
Status ParseMutatedAdequacy(const std::function<void(json&)>& mutate) {
  DatasetLines point_lines;
  for (std::size_t i = 0; i < AdequacyExample().residuals.count; ++i) {
    point_lines.Append(i + 7);
  }
  json doc = json::parse(CalibrationToJson(AdequacyExample(), point_lines));
  mutate(doc);
  return ParseText(doc.dump(2));
}

class RejectAdequacyTest : public ::testing::TestWithParam<BadCase> {};

TEST_P(RejectAdequacyTest, NamesTheFileAndTheKey) {
  const Status status = ParseMutatedAdequacy(GetParam().mutate);
  ASSERT_FALSE(status.ok());
  EXPECT_EQ(status.code(), StatusCode::kParseError);
  EXPECT_EQ(status.message().rfind(std::string(kSource) + ": ", 0), 0u)
      << status.message();
  EXPECT_NE(status.message().find(GetParam().message), std::string::npos)
      << status.message();
}

INSTANTIATE_TEST_SUITE_P(
    Cases, RejectAdequacyTest,
    ::testing::Values(
        BadCase{"adequate_with_inadequacies",
                [](json& d) { d["adequate"] = true; },
                "key 'inadequacies': \"adequate\" is true but 1 "
                "inadequacies are listed"},
        BadCase{"inadequacy_without_detail",
                [](json& d) { d["inadequacies"][0].erase("detail"); },
                "missing key 'inadequacies[0].detail'"},
        BadCase{"check_failed_as_string",
                [](json& d) { d["adequacy"]["checks"][1]["failed"] = "no"; },
                "key 'adequacy.checks[1].failed': expected true or false"},
        BadCase{"depth_band_without_range",
                [](json& d) { d["residuals"]["by_depth"][1].erase("depth_min"); },
                "missing key 'residuals.by_depth[1].depth_min'"},
        BadCase{"orientation_negative",
                [](json& d) {
                  d["residuals"]["by_orientation"][0]["orientation"] = -1;
                },
                "key 'residuals.by_orientation[0].orientation': integer -1 "
                "is out of range"},
        BadCase{"unknown_breakdown_key",
                [](json& d) { d["residuals"]["by_group"][0]["median"] = 0; },
                "unknown key 'residuals.by_group[0].median'"},
        BadCase{"outlier_lines_count",
                [](json& d) { d["outlier_lines"].erase(0); },
                "key 'outlier_lines': expected one per outlier (2), got an "
                "array of 1 element"},
        BadCase{"outlier_line_zero",
                [](json& d) { d["outlier_lines"][1] = 0; },
                "key 'outlier_lines[1]': integer 0 is out of range"},
        BadCase{"unknown_loss",
                [](json& d) { d["solver"]["loss"] = "tukey"; },
                "key 'solver.loss': unknown loss 'tukey'; expected none, "
                "huber or cauchy"},
        BadCase{"negative_noise",
                [](json& d) { d["solver"]["scale_noise"] = -1e-4; },
                "key 'solver.scale_noise': must be non-negative (mm) or "
                "null"},
        BadCase{"excluded_as_bool",
                [](json& d) { d["solver"]["excluded_points"] = true; },
                "key 'solver.excluded_points': expected an integer"}),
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

TEST(CalibrationJsonTest, UtcDateText) {
  EXPECT_EQ(UtcDateText(0), "1970-01-01T00:00:00Z");
  EXPECT_EQ(UtcDateText(951782400), "2000-02-29T00:00:00Z");  // a leap day
  EXPECT_EQ(UtcDateText(951868799), "2000-02-29T23:59:59Z");
  EXPECT_EQ(UtcDateText(1781654400), "2026-06-17T00:00:00Z");
  EXPECT_EQ(UtcDateText(kMaxDateSeconds), "9999-12-31T23:59:59Z");
}

// SOURCE_DATE_EPOCH set for the test's scope, and restored.
class ScopedDateEpoch {
 public:
  explicit ScopedDateEpoch(const char* value) {
    const char* old = std::getenv("SOURCE_DATE_EPOCH");
    if (old != nullptr) old_ = old;
    had_ = old != nullptr;
    if (value != nullptr) {
      ::setenv("SOURCE_DATE_EPOCH", value, 1);
    } else {
      ::unsetenv("SOURCE_DATE_EPOCH");
    }
  }
  ~ScopedDateEpoch() {
    if (had_) {
      ::setenv("SOURCE_DATE_EPOCH", old_.c_str(), 1);
    } else {
      ::unsetenv("SOURCE_DATE_EPOCH");
    }
  }
  ScopedDateEpoch(const ScopedDateEpoch&) = delete;
  ScopedDateEpoch& operator=(const ScopedDateEpoch&) = delete;

 private:
  bool had_ = false;
  std::string old_;
};

TEST(CalibrationJsonTest, CalibrationDateHonoursSourceDateEpoch) {
  std::string date;
  {
    const ScopedDateEpoch epoch("951782400");
    ASSERT_TRUE(CalibrationDate(&date).ok());
    EXPECT_EQ(date, "2000-02-29T00:00:00Z");
  }
  for (const char* bad : {"", "-1", "1.5", "12x", " 12", "253402300800",
                          "99999999999999999999999"}) {
    const ScopedDateEpoch epoch(bad);
    date = "unchanged";
    const Status status = CalibrationDate(&date);
    ASSERT_FALSE(status.ok()) << bad;
    EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
    EXPECT_NE(status.message().find(std::string("SOURCE_DATE_EPOCH is '") +
                                    bad + "'; expected the seconds since"),
              std::string::npos)
        << status.message();
    EXPECT_EQ(date, "unchanged");
  }
  // Unset: the clock's date, after this code was written.
  const ScopedDateEpoch unset(nullptr);
  ASSERT_TRUE(CalibrationDate(&date).ok());
  EXPECT_GT(date, "2026-12-01T00:00:00Z");
  EXPECT_LT(date, "9999-12-31T23:59:59Z");
  EXPECT_EQ(date.size(), 20u);
}

TEST(CalibrationJsonTest, CalibratedAtRoundTrips) {
  const CalibrationResult written = Example(core::ModelType::kLinear, 2);
  const std::string text =
      CalibrationToJson(written, DatasetLines(), "2026-12-17T11:42:28Z");
  EXPECT_EQ(json::parse(text)["calibrated_at"], "2026-12-17T11:42:28Z");
  CalibrationResult read;
  std::string date = "unchanged";
  ASSERT_TRUE(ParseCalibrationJson(text, kSource, &read, nullptr, &date).ok());
  EXPECT_EQ(date, "2026-12-17T11:42:28Z");
  ExpectSameCalibration(written, read);
  // Without a date the key is left out, and a file without it has none.
  const std::string undated = CalibrationToJson(written);
  EXPECT_FALSE(json::parse(undated).contains("calibrated_at"));
  ASSERT_TRUE(
      ParseCalibrationJson(undated, kSource, &read, nullptr, &date).ok());
  EXPECT_EQ(date, "");
  // The rest of the text is the same with and without the date.
  json dated = json::parse(text);
  dated.erase("calibrated_at");
  EXPECT_EQ(dated.dump(2) + "\n", undated);
}

TEST(CalibrationJsonTest, BadCalibratedAtNamesTheKey) {
  const CalibrationResult written = Example(core::ModelType::kLinear, 2);
  for (const char* bad :
       {"2026-02-29T00:00:00Z", "2000-13-01T00:00:00Z", "2000-00-10T00:00:00Z",
        "2000-04-31T00:00:00Z", "2000-01-01T24:00:00Z", "2000-01-01T00:60:00Z",
        "2000-01-01T00:00:60Z", "1969-12-31T23:59:59Z", "2000-01-01 00:00:00Z",
        "2000-01-01T00:00:00", "2000-01-01T00:00:00+01:00",
        "+200-01-01T00:00:00Z", ""}) {
    json doc = json::parse(CalibrationToJson(written));
    doc["calibrated_at"] = bad;
    const Status status = ParseText(doc.dump(2));
    ASSERT_FALSE(status.ok()) << bad;
    EXPECT_NE(status.message().find(
                  std::string("cal.json: key 'calibrated_at': expected a UTC "
                              "date \"YYYY-MM-DDTHH:MM:SSZ\" from 1970 on, "
                              "got '") +
                  bad + "'"),
              std::string::npos)
        << status.message();
  }
  json doc = json::parse(CalibrationToJson(written));
  doc["calibrated_at"] = 20261217;
  const Status status = ParseText(doc.dump(2));
  ASSERT_FALSE(status.ok());
  EXPECT_NE(status.message().find("key 'calibrated_at': expected a string"),
            std::string::npos)
      << status.message();
  // A leap day of a leap year reads.
  CalibrationResult read;
  ASSERT_TRUE(ParseCalibrationJson(
                  CalibrationToJson(written, {}, "2024-02-29T23:59:59Z"),
                  kSource, &read)
                  .ok());
}

}  // namespace
}  // namespace probecal
