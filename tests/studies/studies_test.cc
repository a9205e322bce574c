// The studies of the richer probe models, on data from an independent
// generator (tests/studies/generate_studies.py, written from the model's
// equations, not from src/): an articulating head at three angles (`frame`
// mode), a five-tip star stylus (`tip` mode), a non-linear probe (the
// `quadratic` model) and a linear probe (the control). Each case is
// calibrated with its own model and orientation mode through the library and
// checked against the Cramer-Rao bound of that model and plan
// (CramerRaoBound at the generator's truth, with sigma the generated noise;
// docs/physics.md P2):
//   - every estimate (matrix and Q entries, tip radii, sphere center,
//     offsets) within kMaxBoundSds bound sds of the truth;
//   - each reported tip-radius sd within a factor kMaxSdRatio of the bound.
// And the rotating head fitted in `offset` mode (one frame for all angles)
// must be found inadequate or far off: the error the per-orientation modes
// exist for.
//
// Tolerances. The generator's noise is Gaussian, sigma per machine axis on
// the scale readings only, so the residual noise along the normal is sigma
// at every point and the bound is the estimator's covariance to first order
// (the data's noise, 0.5 um on a 25 mm sphere, keeps the second-order terms
// below 1e-4 of the sd). An estimate beyond 5 sd then has probability
// 5.7e-7; the largest case (star: 65 estimates) has a family-wise false-alarm
// probability below 4e-5, all cases together below 1e-4. The reported sd is
// the bound scaled by the fitted residual sigma over the generated one (its
// relative sd 1 / sqrt(2 (N - dof)), below 3% here) and evaluated at the
// estimate instead of the truth: a factor 2.5 is far beyond chance and still
// catches a covariance of the wrong model or a wrong scaling.
//
// The figures: `ctest --preset release -R 'studies\.' -V` (or run
// build/release/tests/studies/studies_test) prints one line per case.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "probecal/calibration/calibration.h"
#include "probecal/calibration/model_selection.h"
#include "probecal/core/probe_model.h"
#include "probecal/dataset.h"
#include "probecal/io/csv.h"
#include "probecal/simulation/design_study.h"
#include "probecal/simulation/simulate.h"

namespace probecal {
namespace {

constexpr double kMaxBoundSds = 5.0;
constexpr double kMaxSdRatio = 2.5;

using nlohmann::json;

// One case as the generator wrote it.
struct StudyCase {
  std::string name;
  Dataset data;
  CalibrationParameters truth;  // of the case's model and orientation mode
  double sigma = 0.0;           // residual noise along the normal, mm
};

Eigen::Matrix3d MatrixOf(const json& rows) {
  Eigen::Matrix3d m;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) m(i, j) = rows.at(i).at(j).get<double>();
  }
  return m;
}

Eigen::Vector3d VectorOf(const json& v) {
  return Eigen::Vector3d(v.at(0).get<double>(), v.at(1).get<double>(),
                         v.at(2).get<double>());
}

// The truth of `doc` as parameters of `model` in `orientations` mode (kOffset:
// orientation 0's frame for every orientation).
CalibrationParameters TruthAs(const json& doc, core::ModelType model,
                              OrientationModel orientations) {
  CalibrationParameters at;
  at.model = model;
  at.orientation_model = orientations;
  at.sphere_radius = doc.at("sphere_radius").get<double>();
  at.sphere_center = VectorOf(doc.at("sphere_center"));
  const json& list = doc.at("orientations");
  for (const json& o : list) at.offsets.push_back(VectorOf(o.at("offset")));
  const std::size_t num_frames =
      HasFramePerOrientation(orientations) ? list.size() : 1;
  at.frames.assign(num_frames, ProbeFrame());
  for (std::size_t k = 0; k < num_frames; ++k) {
    sim::TruthFrame frame;
    frame.machine_from_probe = MatrixOf(list.at(k).at("matrix"));
    frame.tip_radius = list.at(k).at("tip_radius").get<double>();
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 6; ++j) {
        frame.quadratic(i, j) =
            list.at(k).at("quadratic").at(i).at(j).get<double>();
      }
    }
    at.frames[k] = sim::ProbeFrameAtTruth(frame, model);
    EXPECT_EQ(at.frames[k].model_parameters.size(),
              static_cast<std::size_t>(core::NumParameters(model)));
  }
  return at;
}

json ReadJson(const std::string& path) {
  std::ifstream in(path);
  EXPECT_TRUE(in.good()) << "cannot read " << path;
  std::stringstream text;
  text << in.rdbuf();
  return json::parse(text.str());
}

// Reads CASE.csv and CASE.truth.json from the generator's output.
StudyCase LoadCase(const std::string& name, core::ModelType model,
                   OrientationModel orientations) {
  const std::string base = std::string(PROBECAL_STUDIES_DATA_DIR) + "/" + name;
  StudyCase c;
  c.name = name;
  const Status status = ReadDatasetCsv(base + ".csv", &c.data);
  EXPECT_TRUE(status.ok()) << status.message();
  const json doc = ReadJson(base + ".truth.json");
  c.truth = TruthAs(doc, model, orientations);
  // Scale noise only: the residual's sd is the per-axis sigma (the top).
  EXPECT_EQ(doc.at("errors").at("probe_noise_mm").get<double>(), 0.0);
  c.sigma = doc.at("errors").at("scale_noise_mm").get<double>();
  return c;
}

CalibrationOptions OptionsFor(const StudyCase& c) {
  CalibrationOptions options;
  options.model = c.truth.model;
  options.orientations = c.truth.orientation_model;
  options.sphere_radius = c.truth.sphere_radius;
  return options;
}

// The largest |estimate - truth| / bound sd of each group of quantities.
struct Deviations {
  double matrix = 0.0;
  double quadratic = 0.0;
  double tip_radius = 0.0;
  double center = 0.0;
  double offsets = 0.0;
  double Max() const {
    return std::max({matrix, quadratic, tip_radius, center, offsets});
  }
};

void Update(double estimate, double truth, double sd, double* worst) {
  const double z = std::abs(estimate - truth) / sd;
  *worst = std::max(*worst, std::isfinite(z) ? z : HUGE_VAL);
}

Deviations DeviationsOf(const CalibrationParameters& estimate,
                        const CalibrationParameters& truth,
                        const CalibrationUncertainty& bound) {
  Deviations d;
  for (std::size_t k = 0; k < truth.frames.size(); ++k) {
    const ProbeFrame& e = estimate.frames.at(k);
    const ProbeFrame& t = truth.frames[k];
    const FrameUncertainty& b = bound.frames.at(k);
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) {
        Update(e.machine_from_probe(i, j), t.machine_from_probe(i, j),
               b.matrix_sd(i, j), &d.matrix);
      }
      if (core::HasQuadratic(truth.model)) {
        for (int j = 0; j < 6; ++j) {
          Update(e.quadratic(i, j), t.quadratic(i, j), b.quadratic_sd(i, j),
                 &d.quadratic);
        }
      }
    }
    Update(e.tip_radius, t.tip_radius, b.tip_radius_sd, &d.tip_radius);
  }
  for (int i = 0; i < 3; ++i) {
    Update(estimate.sphere_center(i), truth.sphere_center(i),
           bound.sphere_center_sd(i), &d.center);
  }
  for (std::size_t k = 1; k < truth.offsets.size(); ++k) {
    for (int i = 0; i < 3; ++i) {
      Update(estimate.offsets.at(k)(i), truth.offsets[k](i),
             bound.offsets_sd.at(k)(i), &d.offsets);
    }
  }
  return d;
}

// Calibrates the case with its own model and mode and checks it against the
// bound (the top of this file); prints the figures.
void RunStudy(const StudyCase& c) {
  const CalibrationOptions options = OptionsFor(c);
  CalibrationUncertainty bound;
  Status status = CramerRaoBound(c.data, options, c.truth, c.sigma, &bound);
  ASSERT_TRUE(status.ok()) << status.message();
  // The plan determines every unknown: the bound is finite.
  ASSERT_EQ(bound.rank, bound.num_unknowns) << c.name;

  CalibrationResult result;
  status = Calibrate(c.data, options, &result);
  ASSERT_TRUE(status.ok()) << c.name << ": " << status.message();
  ASSERT_EQ(result.parameters.frames.size(), c.truth.frames.size());
  const Deviations d = DeviationsOf(result.parameters, c.truth, bound);
  EXPECT_LE(d.matrix, kMaxBoundSds) << c.name << ": a matrix entry";
  EXPECT_LE(d.quadratic, kMaxBoundSds) << c.name << ": a Q entry";
  EXPECT_LE(d.tip_radius, kMaxBoundSds) << c.name << ": a tip radius";
  EXPECT_LE(d.center, kMaxBoundSds) << c.name << ": the sphere center";
  EXPECT_LE(d.offsets, kMaxBoundSds) << c.name << ": an offset";

  double min_ratio = HUGE_VAL;
  double max_ratio = 0.0;
  for (std::size_t k = 0; k < c.truth.frames.size(); ++k) {
    const double ratio = result.uncertainty.frames.at(k).tip_radius_sd /
                         bound.frames.at(k).tip_radius_sd;
    min_ratio = std::min(min_ratio, ratio);
    max_ratio = std::max(max_ratio, ratio);
    EXPECT_LE(ratio, kMaxSdRatio) << c.name << ": orientation " << k;
    EXPECT_GE(ratio, 1.0 / kMaxSdRatio) << c.name << ": orientation " << k;
  }
  std::printf(
      "study %-9s model %-9s orientations %-6s %5zu points %3d unknowns "
      "sigma %.2f um: max |error| / bound sd: matrix %.2f, Q %.2f, tip "
      "radius %.2f, center %.2f, offsets %.2f; tip radius sd / bound %.3f "
      "to %.3f; adequate %s\n",
      c.name.c_str(), core::ModelName(c.truth.model),
      OrientationModelName(c.truth.orientation_model), c.data.size(),
      bound.num_unknowns, c.sigma * 1e3, d.matrix, d.quadratic, d.tip_radius,
      d.center, d.offsets, min_ratio, max_ratio,
      result.adequacy.adequate ? "yes" : "no");
}

TEST(StudiesTest, HeadAtThreeAnglesInFrameMode) {
  RunStudy(LoadCase("head", core::ModelType::kLinear, OrientationModel::kFrame));
}

TEST(StudiesTest, StarStylusInTipMode) {
  RunStudy(LoadCase("star", core::ModelType::kLinear, OrientationModel::kTip));
}

TEST(StudiesTest, NonLinearProbeWithTheQuadraticModel) {
  RunStudy(LoadCase("quadratic", core::ModelType::kQuadratic,
                    OrientationModel::kOffset));
}

TEST(StudiesTest, LinearProbeControl) {
  RunStudy(
      LoadCase("linear", core::ModelType::kLinear, OrientationModel::kOffset));
}

// One frame for a head that turns the probe by 30 and 90 deg between its
// angles: the fit must say the model does not fit, refuse the result, or be
// far (beyond kMaxBoundSds) from orientation 0's truth.
TEST(StudiesTest, RotatingHeadInOffsetModeIsFoundInadequateOrFarOff) {
  const StudyCase c =
      LoadCase("head", core::ModelType::kLinear, OrientationModel::kOffset);
  const CalibrationOptions options = OptionsFor(c);
  CalibrationResult result;
  const Status status = Calibrate(c.data, options, &result);
  if (!status.ok()) {
    std::printf("study head in offset mode: refused: %s\n",
                status.message().c_str());
    return;
  }
  CalibrationUncertainty bound;
  ASSERT_TRUE(CramerRaoBound(c.data, options, c.truth, c.sigma, &bound).ok());
  const Deviations d = DeviationsOf(result.parameters, c.truth, bound);
  std::printf(
      "study head in offset mode: adequate %s (%zu checks failed), residual "
      "sigma %.2f um against %.2f um generated, max |error| / bound sd %.3g\n",
      result.adequacy.adequate ? "yes" : "no",
      result.adequacy.inadequacies.size(), result.residuals.sigma * 1e3,
      c.sigma * 1e3, d.Max());
  EXPECT_FALSE(result.adequacy.adequate)
      << "a frame shared by orientations turned 30 and 90 deg was accepted";
  EXPECT_GT(d.Max(), kMaxBoundSds);
}

// --model auto on each case picks the generator's model: quadratic for the
// non-linear probe, linear for the control, a frame per angle for the head
// and a tip per ball for the star (docs/model_selection.md). The simpler
// candidates fail the adequacy checks by hundreds of sigmas here (the
// head in offset mode: 24 um against 0.5 um), the richer ones pay BIC's
// u ln N for unknowns the data do not need.
void ExpectAutoChooses(const std::string& name, core::ModelType model,
                       OrientationModel orientations) {
  const StudyCase c = LoadCase(name, model, orientations);
  CalibrationOptions options;
  options.sphere_radius = c.truth.sphere_radius;
  CalibrationResult result;
  const Status status = SelectModel(c.data, options, &result);
  ASSERT_TRUE(status.ok()) << name << ": " << status.message();
  const ModelSelection& selection = result.model_selection;
  ASSERT_GE(selection.chosen, 0);
  const ModelCandidate& chosen =
      selection.candidates[static_cast<std::size_t>(selection.chosen)];
  std::printf("study %-9s --model auto: %s/%s of %zu candidates (%s)\n",
              name.c_str(), core::ModelName(chosen.model),
              OrientationModelName(chosen.orientations),
              selection.candidates.size(), selection.criterion.c_str());
  EXPECT_EQ(chosen.model, model) << name;
  EXPECT_EQ(chosen.orientations, orientations) << name;
  EXPECT_EQ(result.parameters.model, model) << name;
  EXPECT_TRUE(chosen.adequate) << name;
}

TEST(StudiesTest, AutoChoosesTheModelOfEachCase) {
  ExpectAutoChooses("quadratic", core::ModelType::kQuadratic,
                    OrientationModel::kOffset);
  ExpectAutoChooses("linear", core::ModelType::kLinear,
                    OrientationModel::kOffset);
  ExpectAutoChooses("head", core::ModelType::kLinear, OrientationModel::kFrame);
  ExpectAutoChooses("star", core::ModelType::kLinear, OrientationModel::kTip);
}

}  // namespace
}  // namespace probecal
