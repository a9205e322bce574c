// Simulated scans of a reference sphere (docs/method.md M1, M4, M5, M8).
//
// The truth (sphere, probe frame, tip, head offsets), the scan plan and the
// error model are kept apart (COLMAP scene/synthetic.h), and the error model
// keeps the two readings of docs/physics.md P3 apart:
//   positioning error  the contact point and the touch depth differ from the
//                      plan, but the readings record where things really are:
//                      the data stay exactly consistent with the model;
//   measurement noise  the readings are off, or the sphere is not a sphere:
//                      residual noise, docs/physics.md P2 applies.
//
// Geometry of one point (the surface pushes the tip outward, core/types.h):
// nominal outward unit normal n, scan direction t (unit tangent), depth d,
//   tip centre       x = c + (R(n) + r) n       R(n): radius with form/lobing
//   contact force    F = n - f t                f = friction_ratio (direction)
//   deflection       D = d M F / (n . M F),     M = A C A^-1
//   probe reading    p solves A p + Q m(p) = D  (+ probe noise)
//   scale reading    s = x - D - offset[k]  (+ scale noise)
// so that x = s + A p + Q m(p) + offset[k] (docs/method.md M1, M4), with
// m(p) = (px^2, py^2, pz^2, px py, px pz, py pz) (core::QuadraticTermsOf) and
// Q the probe's second-order terms (zero for a linear probe: p = A^-1 D).
// Positioning error changes n (t is then re-orthogonalised) and d before this.
//
// Per orientation: orientation k may have a frame of its own (A_k, Q_k and
// tip radius r_k, Truth::FrameOf): an articulating head's angle rotates the
// probe frame (HeadFrame), a star stylus has per tip a ball, an offset and a
// matrix. The tip centre of orientation k is then c + (R(n) + r_k) n and its
// reading is mapped by A_k and Q_k.
//
// Stiffness anisotropy: C = diag(compliance_in_probe). The probe deflects by
// C times the force expressed in probe coordinates (A^-1 F), so M has the
// probe's axes (the columns of A) as eigenvectors and the compliances as
// eigenvalues; for A = rotation x diagonal gains, M = Q C Q^T with Q the unit
// axes (symmetric, a compliance in the physical sense). The scale of C does
// not matter: D is normalised so that its normal part n . D is the depth d
// (the touch depth is what the machine controls). The tip centre stays on
// the sphere whatever C; only the split of x between s and A p changes. With
// C isotropic (all three equal, e.g. the default 1, 1, 1) D = d (n - f t) is
// computed by exactly the expression used before anisotropy existed: the same
// bits. An anisotropic C tilts D off the normal even without friction
// (docs/physics.md P1: one of the things that make the orientation observable).
//
// Reproducibility: every draw comes from one std::mt19937_64 (its output is
// fixed by the C++ standard) through Random below, not std::*_distribution
// (whose algorithms differ between standard libraries). The same seed gives
// the same random stream everywhere; the simulated values then agree to the
// last bit on one platform and compiler, and to an ulp or so across them
// (libm's log/sin/cos and FMA contraction are not specified to the bit).
#ifndef PROBECAL_SIMULATION_SIMULATE_H_
#define PROBECAL_SIMULATION_SIMULATE_H_

#include <Eigen/Core>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "probecal/dataset.h"
#include "probecal/status.h"

namespace probecal {
namespace sim {

// Portable random draws from the raw 64-bit output of std::mt19937_64.
class Random {
 public:
  explicit Random(std::uint64_t seed) : engine_(seed) {}

  std::uint64_t Bits() { return engine_(); }
  // The top 53 bits as a double: exact, uniform on [0, 1).
  static double UniformFromBits(std::uint64_t bits) {
    return static_cast<double>(bits >> 11) * 0x1p-53;
  }
  // Uniform on [0, 1) and on (0, 1] (the latter safe for log).
  double Uniform() { return UniformFromBits(Bits()); }
  double UniformOpenZero() { return 1.0 - Uniform(); }
  // Standard normal, Box-Muller: one pair per two raw draws, u1 from
  // UniformOpenZero, u2 from Uniform; the pair's sine half is kept for the
  // next call, so the stream depends only on the seed and the call count.
  double Normal();
  Eigen::Vector3d Normal3() {
    const double x = Normal();
    const double y = Normal();
    return Eigen::Vector3d(x, y, Normal());
  }

 private:
  std::mt19937_64 engine_;
  double cached_normal_ = 0.0;
  bool has_cached_normal_ = false;
};

// One orientation's probe frame and stylus tip (frames as core/types.h).
struct TruthFrame {
  Eigen::Matrix3d machine_from_probe = Eigen::Matrix3d::Identity();  // A
  Eigen::Matrix<double, 3, 6> quadratic =
      Eigen::Matrix<double, 3, 6>::Zero();  // Q, mm^-1
  double tip_radius = 5.0;                  // r, mm
};

// What the scan would show with perfect instruments. Frames as core/types.h.
struct Truth {
  double sphere_radius = 25.0;                              // R, mm (certified)
  Eigen::Vector3d sphere_center = Eigen::Vector3d::Zero();  // c, machine
  // A: columns are the probe's X, Y, Z axes in machine coordinates; any
  // invertible matrix (rotation plus gains, docs/method.md M2).
  Eigen::Matrix3d machine_from_probe = Eigen::Matrix3d::Identity();
  double tip_radius = 5.0;  // r, mm
  // The probe's second-order terms Q (3x6, mm^-1, columns in the order of
  // m(p)); zero: a linear probe.
  Eigen::Matrix<double, 3, 6> quadratic = Eigen::Matrix<double, 3, 6>::Zero();
  // One per head orientation (docs/method.md M4); [0], the reference, is zero.
  std::vector<Eigen::Vector3d> offset_in_machine = {Eigen::Vector3d::Zero()};
  // Empty: every orientation has the frame above (machine_from_probe,
  // quadratic, tip_radius). Else one frame per orientation (the fields above
  // are then unused).
  std::vector<TruthFrame> frames;

  int NumOrientations() const {
    return static_cast<int>(offset_in_machine.size());
  }
  // Orientation k's frame: frames[k], or the shared one.
  TruthFrame FrameOf(int orientation) const;
  // Whether the orientations' frames differ (their matrices or Q), and
  // whether their tip radii do.
  bool FramesDiffer() const;
  bool TipRadiiDiffer() const;
  // Radii positive, everything finite, every A invertible (|det A| above
  // kMinRelativeDeterminant times the product of its column lengths), at
  // least one orientation, offset [0] exactly zero, `frames` empty or one per
  // orientation.
  bool IsValid(std::string* error) const;

  static constexpr double kMinRelativeDeterminant = 1e-9;
};

// An articulating head's frame at angles (a, b), degrees: the head turns the
// probe about the machine's X axis by a, then about Z by b, so
// A(a, b) = Rz(b) Rx(a) A_home; Q turns with it, Q(a, b) = Rz(b) Rx(a) Q_home.
TruthFrame HeadFrame(const TruthFrame& home, double a_deg, double b_deg);

// The nominal scan path. Circles, in this order: if `great_circles`, the
// great circles about the sphere's X, Y and Z axes (docs/method.md M5; the sphere's
// axes are the machine's), then one latitude circle per entry of
// `latitude_elevations_deg`, about Z at that elevation above the XY plane.
// Circle about unit axis a through orthonormal (u, v, a) = (Y, Z, X),
// (Z, X, Y), (X, Y, Z): n_j = cos(q_j) u + sin(q_j) v, q_j = 2 pi j / N,
// j = 0 .. N-1; a latitude circle has n_j = (cos e cos q_j, cos e sin q_j,
// sin e). Every circle is scanned counterclockwise about its axis (right-hand
// rule): t = a x n / |a x n|, a = Z for latitude circles.
//
// Groups: each circle at each depth and each orientation is its own group,
// numbered from 0 in the order orientation (outer), circle, depth (inner):
//   group = (orientation * NumCircles() + circle) * depths_mm.size() + depth.
// Within a group the points are in path order (j ascending). Orientation k > 0
// repeats the same path in the machine frame.
struct ScanPlan {
  int points_per_circle = 128;                  // N, >= 1, before stem blocking
  bool great_circles = true;                    // about X, Y, Z (docs/method.md M5)
  std::vector<double> latitude_elevations_deg;  // each in (-90, 90)
  std::vector<double> depths_mm = {0.05};       // touch depths d, > 0
  // Tangential force against the scan direction, as a fraction of the
  // normal force; with isotropic compliance, the tangential deflection as a
  // fraction of the depth (docs/physics.md P1: what makes the orientation
  // observable). In [0, 1].
  double friction_ratio = 0.0;
  // Points whose nominal outward normal makes an angle below the half angle
  // with the stem direction (unit length not required) are blocked and
  // skipped (docs/method.md M5). Half angle in [0, 90); 0 = no stem.
  Eigen::Vector3d stem_direction = Eigen::Vector3d(0.0, 0.0, -1.0);
  double stem_half_angle_deg = 0.0;
  // Compliance per probe axis (stiffness anisotropy, the model at the top of
  // this file): finite, > 0, largest / smallest at most kMaxComplianceRatio;
  // only the ratios matter. A property of the probe rather than of the path,
  // kept here beside friction as it shapes the deflection and is not a
  // calibrated quantity. Simulate rejects a combination with friction that
  // tilts a deflection more than acos(kMinNormalFraction) (84.3 degrees)
  // off the normal: |D| would exceed 10 d.
  Eigen::Vector3d compliance_in_probe = Eigen::Vector3d::Ones();
  static constexpr double kMaxComplianceRatio = 100.0;
  static constexpr double kMinNormalFraction = 0.1;

  int NumCircles() const {
    return (great_circles ? 3 : 0) +
           static_cast<int>(latitude_elevations_deg.size());
  }
  // All three compliances equal: D = d (n - f t) (the top of this file).
  bool IsotropicCompliance() const {
    return compliance_in_probe(0) == compliance_in_probe(1) &&
           compliance_in_probe(1) == compliance_in_probe(2);
  }
  // At least one circle and one depth, values finite and in range. Depth
  // below the tip radius is checked by Simulate (it needs the truth).
  bool IsValid(std::string* error) const;
};

// Errors, kept apart by docs/physics.md P3. Sigmas are one standard deviation of a
// Gaussian, mm, >= 0. Every nominal point (blocked ones too) consumes the same
// 11 normal draws in this order: path (3), touch (1), form (1), scale (3),
// probe (3), whatever the sigmas; so changing one sigma, the stem or the
// friction does not change the other errors of a seed (common random
// numbers, e.g. PaperErrors 2, 3, 4 share their draws).
struct ErrorModel {
  std::uint64_t seed = 1;

  // Positioning error (docs/physics.md P3 reading 1): the data stay exactly
  // consistent with the model.
  // The contact point moves along the surface: an isotropic 3D draw of this
  // sigma, projected on the tangent plane (2 components of this sigma).
  double path_sigma_mm = 0.0;
  // The touch depth deviates from nominal by this. Simulate requires
  // kSigmaGuard * touch_sigma_mm below the smallest depth.
  double touch_sigma_mm = 0.0;

  // Measurement noise (docs/physics.md P3 reading 2): what is reported is off.
  double scale_noise_mm = 0.0;  // per machine axis, added to s
  double probe_noise_mm = 0.0;  // per probe axis, added to p
  double form_error_mm = 0.0;   // per point radial deviation of the surface
  // Low-order lobing, a deterministic radial deviation:
  //   R(n) = R + a Re((n_x + i n_y)^m) = R + a cos^m(elevation) cos(m azimuth)
  // (a sectoral solid harmonic of degree m): a cos(m azimuth) on the equator
  // (the Z great circle), fading to 0 at the poles, smooth everywhere.
  double lobing_amplitude_mm = 0.0;  // a, any sign
  int lobing_order = 3;              // m in 1 .. kMaxLobingOrder
  static constexpr int kMaxLobingOrder = 1000;

  // Simulate also requires kSigmaGuard * form_error_mm + |a| below R, so
  // that no drawn depth or radius comes out non-positive (8 sigma: about
  // 1e-15 a point).
  static constexpr double kSigmaGuard = 8.0;

  bool IsValid(std::string* error) const;
};

// Nominal points (before blocking) a Simulate call may produce: 5.6 GB of
// Dataset.
inline constexpr std::int64_t kMaxSimulatedPoints = 100'000'000;

// Simulates the scan into `*out` (replaced). Validates the three inputs and
// their combination (depths below the tip radius, the guards above, at most
// kMaxSimulatedPoints); on failure returns InvalidArgument and leaves `*out`
// untouched. Points: NumOrientations * NumCircles * N * depths, less the
// blocked ones. Also rejected: an anisotropic deflection tilted beyond
// ScanPlan::kMinNormalFraction (checked per point, it needs the geometry),
// and second-order terms so large that A p + Q m(p) = D has no reading p
// near A^-1 D (Newton's method from there does not converge).
Status Simulate(const Truth& truth, const ScanPlan& plan,
                const ErrorModel& errors, Dataset* out);

// The paper's experiments (docs/method.md M8).
//
// R = 25, r = 5, centre 0, one orientation. The printed axes X = (0.998062,
// 0.019898, 0.058962), Y = (-0.017928, 0.999269, -0.033759) are not exactly
// orthonormal at 6 digits (|X| - 1 = 1.0e-7, |Y| - 1 = -1.9e-7, cos(X, Y) =
// -3.0e-7): A uses X / |X|, Y orthogonalised to X and normalised (it moves
// by 3e-7, below the print resolution), Z = X x Y.
Truth PaperTruth();
// Three great circles, 128 points each (384 in all), depth 0.05, no
// friction, no stem.
ScanPlan PaperPlan();
// A plan that determines every unknown of the linear model (docs/physics.md
// P1): the three great circles and latitude circles at 30 and 60 degrees,
// each at depths 0.05 and 0.3 mm, friction 0.2, 36 points a circle, no stem.
ScanPlan ObservablePlan();
// Experiment 1: no error; 2: 2.0 um machine error; 3: + 2.0 um probe error;
// 4: + 2.0 um sphere error. The paper says only "random": 2.0 um is taken as
// one standard deviation. measurement_noise_reading = false (positioning,
// docs/physics.md P3 reading 1): machine -> path_sigma, probe -> touch_sigma;
// true (P3 reading 2): machine -> scale_noise, probe -> probe_noise. The
// sphere error is form error in both readings: a surface that is not a
// sphere is measurement noise whatever the reading (docs/physics.md P3), so
// experiment 4 is never noise-free. An experiment outside 1..4 gives NaN
// sigmas, which ErrorModel::IsValid (and Simulate) reject.
ErrorModel PaperErrors(int experiment, bool measurement_noise_reading,
                       std::uint64_t seed);

}  // namespace sim
}  // namespace probecal

#endif  // PROBECAL_SIMULATION_SIMULATE_H_
