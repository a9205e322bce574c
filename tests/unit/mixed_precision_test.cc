// The mixed-precision path (probecal/core/apply.h corrections, c_api.h
// probecal_*_mixed): a float calibration with double scale readings, against
// the double calibration applied in long double. Checks the error bound of
// c_api.h's rounding analysis on every reading, that the C API gives the C++
// results bit for bit, and measures the all-float path at 500-2000 mm (its
// error there is what the mixed path exists for).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "probecal/core/apply.h"
#include "probecal/core/c_api.h"

namespace probecal::core {
namespace {

using Vector3L = Eigen::Matrix<long double, 3, 1>;
using Matrix3L = Eigen::Matrix<long double, 3, 3>;

constexpr double kU = 0x1p-24;   // float unit roundoff
constexpr double kUd = 0x1p-53;  // double unit roundoff

// A linear probe matrix with gains near 1, cross terms of a few percent and
// decimals no float holds; r = 2.5 mm; orientation 1 offset near 300 mm (the
// largest head offsets of articulating heads).
struct Calibrations {
  ProbeCalibration<double> cal_d;
  ProbeCalibration<float> cal_f;
  probecal_calibration_f c_f;

  // own_frames: orientation 1 with its own matrix and tip radius, and both
  // with second-order terms Q of up to 2.5 um at 0.5 mm (a non-linear probe
  // on an articulating head).
  explicit Calibrations(bool own_frames = false) {
    cal_d.SetIdentity();
    Matrix3<double> a;
    a << 0.9987654321, -0.0123456789, 0.0345678901, 0.0213141516, 1.0031415926,
        -0.0271828182, -0.0314159265, 0.0161803398, 0.9976543210;
    cal_d.SetSharedFrame(a, 2.5000123);
    cal_d.num_orientations = 2;
    cal_d.offset_in_machine[1] =
        StoredVector3<double>(123.4567891, -287.6543219, 299.9876543);
    cal_f.SetIdentity();
    cal_f.SetSharedFrame(a.cast<float>(), static_cast<float>(2.5000123));
    cal_f.num_orientations = 2;
    cal_f.offset_in_machine[1] = cal_d.offset_in_machine[1].cast<float>();
    probecal_calibration_init_f(&c_f);
    if (own_frames) {
      Matrix3<double> a1;  // about 90 degrees about z, gains near 1
      a1 << 0.0123456789, -1.0012345678, 0.0234567891, 0.9976543219,
          0.0187654321, -0.0312345678, -0.0271234567, 0.0298765432,
          1.0023456789;
      cal_d.machine_from_probe[1] = a1;
      cal_d.tip_radius[1] = 1.4999876;
      cal_d.has_quadratic = true;
      for (int k = 0; k < 2; ++k) {
        for (int i = 0; i < 3; ++i) {
          for (int j = 0; j < 6; ++j) {
            cal_d.quadratic[k](i, j) = 0.01 * std::sin(1.0 + 7 * k + 6 * i + j);
          }
        }
      }
      cal_f.machine_from_probe[1] = a1.cast<float>();
      cal_f.tip_radius[1] = static_cast<float>(cal_d.tip_radius[1]);
      cal_f.has_quadratic = true;
      c_f.flags = PROBECAL_CALIBRATION_PER_ORIENTATION_FRAME |
                  PROBECAL_CALIBRATION_QUADRATIC;
    }
    for (int k = 0; k < 2; ++k) {
      cal_f.quadratic[k] = cal_d.quadratic[k].cast<float>();
      for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) {
          c_f.machine_from_probe[k][3 * i + j] =
              cal_f.machine_from_probe[k](i, j);
        }
        for (int j = 0; j < 6; ++j) {
          c_f.quadratic[k][6 * i + j] = cal_f.quadratic[k](i, j);
        }
      }
      c_f.tip_radius[k] = cal_f.tip_radius[k];
    }
    for (int i = 0; i < 3; ++i) {
      c_f.offset_in_machine[1][i] = cal_f.offset_in_machine[1](i);
    }
    c_f.num_orientations = 2;
  }
};

struct Exact {
  Vector3L d, tip, surface;
};

Exact Reference(const ProbeCalibration<double>& cal, const Vector3<double>& s,
                const Vector3<float>& p, int k) {
  const Matrix3L a = cal.machine_from_probe[k].cast<long double>();
  Exact e;
  e.d = a * p.cast<long double>();
  if (cal.has_quadratic) {
    e.d += cal.quadratic[k].cast<long double>() *
           QuadraticTermsOf<long double>(p.cast<long double>());
  }
  e.tip = s.cast<long double>() + e.d;
  if (k > 0) e.tip += cal.offset_in_machine[k].cast<long double>();
  e.surface = e.tip - (static_cast<long double>(cal.tip_radius[k]) /
                       std::sqrt(e.d.squaredNorm())) *
                          e.d;
  return e;
}

// c_api.h's bounds, per coordinate: the tip correction's, and the surface
// correction's extra terms. Terms of order u^2 are covered by a factor
// 1 + 1e-3.
struct Bounds {
  Vector3<double> tip, surface;
};

Bounds MixedBounds(const ProbeCalibration<double>& cal, const Exact& e,
                   const Vector3<double>& s, const Vector3<float>& p, int k) {
  const Vector3<double> offset =
      k > 0 ? Vector3<double>(cal.offset_in_machine[k])
            : Vector3<double>::Zero();
  // c_api.h's S_i and K: with Q, S_i also counts 2 sum_j |q_ij m_j(p)|.
  Vector3<double> sum_ap =
      (Matrix3<double>(cal.machine_from_probe[k]).cwiseAbs() *
       p.cast<double>().cwiseAbs());
  if (cal.has_quadratic) {
    sum_ap += 2 * (QuadraticMatrix<double>(cal.quadratic[k]).cwiseAbs() *
                   QuadraticTermsOf<double>(p.cast<double>()).cwiseAbs());
  }
  const double factor = cal.has_quadratic ? 5 : 4;
  const Vector3<double> correction = (e.tip.cast<double>() - s).cwiseAbs();
  const Vector3<double> surface_correction =
      (e.surface.cast<double>() - s).cwiseAbs();
  const Vector3<double> n =
      (e.d / std::sqrt(e.d.squaredNorm())).cast<double>().cwiseAbs();
  const double d_norm = std::sqrt(static_cast<double>(e.d.squaredNorm()));
  const double e_norm = (factor * kU * sum_ap).norm();
  Bounds b;
  const Vector3<double> tip_correction =
      kU * (offset.cwiseAbs() + correction + factor * sum_ap);
  b.tip = (1 + 1e-3) * tip_correction +
          kUd * e.tip.cast<double>().cwiseAbs();
  b.surface = (1 + 1e-3) * (tip_correction + kU * surface_correction +
                            cal.tip_radius[k] * (6 * kU * n +
                                              Vector3<double>::Constant(
                                                  2 * e_norm / d_norm))) +
              kUd * e.surface.cast<double>().cwiseAbs();
  return b;
}

struct BandErrors {
  double tip_float = 0, tip_mixed = 0, surface_float = 0, surface_mixed = 0;
  double bound_use = 0;  // largest error / bound of the mixed path
  double bound = 0;      // largest |bound| (norm over x, y, z) of a reading
};

// 20000 readings with every machine coordinate in [0.9 L, L] (signs mixed),
// deflections |p_i| <= 0.5 mm with |p| >= 0.05 mm, half in orientation 1.
// (void: for gtest's ASSERTs.)
void MeasureBand(const Calibrations& setup, double length_mm, std::mt19937* rng,
                 BandErrors* errors) {
  std::uniform_real_distribution<double> coordinate(0.9 * length_mm,
                                                    length_mm);
  std::uniform_real_distribution<float> deflection(-0.5f, 0.5f);
  std::bernoulli_distribution negative(0.5);
  BandErrors& out = *errors;
  out = BandErrors();
  for (int i = 0; i < 20000; ++i) {
    Vector3<double> s;
    for (int j = 0; j < 3; ++j) {
      s(j) = (negative(*rng) ? -1 : 1) * coordinate(*rng);
    }
    Vector3<float> p;
    do {
      p = Vector3<float>(deflection(*rng), deflection(*rng), deflection(*rng));
    } while (p.norm() < 0.05f);
    const int k = i % 2;
    const Exact e = Reference(setup.cal_d, s, p, k);
    const Bounds b = MixedBounds(setup.cal_d, e, s, p, k);

    Vector3<double> tip, surface, tip_c, surface_c;
    ASSERT_EQ(setup.cal_f.TipCenterMixed(s, p, k, &tip), CoreStatus::kOk);
    ASSERT_EQ(setup.cal_f.SurfacePointMixed(s, p, k, 1e-3f, &surface),
              CoreStatus::kOk);
    ASSERT_EQ(probecal_tip_center_mixed(&setup.c_f, s.data(), p.data(), k,
                                        tip_c.data()),
              PROBECAL_OK);
    ASSERT_EQ(probecal_surface_point_mixed(&setup.c_f, s.data(), p.data(), k,
                                           1e-3f, surface_c.data(), nullptr),
              PROBECAL_OK);
    ASSERT_EQ(tip_c, tip);
    ASSERT_EQ(surface_c, surface);
    const Vector3<double> tip_error =
        (tip.cast<long double>() - e.tip).cast<double>();
    const Vector3<double> surface_error =
        (surface.cast<long double>() - e.surface).cast<double>();
    for (int j = 0; j < 3; ++j) {
      ASSERT_LE(std::abs(tip_error(j)), b.tip(j)) << "reading " << i;
      ASSERT_LE(std::abs(surface_error(j)), b.surface(j)) << "reading " << i;
      out.bound_use = std::max(out.bound_use,
                               std::max(std::abs(tip_error(j)) / b.tip(j),
                                        std::abs(surface_error(j)) /
                                            b.surface(j)));
    }
    out.bound = std::max(out.bound, std::max(b.tip.norm(), b.surface.norm()));
    out.tip_mixed = std::max(out.tip_mixed, tip_error.norm());
    out.surface_mixed = std::max(out.surface_mixed, surface_error.norm());

    Vector3<float> tip_f, surface_f;
    const Vector3<float> s_f = s.cast<float>();
    ASSERT_EQ(setup.cal_f.TipCenter(s_f, p, k, &tip_f), CoreStatus::kOk);
    ASSERT_EQ(setup.cal_f.SurfacePoint(s_f, p, k, 1e-3f, &surface_f),
              CoreStatus::kOk);
    out.tip_float = std::max(
        out.tip_float,
        static_cast<double>((tip_f.cast<long double>() - e.tip).norm()));
    out.surface_float =
        std::max(out.surface_float,
                 static_cast<double>(
                     (surface_f.cast<long double>() - e.surface).norm()));
  }
}

TEST(MixedPrecisionTest, WithinTheRoundingBoundAt500To2000Millimetres) {
  const Calibrations setup;
  std::mt19937 rng(20261217);
  for (const double length : {500.0, 1000.0, 2000.0}) {
    BandErrors e;
    MeasureBand(setup, length, &rng, &e);
    if (HasFatalFailure()) return;
    std::printf(
        "%6.0f mm: tip float %.4f mixed %.4f um, surface float %.4f mixed "
        "%.4f um; mixed error / bound <= %.2f, |bound| <= %.4f um\n",
        length, 1e3 * e.tip_float, 1e3 * e.tip_mixed, 1e3 * e.surface_float,
        1e3 * e.surface_mixed, e.bound_use, 1e3 * e.bound);
    // The mixed path is fit for 0.1 um work at any machine coordinate: its
    // bound (dominated by the offsets, up to 300 mm here) stays below that.
    EXPECT_LT(e.bound, 0.1e-3);
    // The bound is not vacuous: some reading uses a tenth of it.
    EXPECT_GT(e.bound_use, 0.1);
    if (length == 2000.0) {
      // The all-float path at 2000 mm: the scale reading alone rounds by up
      // to half a float ulp, 2^-24 2048 mm = 0.061 um a coordinate, and each
      // addition as much again; over 20000 readings the largest error
      // exceeds 0.1 um and the mixed path's bound (the seed is fixed: this
      // is a measurement, not a statistical check).
      EXPECT_GT(e.tip_float, 0.1e-3);
      EXPECT_GT(e.surface_float, 0.1e-3);
      EXPECT_GT(e.tip_float, e.bound);
    }
  }
}

// The same bound for a frame per orientation with second-order terms, at
// 1000 mm.
TEST(MixedPrecisionTest, OwnFramesAndQuadraticTermsWithinTheRoundingBound) {
  const Calibrations setup(/*own_frames=*/true);
  std::mt19937 rng(20261218);
  BandErrors e;
  MeasureBand(setup, 1000.0, &rng, &e);
  if (HasFatalFailure()) return;
  std::printf("1000 mm, own frames and Q: mixed error / bound <= %.2f, "
              "|bound| <= %.4f um\n",
              e.bound_use, 1e3 * e.bound);
  EXPECT_LT(e.bound, 0.1e-3);
  EXPECT_GT(e.bound_use, 0.1);
}

// The corrections are the parts the mixed results add to the scale reading,
// and the C API's are the C++ ones.
TEST(MixedPrecisionTest, CorrectionsAreWhatTheMixedResultsAdd) {
  for (const bool own_frames : {false, true}) {
    const Calibrations setup(own_frames);
    const Vector3<double> s(1234.5678, -987.6543, 1999.9999);
    const Vector3<float> p(0.31f, -0.12f, 0.05f);
    for (int k = 0; k < 2; ++k) {
      Vector3<float> tip_c, surface_c, tip_c2;
      ASSERT_EQ(setup.cal_f.TipCorrection(p, k, &tip_c), CoreStatus::kOk);
      ASSERT_EQ(setup.cal_f.SurfaceCorrection(p, k, 1e-3f, &surface_c, &tip_c2),
                CoreStatus::kOk);
      EXPECT_EQ(tip_c, tip_c2);
      Vector3<double> tip, surface;
      ASSERT_EQ(setup.cal_f.SurfacePointMixed(s, p, k, 1e-3f, &surface, &tip),
                CoreStatus::kOk);
      EXPECT_EQ(tip, s + tip_c.cast<double>());
      EXPECT_EQ(surface, s + surface_c.cast<double>());
      float c[3], sc[3];
      ASSERT_EQ(probecal_tip_correction_f(&setup.c_f, p.data(), k, c),
                PROBECAL_OK);
      ASSERT_EQ(
          probecal_surface_correction_f(&setup.c_f, p.data(), k, 1e-3f, sc),
          PROBECAL_OK);
      for (int i = 0; i < 3; ++i) {
        EXPECT_EQ(c[i], tip_c(i));
        EXPECT_EQ(sc[i], surface_c(i));
      }
    }
  }
}

}  // namespace
}  // namespace probecal::core
