// FitSphere, the geometric fit by Levenberg-Marquardt
// (src/sphere_fit/geometric.cc): exact and noisy spheres, the NIST reference
// pairs, and a fit that reaches its iteration limit.
#include "probecal/sphere_fit.h"

#include <gtest/gtest.h>

#include <Eigen/LU>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "sphere_fit_test_support.h"

namespace probecal {
namespace {

using ::probecal::test::CapPoints;
using ::probecal::test::Contains;
using ::probecal::test::ForEachExactCase;
using ::probecal::test::ForEachNoisyCase;
using ::probecal::test::MaxAbsCoordinate;
using ::probecal::test::NormalMatrix;
using ::probecal::test::Rng;
using ::probecal::test::SphereCase;
using ::probecal::test::kEps;
using ::probecal::test::kExactMaxIterations;
using ::probecal::test::kNoisyPoints;
using ::probecal::test::kNoisySigma;
using ::probecal::test::kPi;
using ::probecal::test::kSigmaBound;

// --- Exact synthetic spheres ------------------------------------------------

class ExactSphereTest : public ::testing::TestWithParam<double> {};

TEST_P(ExactSphereTest, RecoveredToRoundingFarFromOrigin) {
  ForEachExactCase(GetParam(), [](const SphereCase& c, double tol) {
    SphereFit fit;
    ASSERT_TRUE(FitSphere(c.points, SphereFitOptions(), &fit).ok());
    EXPECT_TRUE(fit.converged);
    EXPECT_LE(fit.iterations, kExactMaxIterations);
    EXPECT_LE((fit.center - c.center).cwiseAbs().maxCoeff(), tol);
    EXPECT_NEAR(fit.radius, c.radius, tol);
    EXPECT_LE(fit.max_abs_residual, tol);
    EXPECT_LE(fit.rms, fit.max_abs_residual);
  });
}

// Full sphere, hemisphere (a stem blocks the rest), and caps of 57, 17 and
// 5.7 degrees half-angle.
INSTANTIATE_TEST_SUITE_P(Caps, ExactSphereTest,
                         ::testing::Values(kPi, kPi / 2, 1.0, 0.3, 0.1));

// --- Noisy spheres ----------------------------------------------------------

class NoisySphereTest : public ::testing::TestWithParam<double> {};

TEST_P(NoisySphereTest, EstimatesWithinFewSigmaOfTruth) {
  // rms^2 ~ sigma^2 chi^2_{n-4} / n: relative sd of rms ~ 1 / sqrt(2 n).
  const double rms_tol = kSigmaBound / std::sqrt(2.0 * kNoisyPoints);
  ForEachNoisyCase(GetParam(), [rms_tol](const SphereCase& c) {
    const Eigen::Matrix4d covariance =
        kNoisySigma * kNoisySigma * NormalMatrix(c.points, c.center).inverse();
    SphereFit fit;
    const Status status = FitSphere(c.points, SphereFitOptions(), &fit);
    ASSERT_TRUE(status.ok()) << status.message();
    EXPECT_TRUE(fit.converged);
    EXPECT_LE(fit.iterations, 5);
    for (int k = 0; k < 3; ++k) {
      EXPECT_LE(std::abs(fit.center(k) - c.center(k)),
                kSigmaBound * std::sqrt(covariance(k, k)));
    }
    EXPECT_LE(std::abs(fit.radius - c.radius),
              kSigmaBound * std::sqrt(covariance(3, 3)));
    EXPECT_NEAR(fit.rms / kNoisySigma, 1.0, rms_tol);
    EXPECT_GE(fit.max_abs_residual, fit.rms);
  });
}

INSTANTIATE_TEST_SUITE_P(Caps, NoisySphereTest,
                         ::testing::Values(kPi, kPi / 2, 1.0));

// --- NIST reference pairs ---------------------------------------------------

// The NIST Algorithm Testing System's least-squares spheres
// (tests/data/nist-sphere, README there). Each reference is the exact
// least-squares fit of the decimal data: in 50-digit arithmetic it agrees with
// that fit to 1e-18 mm. Reading the decimals into doubles moves that exact fit
// by at most 5e-15 mm (sph5, coordinates ~1000 mm), 2e-17 (sph11) and 7e-17
// (sph14), well under half an ulp of the largest coordinate; the fit's own
// rounding (residuals at eps * radius, condition of J^T J 13-22 on these sets)
// and rounding the result to doubles add about an ulp more. So the tolerance is
// kNistUlps * eps * (largest |coordinate|): 4.1e-13 mm for sph5, 1.0e-15 and
// 1.1e-15 mm for sph11 and sph14. ISO 10360-6 style acceptance for such data is
// ~1e-7 mm; this asks for the answer to the last bit or two.
constexpr double kNistUlps = 2.0;

// False if `path` cannot be read.
bool ReadText(const std::string& path, std::string* text) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return false;
  std::ostringstream buffer;
  buffer << in.rdbuf();
  *text = buffer.str();
  return true;
}

// The number in the first string literal after `from` in `text`.
double NumberInStringAfter(const std::string& text, std::size_t* from) {
  const std::size_t quote = text.find('"', *from);
  if (quote == std::string::npos) return std::nan("");
  const char* begin = text.c_str() + quote + 1;
  char* end = nullptr;
  const double value = std::strtod(begin, &end);
  if (end == begin || *end != '"') return std::nan("");
  *from = static_cast<std::size_t>(end - text.c_str()) + 1;
  return value;
}

class NistSphereTest : public ::testing::TestWithParam<const char*> {};

TEST_P(NistSphereTest, MatchesReferenceToTheLastBits) {
  const std::string dir = PROBECAL_TEST_DATA_DIR "/nist-sphere";
  const std::string name = GetParam();
  const std::string csv_path = dir + "/" + name + ".csv";
  const std::string json_path = dir + "/" + name + ".fit.json";

  std::vector<Eigen::Vector3d> points;
  {
    std::string csv;
    ASSERT_TRUE(ReadText(csv_path, &csv)) << "cannot read " << csv_path;
    std::istringstream lines(csv);
    std::string line;
    ASSERT_TRUE(std::getline(lines, line));
    ASSERT_EQ(line.rfind("x,y,z", 0), 0u) << "header: " << line;
    while (std::getline(lines, line)) {
      if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
      Eigen::Vector3d p;
      const char* s = line.c_str();
      for (int k = 0; k < 3; ++k) {
        char* end = nullptr;
        p(k) = std::strtod(s, &end);
        ASSERT_NE(end, s) << csv_path << ": " << line;
        s = end + (k < 2 ? 1 : 0);
      }
      points.push_back(p);
    }
  }
  ASSERT_GE(points.size(), 4u);

  std::string json;
  ASSERT_TRUE(ReadText(json_path, &json)) << "cannot read " << json_path;
  std::size_t at = json.find("\"center\"");
  ASSERT_NE(at, std::string::npos);
  at = json.find('[', at);
  ASSERT_NE(at, std::string::npos);
  Eigen::Vector3d ref_center;
  for (int k = 0; k < 3; ++k) ref_center(k) = NumberInStringAfter(json, &at);
  at = json.find("\"diameter\"");
  ASSERT_NE(at, std::string::npos);
  at = json.find(':', at);
  const double ref_radius = NumberInStringAfter(json, &at) / 2.0;
  ASSERT_TRUE(ref_center.allFinite() && std::isfinite(ref_radius)) << json;

  SphereFit fit;
  const Status status = FitSphere(points, SphereFitOptions(), &fit);
  ASSERT_TRUE(status.ok()) << status.message();
  EXPECT_TRUE(fit.converged);
  const double scale = MaxAbsCoordinate(points);
  const double tol = kNistUlps * kEps * scale;
  const double center_error = (fit.center - ref_center).cwiseAbs().maxCoeff();
  const double radius_error = std::abs(fit.radius - ref_radius);
  std::printf(
      "[ NIST     ] %s: %zu points, %d iterations; centre agrees to %.2g mm, "
      "radius to %.2g mm (%.2f and %.2f eps * %.4g mm; tolerance %.2g mm)\n",
      name.c_str(), points.size(), fit.iterations, center_error, radius_error,
      center_error / (kEps * scale), radius_error / (kEps * scale), scale, tol);
  EXPECT_LE(center_error, tol);
  EXPECT_LE(radius_error, tol);
}

// Named after tests/data/nist-sphere, so that `ctest -R nist` selects these
// with the CLI's NIST cases.
INSTANTIATE_TEST_SUITE_P(nist_sphere, NistSphereTest,
                         ::testing::Values("sph5", "sph11", "sph14"));

// Reaching the iteration limit: kNumericalError, converged == false, and the
// last iterate in the fit.
TEST(SphereFitTest, NonConvergenceIsReported) {
  auto rng = Rng(3);
  const Eigen::Vector3d center(40.0, 50.0, -60.0);
  // 5% noise on a 60-degree cap: the algebraic fit is visibly biased, so
  // the geometric fit needs several steps.
  const auto points =
      CapPoints(rng, center, 5.0, Eigen::Vector3d(0, 1, 1), kPi / 3, 200, 0.25);
  SphereFit reference;
  ASSERT_TRUE(FitSphere(points, SphereFitOptions(), &reference).ok());
  ASSERT_GE(reference.iterations, 3);

  SphereFitOptions options;
  options.max_iterations = 1;
  SphereFit fit;
  const Status status = FitSphere(points, options, &fit);
  EXPECT_EQ(status.code(), StatusCode::kNumericalError);
  EXPECT_TRUE(Contains(status, "did not converge in 1 iterations"))
      << status.message();
  EXPECT_FALSE(fit.converged);
  EXPECT_EQ(fit.iterations, 1);
  EXPECT_TRUE(fit.center.allFinite());
  EXPECT_GT(fit.radius, 0.0);
  EXPECT_GE(fit.rms, reference.rms);  // the minimum is the minimum
  EXPECT_NE(fit.BriefReport().find("NOT converged"), std::string::npos);
}

}  // namespace
}  // namespace probecal
