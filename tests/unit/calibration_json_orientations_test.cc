// Format version 2 of the calibration JSON (io/calibration_json.h and
// src/io/calibration_json_orientations.h): a frame per orientation, the
// quadratic terms and the model selection, written and read back, and what
// the reader rejects in them.
#include "io/calibration_json_orientations.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstddef>
#include <functional>
#include <limits>
#include <nlohmann/json.hpp>
#include <ostream>
#include <string>
#include <vector>

#include "probecal/core/probe_model.h"
#include "probecal/io/calibration_json.h"
#include "support/calibration_example.h"

namespace probecal {
namespace {

using nlohmann::json;
using test::Example;
using test::Same;

constexpr char kSource[] = "cal.json";

// A frame of `model` whose parameters are the linear example's, rotated a
// little by orientation k, with quadratic terms for the quadratic model.
ProbeFrame ExampleFrame(core::ModelType model, int k) {
  ProbeFrame frame;
  const Eigen::Matrix3d a =
      Example(core::ModelType::kLinear, 1).parameters.frame().machine_from_probe;
  const double angle = 0.05 * k;
  Eigen::Matrix3d rotation;
  rotation << std::cos(angle), -std::sin(angle), 0.0, std::sin(angle),
      std::cos(angle), 0.0, 0.0, 0.0, 1.0;
  frame.machine_from_probe = rotation * a;
  if (core::HasQuadratic(model)) {
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 6; ++c) {
        frame.quadratic(r, c) = 1e-2 * (r + 1) / (c + 3.0) - 1e-3 * k;
      }
    }
  }
  frame.model_parameters.resize(core::NumParameters(model));
  EXPECT_EQ(core::ParametersFromFrame<double>(model, frame.machine_from_probe,
                                              frame.quadratic,
                                              frame.model_parameters.data()),
            core::CoreStatus::kOk);
  EXPECT_EQ(core::UnitAxes<double>(frame.machine_from_probe, &frame.unit_axes),
            core::CoreStatus::kOk);
  frame.tip_radius = 1.0 / 3.0 + 0.25 * k;
  return frame;
}

// The example calibration with `orientations` (three orientations), of the
// linear or the quadratic model.
CalibrationResult PerOrientationExample(core::ModelType model,
                                        OrientationModel orientations) {
  CalibrationResult r = Example(core::ModelType::kLinear, 3);
  test::AddAdequacyExample(&r);
  r.adequacy.by_orientation.push_back(r.adequacy.by_orientation[1]);
  r.adequacy.by_orientation[2].id = 2;
  CalibrationParameters& p = r.parameters;
  p.model = model;
  p.orientation_model = orientations;
  const int num_frames = HasFramePerOrientation(orientations) ? 3 : 1;
  p.frames.clear();
  r.uncertainty.frames.clear();
  for (int k = 0; k < num_frames; ++k) {
    p.frames.push_back(ExampleFrame(model, k));
    if (!HasTipPerOrientation(orientations)) {
      p.frames[k].tip_radius = p.frames[0].tip_radius;
    }
    FrameUncertainty sd;
    sd.matrix_sd = Eigen::Matrix3d::Constant(1e-4 * (k + 1));
    sd.unit_axes_sd = Eigen::Matrix3d::Constant(2e-4 / (k + 1));
    if (core::HasQuadratic(model)) {
      sd.quadratic_sd = Eigen::Matrix<double, 3, 6>::Constant(3e-3 + k);
    }
    sd.tip_radius_sd = 1e-5 * (k + 1);
    r.uncertainty.frames.push_back(sd);
  }
  r.uncertainty.undetermined = {
      {"orientations[1].matrix[0][1]", "sd 2 um > 1 um", 1},
      {"offsets[2][0]", "sd 3 um > 1 um", -1},
      {"tip_radius", "shared", -1}};
  return r;
}

void ExpectSameFrames(const CalibrationResult& a, const CalibrationResult& b) {
  EXPECT_EQ(a.parameters.model, b.parameters.model);
  EXPECT_EQ(a.parameters.orientation_model, b.parameters.orientation_model);
  ASSERT_EQ(a.parameters.frames.size(), b.parameters.frames.size());
  ASSERT_EQ(a.uncertainty.frames.size(), b.uncertainty.frames.size());
  for (std::size_t k = 0; k < a.parameters.frames.size(); ++k) {
    const ProbeFrame& f = a.parameters.frames[k];
    const ProbeFrame& g = b.parameters.frames[k];
    EXPECT_TRUE(Same(f.machine_from_probe, g.machine_from_probe)) << k;
    EXPECT_TRUE(Same(f.unit_axes, g.unit_axes)) << k;
    EXPECT_TRUE(Same(f.quadratic, g.quadratic)) << k;
    EXPECT_TRUE(Same(f.tip_radius, g.tip_radius)) << k;
    EXPECT_EQ(f.model_parameters, g.model_parameters) << k;
    // The sds: through the text the round trip writes again (17 digits).
  }
  ASSERT_EQ(a.uncertainty.undetermined.size(),
            b.uncertainty.undetermined.size());
  for (std::size_t i = 0; i < a.uncertainty.undetermined.size(); ++i) {
    EXPECT_EQ(a.uncertainty.undetermined[i].orientation,
              b.uncertainty.undetermined[i].orientation);
  }
}

struct Case {
  core::ModelType model;
  OrientationModel orientations;
};

void PrintTo(const Case& c, std::ostream* os) {
  *os << core::ModelName(c.model) << "_"
      << OrientationModelName(c.orientations);
}

class RoundTripTest : public ::testing::TestWithParam<Case> {};

TEST_P(RoundTripTest, WriteThenReadIsBitForBit) {
  const CalibrationResult written =
      PerOrientationExample(GetParam().model, GetParam().orientations);
  const std::string text = CalibrationToJson(written);
  CalibrationResult read;
  const Status status = ParseCalibrationJson(text, kSource, &read);
  ASSERT_TRUE(status.ok()) << status.message();
  ExpectSameFrames(written, read);
  EXPECT_EQ(CalibrationToJson(read), text);

  const json doc = json::parse(text);
  EXPECT_EQ(doc["version"], 2);
  EXPECT_EQ(doc["orientation_model"],
            OrientationModelName(GetParam().orientations));
  ASSERT_EQ(doc["orientations"].size(), 3u);
  // The top-level keys describe orientation 0.
  const json& first = doc["orientations"][0];
  for (const char* key : {"matrix", "axes", "tip_radius", "model_parameters"}) {
    EXPECT_EQ(first[key], doc[key]) << key;
  }
  EXPECT_EQ(first["std_dev"]["matrix"], doc["std_dev"]["matrix"]);
  for (std::size_t k = 0; k < 3; ++k) {
    const json& entry = doc["orientations"][k];
    EXPECT_EQ(entry["index"], k);
    EXPECT_EQ(entry["offset"], doc["offsets"][k]);
    EXPECT_EQ(entry["std_dev"]["offset"], doc["std_dev"]["offsets"][k]);
    EXPECT_EQ(entry["residuals"]["count"],
              doc["residuals"]["by_orientation"][k]["count"]);
    // Each entry's frame: its own, or (offset) the shared one repeated.
    const ProbeFrame& frame = written.parameters.FrameOf(static_cast<int>(k));
    EXPECT_EQ(entry["matrix"][1][0], frame.machine_from_probe(1, 0));
    EXPECT_EQ(entry["tip_radius"], frame.tip_radius);
    EXPECT_EQ(entry.contains("quadratic"),
              core::HasQuadratic(GetParam().model));
    if (core::HasQuadratic(GetParam().model)) {
      EXPECT_EQ(entry["quadratic"][2][5], frame.quadratic(2, 5));
      EXPECT_EQ(entry["quadratic"].size(), 3u);
      EXPECT_EQ(entry["quadratic"][0].size(), 6u);
    }
  }
  EXPECT_EQ(doc.contains("quadratic"), core::HasQuadratic(GetParam().model));
  EXPECT_EQ(doc["std_dev"].contains("quadratic"),
            core::HasQuadratic(GetParam().model));
  // Orientation 1 depends on its own undetermined entry and the shared tip
  // radius, not on orientation 2's offset.
  EXPECT_EQ(doc["orientations"][0]["undetermined"],
            json::array({"tip_radius"}));
  EXPECT_EQ(doc["orientations"][1]["undetermined"],
            json::array({"orientations[1].matrix[0][1]", "tip_radius"}));
  EXPECT_EQ(doc["orientations"][2]["undetermined"],
            json::array({"offsets[2][0]", "tip_radius"}));
  EXPECT_EQ(doc["orientations"][1]["determined"], false);
}

INSTANTIATE_TEST_SUITE_P(
    Models, RoundTripTest,
    ::testing::Values(
        Case{core::ModelType::kLinear, OrientationModel::kOffset},
        Case{core::ModelType::kLinear, OrientationModel::kFrame},
        Case{core::ModelType::kLinear, OrientationModel::kTip},
        Case{core::ModelType::kQuadratic, OrientationModel::kOffset},
        Case{core::ModelType::kQuadratic, OrientationModel::kFrame},
        Case{core::ModelType::kQuadratic, OrientationModel::kTip}),
    [](const ::testing::TestParamInfo<Case>& info) {
      return std::string(core::ModelName(info.param.model)) + "_" +
             OrientationModelName(info.param.orientations);
    });

TEST(CalibrationJsonOrientationsTest, UndeterminedOfOrientation) {
  CalibrationUncertainty unc;
  unc.undetermined = {{"offsets[1][2]", "", -1},
                      {"offsets[12][0]", "", -1},
                      {"orientations[1].tip_radius", "", 1},
                      {"sphere_center[0]", "", -1}};
  auto names = [&](int k) {
    std::vector<std::string> out;
    for (const Undetermined& u : internal::UndeterminedOfOrientation(unc, k)) {
      out.push_back(u.quantity);
    }
    return out;
  };
  EXPECT_EQ(names(0), (std::vector<std::string>{"sphere_center[0]"}));
  EXPECT_EQ(names(1),
            (std::vector<std::string>{"offsets[1][2]",
                                      "orientations[1].tip_radius",
                                      "sphere_center[0]"}));
  EXPECT_EQ(names(12), (std::vector<std::string>{"offsets[12][0]",
                                                 "sphere_center[0]"}));
}

TEST(CalibrationJsonOrientationsTest, ModelSelectionRoundTrips) {
  CalibrationResult written = Example(core::ModelType::kLinear, 1);
  ModelSelection& s = written.model_selection;
  s.used = true;
  s.criterion = "BIC";
  ModelCandidate rigid;
  rigid.model = core::ModelType::kRigid;
  rigid.unknowns = 8;
  rigid.sigma = 3e-4;
  rigid.criterion = -1234.5;
  rigid.solved = true;
  ModelCandidate quadratic;
  quadratic.model = core::ModelType::kQuadratic;
  quadratic.orientations = OrientationModel::kFrame;
  quadratic.unknowns = 31;
  quadratic.sigma = std::numeric_limits<double>::quiet_NaN();
  quadratic.criterion = std::numeric_limits<double>::quiet_NaN();
  quadratic.message = "too few depths";
  s.candidates = {rigid, quadratic};
  s.chosen = 0;
  const std::string text = CalibrationToJson(written);
  const json doc = json::parse(text);
  EXPECT_EQ(doc["model_selection"]["candidates"][1]["orientation_model"],
            "frame");
  EXPECT_TRUE(doc["model_selection"]["candidates"][1]["sigma"].is_null());
  CalibrationResult read;
  const Status status = ParseCalibrationJson(text, kSource, &read);
  ASSERT_TRUE(status.ok()) << status.message();
  EXPECT_TRUE(read.model_selection.used);
  EXPECT_EQ(read.model_selection.criterion, "BIC");
  EXPECT_EQ(read.model_selection.chosen, 0);
  ASSERT_EQ(read.model_selection.candidates.size(), 2u);
  EXPECT_EQ(read.model_selection.candidates[1].model,
            core::ModelType::kQuadratic);
  EXPECT_EQ(read.model_selection.candidates[1].message, "too few depths");
  EXPECT_EQ(CalibrationToJson(read), text);
  // Without --model auto the key is left out.
  EXPECT_FALSE(json::parse(CalibrationToJson(Example(core::ModelType::kLinear,
                                                     1)))
                   .contains("model_selection"));
}

// A version 1 file (as probecal wrote before the per-orientation frames)
// reads as one shared frame.
TEST(CalibrationJsonOrientationsTest, VersionOneReadsAsOneSharedFrame) {
  const CalibrationResult written = Example(core::ModelType::kRigid, 3);
  json doc = json::parse(CalibrationToJson(written));
  doc["version"] = 1;
  doc.erase("format_version");
  doc.erase("orientation_model");
  doc.erase("orientations");
  for (json& reason : doc["undetermined_reasons"]) reason.erase("orientation");
  CalibrationResult read;
  const Status status = ParseCalibrationJson(doc.dump(), kSource, &read);
  ASSERT_TRUE(status.ok()) << status.message();
  EXPECT_EQ(read.parameters.orientation_model, OrientationModel::kOffset);
  EXPECT_EQ(read.parameters.frames.size(), 1u);
  EXPECT_TRUE(Same(read.parameters.frame().machine_from_probe,
                   written.parameters.frame().machine_from_probe));
  EXPECT_EQ(read.uncertainty.undetermined[0].orientation, -1);
  // Version 2's keys are not part of version 1.
  doc["orientation_model"] = "offset";
  const Status with_v2_key = ParseCalibrationJson(doc.dump(), kSource, &read);
  EXPECT_NE(with_v2_key.message().find("unknown key 'orientation_model'"),
            std::string::npos)
      << with_v2_key.message();
}

struct BadCase {
  const char* name;
  Case example;
  std::function<void(json&)> mutate;
  const char* message;  // A part of the expected message.
};

void PrintTo(const BadCase& c, std::ostream* os) { *os << c.name; }

class RejectTest : public ::testing::TestWithParam<BadCase> {};

TEST_P(RejectTest, NamesTheFileAndTheKey) {
  json doc = json::parse(CalibrationToJson(PerOrientationExample(
      GetParam().example.model, GetParam().example.orientations)));
  GetParam().mutate(doc);
  CalibrationResult result;
  result.summary.message = "sentinel";
  const Status status = ParseCalibrationJson(doc.dump(2), kSource, &result);
  ASSERT_FALSE(status.ok());
  EXPECT_EQ(status.code(), StatusCode::kParseError);
  EXPECT_EQ(result.summary.message, "sentinel") << "result changed on error";
  EXPECT_EQ(status.message().rfind(std::string(kSource) + ": ", 0), 0u)
      << status.message();
  EXPECT_NE(status.message().find(GetParam().message), std::string::npos)
      << status.message();
}

constexpr Case kLinearOffset{core::ModelType::kLinear,
                             OrientationModel::kOffset};
constexpr Case kLinearFrame{core::ModelType::kLinear, OrientationModel::kFrame};
constexpr Case kQuadraticTip{core::ModelType::kQuadratic,
                             OrientationModel::kTip};

INSTANTIATE_TEST_SUITE_P(
    Cases, RejectTest,
    ::testing::Values(
        BadCase{"missing_orientations", kLinearOffset,
                [](json& d) { d.erase("orientations"); },
                "missing key 'orientations'"},
        BadCase{"unknown_orientation_model", kLinearOffset,
                [](json& d) { d["orientation_model"] = "head"; },
                "key 'orientation_model': unknown orientation model 'head'; "
                "expected offset, frame or tip"},
        BadCase{"orientation_count", kLinearFrame,
                [](json& d) { d["orientations"].erase(2); },
                "key 'orientations': expected one per orientation (3, as "
                "offsets), got an array of 2 elements"},
        BadCase{"offset_mode_frame_not_repeated", kLinearOffset,
                [](json& d) { d["orientations"][2]["matrix"][0][0] = 1.5; },
                "key 'orientations[2].matrix[0][0]': is 1.5 but the file's "
                "other keys give"},
        BadCase{"orientation_zero_not_top_level", kLinearFrame,
                [](json& d) { d["orientations"][0]["tip_radius"] = 2.0; },
                "key 'orientations[0].tip_radius': is 2.0"},
        BadCase{"offset_not_offsets", kLinearFrame,
                [](json& d) { d["orientations"][1]["offset"][1] = 7.0; },
                "key 'orientations[1].offset[1]': is 7.0"},
        BadCase{"index_wrong", kLinearFrame,
                [](json& d) { d["orientations"][2]["index"] = 1; },
                "key 'orientations[2].index': is 1 but"},
        BadCase{"residuals_not_breakdown", kLinearOffset,
                [](json& d) { d["orientations"][1]["residuals"]["count"] = 3; },
                "key 'orientations[1].residuals.count': is 3"},
        BadCase{"undetermined_not_listed", kLinearFrame,
                [](json& d) { d["orientations"][1]["undetermined"] = {}; },
                "key 'orientations[1].undetermined'"},
        BadCase{"frame_mode_tip_radii_differ", kLinearFrame,
                [](json& d) { d["orientations"][2]["tip_radius"] = 0.5; },
                "key 'orientations[2].tip_radius': 0.5 differs from "
                "orientation 0's"},
        BadCase{"matrix_not_the_parameters", kLinearFrame,
                [](json& d) {
                  d["orientations"][1]["model_parameters"][0] = 2.0;
                },
                "key 'orientations[1].matrix': does not match the linear "
                "model's parameters"},
        BadCase{"orientation_unknown_key", kLinearFrame,
                [](json& d) { d["orientations"][1]["comment"] = 1; },
                "unknown key 'orientations[1].comment'"},
        BadCase{"orientation_sd_missing", kLinearFrame,
                [](json& d) { d["orientations"][2]["std_dev"].erase("axes"); },
                "missing key 'orientations[2].std_dev.axes'"},
        BadCase{"quadratic_missing", kQuadraticTip,
                [](json& d) { d.erase("quadratic"); },
                "key 'quadratic': missing: the quadratic model has"},
        BadCase{"quadratic_sd_missing", kQuadraticTip,
                [](json& d) { d["std_dev"].erase("quadratic"); },
                "key 'std_dev.quadratic': missing"},
        BadCase{"quadratic_for_linear", kLinearFrame,
                [](json& d) {
                  d["orientations"][1]["quadratic"] = d["orientations"][1]
                                                        ["matrix"];
                },
                "key 'orientations[1].quadratic': only the quadratic model "
                "has second-order terms"},
        BadCase{"quadratic_row_of_five", kQuadraticTip,
                [](json& d) { d["orientations"][1]["quadratic"][2].erase(5); },
                "key 'orientations[1].quadratic[2]': expected an array of 6 "
                "numbers"},
        BadCase{"quadratic_not_the_parameters", kQuadraticTip,
                [](json& d) { d["quadratic"][1][3] = 0.5; },
                "key 'quadratic': does not match the quadratic model's "
                "parameters"},
        BadCase{"undetermined_orientation_beyond", kLinearFrame,
                [](json& d) {
                  d["undetermined_reasons"][0]["orientation"] = 3;
                },
                "key 'undetermined_reasons[0].orientation': orientation 3 is "
                "not below the 3 orientations"},
        BadCase{"selection_chosen_beyond", kLinearOffset,
                [](json& d) {
                  d["model_selection"] = {
                      {"criterion", "BIC"},
                      {"chosen", 0},
                      {"candidates", json::array()}};
                },
                "key 'model_selection.chosen': candidate 0 is not below the "
                "0 candidates"}),
    [](const ::testing::TestParamInfo<BadCase>& info) {
      return std::string(info.param.name);
    });

}  // namespace
}  // namespace probecal
