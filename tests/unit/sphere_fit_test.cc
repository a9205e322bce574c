#include "probecal/sphere_fit.h"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <Eigen/LU>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <new>
#include <random>
#include <sstream>
#include <string>
#include <vector>

// Counts operator new while enabled, to show that a successful fit allocates
// nothing (it runs thousands of times inside the calibration's optimizer).
// Eigen's dynamic-size storage would go through malloc, not counted here; the
// fit uses fixed-size Eigen only.
#include "allocation_counter.h"

using probecal::testing::g_allocations;
using probecal::testing::g_count_allocations;

namespace probecal {
namespace {

constexpr double kEps = std::numeric_limits<double>::epsilon();
constexpr double kPi = 3.14159265358979323846;

// Exact data: the generated points are rounded to doubles, an error of half
// an ulp of the largest coordinate `scale` each; the radius is read from the
// cap's depth rho (1 - cos t), so that error reaches it magnified by
// 1 / (1 - cos t) (t <= pi/2). The worst error measured over 1600 random fits
// (t from pi to 0.006, radii 1-100 mm, centres within 1000 mm of the origin)
// was 0.27 eps * scale / (1 - cos t); 4 of them leaves a margin for other
// compilers and FMA while still catching the loss of one digit.
constexpr double kExactUlps = 4.0;
double ExactTol(double scale, double half_angle) {
  const double depth = 1.0 - std::cos(std::min(half_angle, kPi / 2));
  return kExactUlps * kEps * scale / depth;
}

// Noisy data: |estimate - truth| <= kSigmaBound standard deviations of the
// linearised covariance sigma^2 (J^T J)^-1 at the truth. 5 sd is exceeded
// with probability 6e-7 per component for Gaussian estimates; the seeds are
// fixed, so the test is deterministic either way.
constexpr double kSigmaBound = 5.0;

// Exact fits start at the answer: one step confirms it, two if the first
// lands on a rounding floor.
constexpr int kExactMaxIterations = 2;

std::mt19937_64 Rng(unsigned seed) { return std::mt19937_64(seed); }

// n points uniform in area on the cap of half-angle `half_angle` about
// `axis`, each moved along its normal by N(0, sigma).
std::vector<Eigen::Vector3d> CapPoints(
    std::mt19937_64& rng, const Eigen::Vector3d& center, double radius,
    const Eigen::Vector3d& axis, double half_angle, int n, double sigma = 0.0) {
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  std::normal_distribution<double> normal(0.0, 1.0);
  const Eigen::Vector3d w = axis.normalized();
  const Eigen::Vector3d u = w.unitOrthogonal();
  const Eigen::Vector3d v = w.cross(u);
  const double min_cos = std::cos(half_angle);
  std::vector<Eigen::Vector3d> points;
  points.reserve(n);
  for (int i = 0; i < n; ++i) {
    const double z = 1.0 - uniform(rng) * (1.0 - min_cos);
    const double s = std::sqrt(std::max(0.0, 1.0 - z * z));
    const double phi = 2.0 * kPi * uniform(rng);
    const Eigen::Vector3d n_i =
        s * std::cos(phi) * u + s * std::sin(phi) * v + z * w;
    const double e = sigma > 0.0 ? sigma * normal(rng) : 0.0;
    points.push_back(center + (radius + e) * n_i);
  }
  return points;
}

Eigen::Vector3d RandomDirection(std::mt19937_64& rng) {
  std::normal_distribution<double> normal(0.0, 1.0);
  return Eigen::Vector3d(normal(rng), normal(rng), normal(rng)).normalized();
}

double MaxAbsCoordinate(const std::vector<Eigen::Vector3d>& points) {
  double scale = 0.0;
  for (const auto& p : points) scale = std::max(scale, p.cwiseAbs().maxCoeff());
  return scale;
}

// The Gauss-Newton normal matrix at a sphere, free radius (4x4).
Eigen::Matrix4d NormalMatrix(const std::vector<Eigen::Vector3d>& points,
                             const Eigen::Vector3d& center) {
  Eigen::Matrix4d h = Eigen::Matrix4d::Zero();
  for (const auto& p : points) {
    Eigen::Vector4d j;
    j.head<3>() = -(p - center).normalized();
    j(3) = -1.0;
    h += j * j.transpose();
  }
  return h;
}

bool Contains(const Status& status, const std::string& text) {
  return status.message().find(text) != std::string::npos;
}

// --- Exact synthetic spheres ------------------------------------------------

class ExactSphereTest : public ::testing::TestWithParam<double> {};

TEST_P(ExactSphereTest, RecoveredToRoundingFarFromOrigin) {
  const double half_angle = GetParam();
  auto rng = Rng(42);
  std::uniform_real_distribution<double> uniform(-1000.0, 1000.0);
  std::uniform_real_distribution<double> log_radius(0.0, std::log(100.0));
  const SphereFitOptions options;
  for (int trial = 0; trial < 50; ++trial) {
    const Eigen::Vector3d center(uniform(rng), uniform(rng), uniform(rng));
    const double radius = std::exp(log_radius(rng));  // 1..100 mm
    const auto points = CapPoints(rng, center, radius, RandomDirection(rng),
                                  half_angle, 20 + trial * 7);
    const double tol = ExactTol(MaxAbsCoordinate(points), half_angle);
    SCOPED_TRACE("trial " + std::to_string(trial) + ", radius " +
                 std::to_string(radius));

    SphereFit fit;
    ASSERT_TRUE(FitSphere(points, options, &fit).ok());
    EXPECT_TRUE(fit.converged);
    EXPECT_LE(fit.iterations, kExactMaxIterations);
    EXPECT_LE((fit.center - center).cwiseAbs().maxCoeff(), tol);
    EXPECT_NEAR(fit.radius, radius, tol);
    EXPECT_LE(fit.max_abs_residual, tol);
    EXPECT_LE(fit.rms, fit.max_abs_residual);

    SphereFit algebraic;
    ASSERT_TRUE(AlgebraicSphereFit(points, &algebraic).ok());
    EXPECT_EQ(algebraic.iterations, 0);
    EXPECT_LE((algebraic.center - center).cwiseAbs().maxCoeff(), tol);
    EXPECT_NEAR(algebraic.radius, radius, tol);

    SphereFit fixed;
    ASSERT_TRUE(FitSphereFixedRadius(points.data(), points.size(), radius,
                                     options, &fixed)
                    .ok());
    EXPECT_TRUE(fixed.converged);
    EXPECT_LE(fixed.iterations, kExactMaxIterations);
    EXPECT_LE((fixed.center - center).cwiseAbs().maxCoeff(), tol);
    EXPECT_EQ(fixed.radius, radius);
  }
}

// Full sphere, hemisphere (a stem blocks the rest), and caps of 57, 17 and
// 5.7 degrees half-angle.
INSTANTIATE_TEST_SUITE_P(Caps, ExactSphereTest,
                         ::testing::Values(kPi, kPi / 2, 1.0, 0.3, 0.1));

// The conditioning claim behind kSphereFitMinRelativeSpread, measured: the
// normal matrix's condition is ~1.2 / tau^4, yet a cap just above the
// threshold is still fitted to rounding; one just below is refused.
TEST(SphereFitTest, ThinCapAtThresholdIsStillExact) {
  auto rng = Rng(7);
  const Eigen::Vector3d center(500.0, -700.0, 300.0);
  const double radius = 25.0;
  for (double half_angle : {0.01, 0.006}) {
    const auto points = CapPoints(rng, center, radius, Eigen::Vector3d(1, 2, 3),
                                  half_angle, 400);
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (const auto& p : points) mean += p;
    mean /= points.size();
    Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
    for (const auto& p : points) scatter += (p - mean) * (p - mean).transpose();
    const Eigen::Vector3d l =
        Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(scatter).eigenvalues();
    const double tau = std::sqrt(l(0) / l(2));
    const Eigen::Vector4d h = Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d>(
                                  NormalMatrix(points, center))
                                  .eigenvalues();
    const double condition = h(3) / h(0);
    SCOPED_TRACE("half-angle " + std::to_string(half_angle) + ", tau " +
                 std::to_string(tau) + ", condition " +
                 std::to_string(condition));
    ASSERT_GT(tau, kSphereFitMinRelativeSpread);
    EXPECT_NEAR(tau / half_angle, 0.28, 0.02);
    // Within a factor 3 of the documented 1.2 / tau^4.
    EXPECT_GT(condition * std::pow(tau, 4), 1.2 / 3);
    EXPECT_LT(condition * std::pow(tau, 4), 1.2 * 3);

    SphereFit fit;
    ASSERT_TRUE(FitSphere(points, SphereFitOptions(), &fit).ok());
    const double tol = ExactTol(MaxAbsCoordinate(points), half_angle);
    EXPECT_LE((fit.center - center).cwiseAbs().maxCoeff(), tol);
    EXPECT_NEAR(fit.radius, radius, tol);
  }
  // tau ~ 8e-4: refused.
  const auto thin =
      CapPoints(rng, center, radius, Eigen::Vector3d(1, 2, 3), 0.003, 400);
  SphereFit fit;
  const Status status = FitSphere(thin, SphereFitOptions(), &fit);
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_TRUE(Contains(status, "coplanar")) << status.message();
}

// --- Noisy spheres ----------------------------------------------------------

class NoisySphereTest : public ::testing::TestWithParam<double> {};

TEST_P(NoisySphereTest, EstimatesWithinFewSigmaOfTruth) {
  const double half_angle = GetParam();
  auto rng = Rng(2024);
  const double radius = 25.0;
  const double sigma = 0.001;  // 1 um, a CMM's probing noise
  const int n = 2000;
  // rms^2 ~ sigma^2 chi^2_{n-4} / n: relative sd of rms ~ 1 / sqrt(2 n).
  const double rms_tol = kSigmaBound / std::sqrt(2.0 * n);
  for (int trial = 0; trial < 10; ++trial) {
    SCOPED_TRACE("trial " + std::to_string(trial));
    const Eigen::Vector3d center =
        Eigen::Vector3d(600.0, -450.0, 820.0) + 10.0 * RandomDirection(rng);
    const auto points = CapPoints(rng, center, radius, RandomDirection(rng),
                                  half_angle, n, sigma);
    const Eigen::Matrix4d covariance =
        sigma * sigma * NormalMatrix(points, center).inverse();

    SphereFit fit;
    const Status status = FitSphere(points, SphereFitOptions(), &fit);
    ASSERT_TRUE(status.ok()) << status.message();
    EXPECT_TRUE(fit.converged);
    EXPECT_LE(fit.iterations, 5);
    for (int k = 0; k < 3; ++k) {
      EXPECT_LE(std::abs(fit.center(k) - center(k)),
                kSigmaBound * std::sqrt(covariance(k, k)));
    }
    EXPECT_LE(std::abs(fit.radius - radius),
              kSigmaBound * std::sqrt(covariance(3, 3)));
    EXPECT_NEAR(fit.rms / sigma, 1.0, rms_tol);
    EXPECT_GE(fit.max_abs_residual, fit.rms);

    // Centre only, radius known: covariance sigma^2 (J_c^T J_c)^-1.
    const Eigen::Matrix3d covariance_fixed =
        sigma * sigma *
        NormalMatrix(points, center).topLeftCorner<3, 3>().inverse();
    SphereFit fixed;
    ASSERT_TRUE(
        FitSphereFixedRadius(points, radius, SphereFitOptions(), &fixed).ok());
    EXPECT_TRUE(fixed.converged);
    for (int k = 0; k < 3; ++k) {
      EXPECT_LE(std::abs(fixed.center(k) - center(k)),
                kSigmaBound * std::sqrt(covariance_fixed(k, k)));
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Caps, NoisySphereTest,
                         ::testing::Values(kPi, kPi / 2, 1.0));

// --- One circle: coplanar points and a fixed radius -----------------------

TEST(SphereFitTest, FixedRadiusOnOneCircleTakesTheInitialCentresSide) {
  const Eigen::Vector3d center(-310.0, 455.0, 120.0);
  const double radius = 12.5;
  const Eigen::Vector3d normal = Eigen::Vector3d(0.2, -0.3, 1.0).normalized();
  const Eigen::Vector3d u = normal.unitOrthogonal();
  const Eigen::Vector3d v = normal.cross(u);
  // A circle 30 degrees above the equator, over 200 degrees of arc (the
  // stem blocks the rest, method.md M5).
  const double polar = kPi / 3;
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < 40; ++i) {
    const double phi = 200.0 / 180.0 * kPi * i / 39;
    points.push_back(center + radius * (std::sin(polar) * (std::cos(phi) * u +
                                                           std::sin(phi) * v) +
                                        std::cos(polar) * normal));
  }
  const double plane_offset = radius * std::cos(polar);
  const Eigen::Vector3d mirror = center + 2.0 * plane_offset * normal;
  const double tol = ExactTol(MaxAbsCoordinate(points), kPi / 2);
  const SphereFitOptions options;

  SphereFit fit;
  Status status = FitSphereFixedRadius(points, radius, options, &fit);
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_TRUE(Contains(status, "coplanar")) << status.message();
  EXPECT_TRUE(Contains(status, "initial centre")) << status.message();
  status = FitSphere(points, options, &fit);
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_TRUE(Contains(status, "do not determine a sphere"))
      << status.message();

  // A start 3 mm off the truth, on its side of the plane.
  const Eigen::Vector3d offset(2.0, -1.0, 2.0);
  status = FitSphereFixedRadius(points, radius, center + offset, options, &fit);
  ASSERT_TRUE(status.ok()) << status.message();
  EXPECT_TRUE(fit.converged);
  EXPECT_LE((fit.center - center).cwiseAbs().maxCoeff(), tol);
  EXPECT_LE(fit.max_abs_residual, tol);
  // The same start about the mirror centre finds the mirror centre.
  status = FitSphereFixedRadius(points, radius, mirror + offset, options, &fit);
  ASSERT_TRUE(status.ok()) << status.message();
  EXPECT_LE((fit.center - mirror).cwiseAbs().maxCoeff(), tol);
  // Three points are enough with a start.
  const Eigen::Vector3d three[] = {points[0], points[19], points[39]};
  status =
      FitSphereFixedRadius(three, 3, radius, center + offset, options, &fit);
  ASSERT_TRUE(status.ok()) << status.message();
  EXPECT_LE((fit.center - center).cwiseAbs().maxCoeff(), tol);
  // A start in the plane: nothing tells the sides apart.
  Eigen::Vector3d in_plane = Eigen::Vector3d::Zero();
  for (const auto& p : points) in_plane += p;
  in_plane /= points.size();
  SphereFit untouched;
  status = FitSphereFixedRadius(points, radius, in_plane, options, &untouched);
  EXPECT_EQ(status.code(), StatusCode::kNumericalError);
  EXPECT_TRUE(Contains(status, "singular")) << status.message();
  EXPECT_EQ(untouched.radius, -1.0);
}

// --- NIST reference pairs ---------------------------------------------------

// The NIST Algorithm Testing System's least-squares spheres (see the
// README beside them). Each reference is the exact least-squares fit of the
// decimal data: checked in 50-digit arithmetic when this test was written, it
// agrees to 1e-18 mm. Reading the decimals into doubles moves that exact fit
// by at most 5e-15 mm (sph5, coordinates ~1000 mm), 2e-17 (sph11) and 7e-17
// (sph14), well under half an ulp of the largest coordinate; the fit's own
// rounding (residuals at eps * radius, condition of J^T J 13-22 on these
// sets) and rounding the result to doubles add about an ulp more. So the
// tolerance is kNistUlps * eps * (largest |coordinate|): 4.1e-13 mm for sph5,
// 1.0e-15 and 1.1e-15 mm for sph11 and sph14. ISO 10360-6 style acceptance for
// such data is ~1e-7 mm; this asks for the answer to the last bit or two.
constexpr double kNistUlps = 2.0;

std::string ReadText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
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
  const std::string dir =
      PROBECAL_SOURCE_DIR "/../shared/reference/nist-sphere";
  const std::string name = GetParam();
  const std::string csv_path = dir + "/" + name + ".csv";
  const std::string json_path = dir + "/" + name + ".fit.json";
  if (!std::filesystem::exists(csv_path) ||
      !std::filesystem::exists(json_path)) {
    GTEST_SKIP() << "NIST reference pair " << name << " not found in " << dir;
  }

  std::vector<Eigen::Vector3d> points;
  {
    std::istringstream lines(ReadText(csv_path));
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

  const std::string json = ReadText(json_path);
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

INSTANTIATE_TEST_SUITE_P(Reference, NistSphereTest,
                         ::testing::Values("sph5", "sph11", "sph14"));

// --- Bad input --------------------------------------------------------------

// A hemisphere of 40 points, off the origin.
std::vector<Eigen::Vector3d> GoodPoints() {
  auto rng = Rng(5);
  return CapPoints(rng, Eigen::Vector3d(120.0, -80.0, 400.0), 10.0,
                   Eigen::Vector3d::UnitZ(), kPi / 2, 40);
}

// Runs the free, algebraic and (algebraic-start) fixed-radius fits and
// checks each fails with `code` and a message containing `text`, leaving the
// fit untouched.
void ExpectAllFail(const std::vector<Eigen::Vector3d>& points,
                   const std::string& text,
                   StatusCode code = StatusCode::kInvalidArgument) {
  SphereFit fit;
  const Status statuses[] = {
      FitSphere(points, SphereFitOptions(), &fit),
      AlgebraicSphereFit(points, &fit),
      FitSphereFixedRadius(points, 10.0, SphereFitOptions(), &fit),
  };
  for (const Status& status : statuses) {
    EXPECT_EQ(status.code(), code) << status.message();
    EXPECT_TRUE(Contains(status, text))
        << "'" << status.message() << "' lacks '" << text << "'";
  }
  EXPECT_EQ(fit.radius, -1.0);
  EXPECT_EQ(fit.rms, -1.0);
  EXPECT_EQ(fit.iterations, 0);
}

TEST(SphereFitBadInputTest, TooFewPoints) {
  const auto good = GoodPoints();
  for (std::size_t n = 0; n < 4; ++n) {
    SCOPED_TRACE(n);
    ExpectAllFail(std::vector<Eigen::Vector3d>(good.begin(), good.begin() + n),
                  "need at least 4 points");
  }
  SphereFit fit;
  Status status =
      FitSphereFixedRadius(good.data(), 3, 10.0, SphereFitOptions(), &fit);
  EXPECT_TRUE(Contains(status, "with an initial centre")) << status.message();
  for (std::size_t n = 0; n < 3; ++n) {
    status = FitSphereFixedRadius(good.data(), n, 10.0, good[0],
                                  SphereFitOptions(), &fit);
    EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
    EXPECT_TRUE(Contains(status, "need at least 3 points")) << status.message();
  }
}

TEST(SphereFitBadInputTest, NullPointers) {
  const auto good = GoodPoints();
  SphereFit fit;
  Status status = FitSphere(nullptr, 10, SphereFitOptions(), &fit);
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_TRUE(Contains(status, "points is null")) << status.message();
  status = FitSphere(good, SphereFitOptions(), nullptr);
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_TRUE(Contains(status, "fit is null")) << status.message();
  status = AlgebraicSphereFit(good, nullptr);
  EXPECT_TRUE(Contains(status, "fit is null")) << status.message();
  status = FitSphereFixedRadius(good, 10.0, SphereFitOptions(), nullptr);
  EXPECT_TRUE(Contains(status, "fit is null")) << status.message();
}

TEST(SphereFitBadInputTest, NonFiniteCoordinates) {
  const double bad_values[] = {std::numeric_limits<double>::quiet_NaN(),
                               std::numeric_limits<double>::infinity(),
                               -std::numeric_limits<double>::infinity()};
  for (double bad : bad_values) {
    for (int k = 0; k < 3; ++k) {
      auto points = GoodPoints();
      points[17](k) = bad;
      ExpectAllFail(points, "point 17 has a non-finite coordinate");
      SphereFit fit;
      const Status status =
          FitSphereFixedRadius(points, 10.0, Eigen::Vector3d(120, -80, 400),
                               SphereFitOptions(), &fit);
      EXPECT_TRUE(Contains(status, "non-finite")) << status.message();
    }
  }
}

TEST(SphereFitBadInputTest, CoincidentPoints) {
  ExpectAllFail(std::vector<Eigen::Vector3d>(10, {1000.0, -500.0, 3.0}),
                "coincide");
  // Spread 1e-9 mm at 1000 mm: 6 digits of shape, below sqrt(eps).
  auto points = GoodPoints();
  for (auto& p : points) p = Eigen::Vector3d(1000, -500, 3) + 1e-10 * p;
  ExpectAllFail(points, "coincide");
}

TEST(SphereFitBadInputTest, OverflowingCoordinates) {
  auto points = GoodPoints();
  for (auto& p : points) p *= 1e160;  // finite, but |p|^2 is not
  ExpectAllFail(points, "overflow");
}

TEST(SphereFitBadInputTest, CollinearPoints) {
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < 20; ++i) {
    points.push_back(Eigen::Vector3d(900, 10, -30) +
                     0.37 * i * Eigen::Vector3d(1, 2, -2));
  }
  ExpectAllFail(points, "collinear");
  SphereFit fit;
  const Status status = FitSphereFixedRadius(
      points, 5.0, Eigen::Vector3d(900, 10, -20), SphereFitOptions(), &fit);
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_TRUE(Contains(status, "collinear")) << status.message();
}

TEST(SphereFitBadInputTest, CoplanarPoints) {
  auto rng = Rng(11);
  std::uniform_real_distribution<double> uniform(-20.0, 20.0);
  const Eigen::Vector3d normal = Eigen::Vector3d(1, -1, 3).normalized();
  const Eigen::Vector3d u = normal.unitOrthogonal();
  const Eigen::Vector3d v = normal.cross(u);
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < 50; ++i) {
    points.push_back(Eigen::Vector3d(-700, 650, 250) + uniform(rng) * u +
                     uniform(rng) * v);
  }
  ExpectAllFail(points, "coplanar");
  // Exactly on a plane and four points on a square.
  ExpectAllFail({{0, 0, 5}, {1, 0, 5}, {1, 1, 5}, {0, 1, 5}}, "coplanar");
}

TEST(SphereFitBadInputTest, NonPositiveFixedRadius) {
  const auto points = GoodPoints();
  for (double radius : {0.0, -10.0, std::numeric_limits<double>::quiet_NaN(),
                        std::numeric_limits<double>::infinity()}) {
    SphereFit fit;
    Status status =
        FitSphereFixedRadius(points, radius, SphereFitOptions(), &fit);
    EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
    EXPECT_TRUE(Contains(status, "radius must be positive and finite"))
        << status.message();
    status = FitSphereFixedRadius(points, radius, points[0], SphereFitOptions(),
                                  &fit);
    EXPECT_TRUE(Contains(status, "radius must be positive and finite"))
        << status.message();
    EXPECT_EQ(fit.radius, -1.0);
  }
}

TEST(SphereFitBadInputTest, NonFiniteInitialCentre) {
  SphereFit fit;
  const Status status = FitSphereFixedRadius(
      GoodPoints(), 10.0,
      Eigen::Vector3d(0, std::numeric_limits<double>::quiet_NaN(), 0),
      SphereFitOptions(), &fit);
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_TRUE(Contains(status, "initial centre is not finite"))
      << status.message();
}

TEST(SphereFitBadInputTest, InvalidOptions) {
  std::string error;
  EXPECT_TRUE(SphereFitOptions().IsValid(&error)) << error;
  EXPECT_TRUE(SphereFitOptions().IsValid(nullptr));

  SphereFitOptions options;
  options.max_iterations = 0;
  EXPECT_FALSE(options.IsValid(&error));
  EXPECT_NE(error.find("max_iterations"), std::string::npos) << error;
  SphereFit fit;
  Status status = FitSphere(GoodPoints(), options, &fit);
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_TRUE(Contains(status, "invalid options: max_iterations"))
      << status.message();
  status = FitSphereFixedRadius(GoodPoints(), 10.0, options, &fit);
  EXPECT_TRUE(Contains(status, "invalid options")) << status.message();

  for (double tolerance :
       {0.0, -1e-12, 1.0, std::numeric_limits<double>::quiet_NaN(),
        std::numeric_limits<double>::infinity()}) {
    options = SphereFitOptions();
    options.parameter_tolerance = tolerance;
    EXPECT_FALSE(options.IsValid(&error)) << tolerance;
    EXPECT_NE(error.find("parameter_tolerance"), std::string::npos) << error;
    EXPECT_FALSE(options.IsValid(nullptr));
  }
  EXPECT_EQ(fit.radius, -1.0);
}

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

// RefineSphere from a nearby sphere (a warm start, as the hybrid solver's
// consecutive trial frames give) reaches FitSphere's minimum: the same
// convergence test, so both are within the rounding of the step tolerance
// (64 epsilon of the coordinates); the fit's own scatter on noisy data is
// ~1e-13 mm here, so 1e-11 mm separates a different minimum from rounding.
TEST(SphereFitTest, RefineFromAWarmStartReachesTheSameMinimum) {
  constexpr double kSameMinimumTol = 1e-11;  // mm
  auto rng = Rng(31);
  for (const double sigma : {0.0, 0.002}) {
    const Eigen::Vector3d center(250.0, -120.0, -380.0);
    const auto points = CapPoints(rng, center, 30.0, Eigen::Vector3d(0, 1, 2),
                                  kPi / 2, 384, sigma);
    SphereFit cold;
    ASSERT_TRUE(FitSphere(points, SphereFitOptions(), &cold).ok());
    SphereFit warm;
    warm.center = cold.center + Eigen::Vector3d(3e-4, -2e-4, 1e-4);
    warm.radius = cold.radius + 2e-4;
    const Status status =
        RefineSphere(points.data(), points.size(), SphereFitOptions(), &warm);
    ASSERT_TRUE(status.ok()) << status.message();
    EXPECT_TRUE(warm.converged);
    EXPECT_LE(warm.iterations, 3);
    EXPECT_LT(warm.rms, 0.0) << "not computed";
    EXPECT_LE((warm.center - cold.center).cwiseAbs().maxCoeff(),
              kSameMinimumTol);
    EXPECT_NEAR(warm.radius, cold.radius, kSameMinimumTol);
  }
  // Not a sphere to start from, too few points: refused.
  const auto points = CapPoints(rng, Eigen::Vector3d::Zero(), 10.0,
                                Eigen::Vector3d(1, 0, 0), kPi, 10);
  SphereFit bad;
  EXPECT_EQ(RefineSphere(points.data(), points.size(), SphereFitOptions(), &bad)
                .code(),
            StatusCode::kInvalidArgument);
  bad.radius = 10.0;
  EXPECT_EQ(RefineSphere(points.data(), 3, SphereFitOptions(), &bad).code(),
            StatusCode::kInvalidArgument);
}

// The coordinate-array overload runs the same iteration four points at a
// time: only the order of its sums differs, so it agrees with the point
// overload to the rounding of the step tolerance (the same 1e-11 mm as
// above), for counts that are and are not multiples of 4, and refuses the
// same inputs.
TEST(SphereFitTest, RefineOnCoordinateArraysAgreesWithRefineOnPoints) {
  constexpr double kSameMinimumTol = 1e-11;  // mm
  auto rng = Rng(47);
  const Eigen::Vector3d center(250.0, -120.0, -380.0);
  for (const int count : {4, 7, 384, 385, 1027}) {
    const auto points = CapPoints(rng, center, 30.0, Eigen::Vector3d(0, 1, 2),
                                  kPi / 2, count, 0.002);
    std::vector<double> x, y, z;
    for (const Eigen::Vector3d& q : points) {
      x.push_back(q(0));
      y.push_back(q(1));
      z.push_back(q(2));
    }
    SphereFit start;
    start.center = center + Eigen::Vector3d(3e-4, -2e-4, 1e-4);
    start.radius = 30.0 + 2e-4;
    SphereFit on_points = start;
    SphereFit on_arrays = start;
    const Status a = RefineSphere(points.data(), points.size(),
                                  SphereFitOptions(), &on_points);
    const Status b = RefineSphere(x.data(), y.data(), z.data(), x.size(),
                                  SphereFitOptions(), &on_arrays);
    ASSERT_EQ(a.ok(), b.ok())
        << count << ": " << a.message() << " / " << b.message();
    if (!a.ok()) continue;  // 4 points on a cap: may be singular either way
    EXPECT_TRUE(on_arrays.converged) << count;
    EXPECT_LE((on_arrays.center - on_points.center).cwiseAbs().maxCoeff(),
              kSameMinimumTol)
        << count;
    EXPECT_NEAR(on_arrays.radius, on_points.radius, kSameMinimumTol) << count;
  }
  SphereFit bad;
  bad.radius = 10.0;
  const double coordinate[3] = {1.0, 2.0, 3.0};
  EXPECT_EQ(RefineSphere(coordinate, coordinate, coordinate, 3,
                         SphereFitOptions(), &bad)
                .code(),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(
      RefineSphere(nullptr, coordinate, coordinate, 8, SphereFitOptions(), &bad)
          .code(),
      StatusCode::kInvalidArgument);
}

TEST(SphereFitTest, SuccessfulFitsDoNotAllocate) {
  auto rng = Rng(9);
  const Eigen::Vector3d center(250.0, 250.0, -250.0);
  const auto points = CapPoints(rng, center, 8.0, Eigen::Vector3d(1, 0, 1),
                                kPi / 2, 500, 0.002);
  const SphereFitOptions options;
  SphereFit fit;
  SphereFit fixed;
  SphereFit algebraic;
  g_allocations = 0;
  g_count_allocations = true;
  const bool ok =
      FitSphere(points, options, &fit).ok() &&
      FitSphereFixedRadius(points, 8.0, options, &fixed).ok() &&
      FitSphereFixedRadius(points, 8.0, center, options, &fixed).ok() &&
      AlgebraicSphereFit(points, &algebraic).ok();
  SphereFit warm = fit;
  const bool warm_ok =
      RefineSphere(points.data(), points.size(), options, &warm).ok();
  g_count_allocations = false;
  EXPECT_TRUE(ok);
  EXPECT_TRUE(warm_ok);
  EXPECT_EQ(g_allocations, 0u);
  EXPECT_NE(fit.BriefReport().find(", converged"), std::string::npos)
      << fit.BriefReport();
}

}  // namespace
}  // namespace probecal
