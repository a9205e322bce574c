#include "probecal/simulation/simulate.h"

#include <Eigen/LU>
#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "probecal/core/probe_model.h"

namespace probecal {
namespace sim {
namespace {

constexpr double kPi = 3.14159265358979323846;

bool Fail(std::string* error, const std::string& message) {
  if (error != nullptr) *error = message;
  return false;
}

bool IsNonNegative(double x) { return std::isfinite(x) && x >= 0.0; }

// The shortest text that reads back to the same double ("0.05", not
// "0.050000000000000003").
std::string Str(double x) {
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof(buffer), x);
  return std::string(buffer, result.ptr);
}

// Re((x + i y)^m): the sectoral harmonic of the lobing model (simulate.h).
double Sectoral(double x, double y, int m) {
  double re = 1.0;
  double im = 0.0;
  for (int i = 0; i < m; ++i) {
    const double next_re = re * x - im * y;
    im = re * y + im * x;
    re = next_re;
  }
  return re;
}

// Nominal normal and scan direction of point j of circle `circle`
// (simulate.h ScanPlan: counterclockwise about the circle's axis).
void NominalPoint(const ScanPlan& plan, int circle, int j, Eigen::Vector3d* n,
                  Eigen::Vector3d* t) {
  const double q = 2.0 * kPi * j / plan.points_per_circle;
  const double cq = std::cos(q);
  const double sq = std::sin(q);
  int latitude = circle;
  if (plan.great_circles) {
    if (circle < 3) {
      // (u, v) = (Y, Z), (Z, X), (X, Y) for the axes X, Y, Z.
      const int iu = (circle + 1) % 3;
      const int iv = (circle + 2) % 3;
      n->setZero();
      t->setZero();
      (*n)(iu) = cq;
      (*n)(iv) = sq;
      (*t)(iu) = -sq;
      (*t)(iv) = cq;
      return;
    }
    latitude -= 3;
  }
  const double e = plan.latitude_elevations_deg[latitude] * kPi / 180.0;
  const double ce = std::cos(e);
  *n = Eigen::Vector3d(ce * cq, ce * sq, std::sin(e));
  *t = Eigen::Vector3d(-sq, cq, 0.0);
}

// Whether `a` is finite and invertible (Truth::IsValid); `what` names it.
bool CheckMatrix(const Eigen::Matrix3d& a, const std::string& what,
                 std::string* error) {
  if (!a.allFinite()) return Fail(error, what + " must be finite");
  const double scale = a.col(0).norm() * a.col(1).norm() * a.col(2).norm();
  const double det = a.determinant();
  if (!(std::abs(det) > Truth::kMinRelativeDeterminant * scale)) {
    return Fail(error, what + " must be invertible: det = " + Str(det) +
                           " against column lengths' product " + Str(scale));
  }
  return true;
}

// The probe reading p with A p + Q m(p) = D: Newton's method from A^-1 D
// (the linear reading), the Jacobian A + Q dm/dp. False when it does not
// converge to a relative residual of kTolerance in kMaxIterations.
bool ReadingOf(const Eigen::Matrix3d& a, const Eigen::Matrix3d& a_inverse,
               const Eigen::Matrix<double, 3, 6>& q, const Eigen::Vector3d& d,
               Eigen::Vector3d* p) {
  constexpr int kMaxIterations = 50;
  constexpr double kTolerance = 1e-15;
  Eigen::Vector3d x = a_inverse * d;
  for (int i = 0; i < kMaxIterations; ++i) {
    const Eigen::Vector3d r = a * x + q * core::QuadraticTermsOf<double>(x) - d;
    if (r.norm() <= kTolerance * d.norm()) {
      *p = x;
      return true;
    }
    Eigen::Matrix<double, 6, 3> dm;  // d m(p) / dp
    dm << 2 * x(0), 0, 0,  //
        0, 2 * x(1), 0,    //
        0, 0, 2 * x(2),    //
        x(1), x(0), 0,     //
        x(2), 0, x(0),     //
        0, x(2), x(1);
    const Eigen::Matrix3d jacobian = a + q * dm;
    x -= jacobian.partialPivLu().solve(r);
    if (!x.allFinite()) return false;
  }
  return false;
}

Eigen::Matrix3d HeadRotation(double a_deg, double b_deg) {
  const double a = a_deg * kPi / 180.0;
  const double b = b_deg * kPi / 180.0;
  Eigen::Matrix3d rx, rz;
  rx << 1, 0, 0, 0, std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a);
  rz << std::cos(b), -std::sin(b), 0, std::sin(b), std::cos(b), 0, 0, 0, 1;
  return rz * rx;
}

}  // namespace

TruthFrame HeadFrame(const TruthFrame& home, double a_deg, double b_deg) {
  const Eigen::Matrix3d rotation = HeadRotation(a_deg, b_deg);
  TruthFrame frame = home;
  frame.machine_from_probe = rotation * home.machine_from_probe;
  frame.quadratic = rotation * home.quadratic;
  return frame;
}

TruthFrame Truth::FrameOf(int orientation) const {
  if (!frames.empty()) return frames[static_cast<std::size_t>(orientation)];
  TruthFrame frame;
  frame.machine_from_probe = machine_from_probe;
  frame.quadratic = quadratic;
  frame.tip_radius = tip_radius;
  return frame;
}

bool Truth::FramesDiffer() const {
  return std::any_of(frames.begin(), frames.end(), [&](const TruthFrame& f) {
    return f.machine_from_probe != frames[0].machine_from_probe ||
           f.quadratic != frames[0].quadratic;
  });
}

bool Truth::TipRadiiDiffer() const {
  return std::any_of(frames.begin(), frames.end(), [&](const TruthFrame& f) {
    return f.tip_radius != frames[0].tip_radius;
  });
}

double Random::Normal() {
  if (has_cached_normal_) {
    has_cached_normal_ = false;
    return cached_normal_;
  }
  const double u1 = UniformOpenZero();
  const double u2 = Uniform();
  const double rho = std::sqrt(-2.0 * std::log(u1));
  const double angle = 2.0 * kPi * u2;
  cached_normal_ = rho * std::sin(angle);
  has_cached_normal_ = true;
  return rho * std::cos(angle);
}

bool Truth::IsValid(std::string* error) const {
  if (!(std::isfinite(sphere_radius) && sphere_radius > 0.0)) {
    return Fail(error, "sphere_radius must be finite and > 0, got " +
                           Str(sphere_radius));
  }
  if (!sphere_center.allFinite()) {
    return Fail(error, "sphere_center must be finite");
  }
  if (!frames.empty() && frames.size() != offset_in_machine.size()) {
    return Fail(error, "frames needs one entry per head orientation (" +
                           std::to_string(offset_in_machine.size()) +
                           "), got " + std::to_string(frames.size()));
  }
  const int num_frames = frames.empty() ? 1 : static_cast<int>(frames.size());
  for (int k = 0; k < num_frames; ++k) {
    const TruthFrame frame = FrameOf(k);
    const std::string prefix =
        frames.empty() ? "" : "frames[" + std::to_string(k) + "].";
    if (!(std::isfinite(frame.tip_radius) && frame.tip_radius > 0.0)) {
      return Fail(error, prefix + "tip_radius must be finite and > 0, got " +
                             Str(frame.tip_radius));
    }
    if (!CheckMatrix(frame.machine_from_probe, prefix + "machine_from_probe",
                     error)) {
      return false;
    }
    if (!frame.quadratic.allFinite()) {
      return Fail(error, prefix + "quadratic must be finite");
    }
  }
  if (offset_in_machine.empty()) {
    return Fail(error,
                "offset_in_machine needs one entry per head orientation, "
                "at least the reference's (zero)");
  }
  if (offset_in_machine[0] != Eigen::Vector3d::Zero()) {
    return Fail(error,
                "offset_in_machine[0] is the reference orientation's and "
                "must be zero (docs/method.md M4)");
  }
  for (std::size_t k = 0; k < offset_in_machine.size(); ++k) {
    if (!offset_in_machine[k].allFinite()) {
      return Fail(error,
                  "offset_in_machine[" + std::to_string(k) + "] not finite");
    }
  }
  return true;
}

bool ScanPlan::IsValid(std::string* error) const {
  if (points_per_circle < 1) {
    return Fail(error, "points_per_circle must be >= 1, got " +
                           std::to_string(points_per_circle));
  }
  if (NumCircles() < 1) {
    return Fail(error,
                "no circle: enable great_circles or give "
                "latitude_elevations_deg");
  }
  for (const double e : latitude_elevations_deg) {
    if (!(std::isfinite(e) && std::abs(e) < 90.0)) {
      return Fail(
          error,
          "latitude elevations must be in (-90, 90) degrees, got " + Str(e));
    }
  }
  if (depths_mm.empty()) return Fail(error, "depths_mm is empty");
  for (const double d : depths_mm) {
    if (!(std::isfinite(d) && d > 0.0)) {
      return Fail(error, "depths must be finite and > 0 mm, got " + Str(d));
    }
  }
  if (!(IsNonNegative(friction_ratio) && friction_ratio <= 1.0)) {
    return Fail(error,
                "friction_ratio must be in [0, 1], got " + Str(friction_ratio));
  }
  if (!(stem_direction.allFinite() && stem_direction.norm() > 0.0)) {
    return Fail(error, "stem_direction must be finite and non-zero");
  }
  if (!(IsNonNegative(stem_half_angle_deg) && stem_half_angle_deg < 90.0)) {
    return Fail(error, "stem_half_angle_deg must be in [0, 90), got " +
                           Str(stem_half_angle_deg));
  }
  const Eigen::Vector3d& c = compliance_in_probe;
  if (!(c.allFinite() && c.minCoeff() > 0.0)) {
    return Fail(error, "compliance_in_probe must be finite and > 0, got (" +
                           Str(c(0)) + ", " + Str(c(1)) + ", " + Str(c(2)) +
                           ")");
  }
  if (!(c.maxCoeff() <= kMaxComplianceRatio * c.minCoeff())) {
    return Fail(error,
                "compliance_in_probe: largest / smallest must be at "
                "most " +
                    Str(kMaxComplianceRatio) + ", got " +
                    Str(c.maxCoeff() / c.minCoeff()));
  }
  return true;
}

bool ErrorModel::IsValid(std::string* error) const {
  const std::pair<const char*, double> sigmas[] = {
      {"path_sigma_mm", path_sigma_mm},   {"touch_sigma_mm", touch_sigma_mm},
      {"scale_noise_mm", scale_noise_mm}, {"probe_noise_mm", probe_noise_mm},
      {"form_error_mm", form_error_mm},
  };
  for (const auto& [name, value] : sigmas) {
    if (!IsNonNegative(value)) {
      return Fail(error, std::string(name) + " must be finite and >= 0, got " +
                             Str(value));
    }
  }
  if (!std::isfinite(lobing_amplitude_mm)) {
    return Fail(error, "lobing_amplitude_mm must be finite");
  }
  if (lobing_order < 1 || lobing_order > kMaxLobingOrder) {
    return Fail(error, "lobing_order must be in 1.." +
                           std::to_string(kMaxLobingOrder) + ", got " +
                           std::to_string(lobing_order));
  }
  return true;
}

Status Simulate(const Truth& truth, const ScanPlan& plan,
                const ErrorModel& errors, Dataset* out) {
  if (out == nullptr) return Status::InvalidArgument("Simulate: null output");
  std::string error;
  if (!truth.IsValid(&error)) {
    return Status::InvalidArgument("Simulate: truth: " + error);
  }
  if (!plan.IsValid(&error)) {
    return Status::InvalidArgument("Simulate: scan plan: " + error);
  }
  if (!errors.IsValid(&error)) {
    return Status::InvalidArgument("Simulate: error model: " + error);
  }
  const double guard = ErrorModel::kSigmaGuard;
  double min_tip_radius = truth.FrameOf(0).tip_radius;
  for (const TruthFrame& frame : truth.frames) {
    min_tip_radius = std::min(min_tip_radius, frame.tip_radius);
  }
  for (const double d : plan.depths_mm) {
    if (!(d < min_tip_radius)) {
      return Status::InvalidArgument("Simulate: depth " + Str(d) +
                                     " mm is not below the tip radius " +
                                     Str(min_tip_radius) + " mm");
    }
    if (!(guard * errors.touch_sigma_mm < d)) {
      return Status::InvalidArgument(
          "Simulate: touch_sigma_mm " + Str(errors.touch_sigma_mm) +
          " too large for depth " + Str(d) + " mm (needs " + Str(guard) +
          " sigma < depth)");
    }
  }
  if (!(guard * errors.form_error_mm + std::abs(errors.lobing_amplitude_mm) <
        truth.sphere_radius)) {
    return Status::InvalidArgument(
        "Simulate: form error and lobing too large for the sphere radius "
        "(needs " +
        Str(guard) + " form_error_mm + |lobing_amplitude_mm| < sphere_radius)");
  }
  const std::int64_t num_orientations = truth.NumOrientations();
  const std::int64_t num_circles = plan.NumCircles();
  const std::int64_t num_depths =
      static_cast<std::int64_t>(plan.depths_mm.size());
  const std::int64_t n = plan.points_per_circle;
  // Multiply in steps, each bounded, so nothing overflows.
  std::int64_t nominal = n;
  for (const std::int64_t factor :
       {num_circles, num_depths, num_orientations}) {
    if (factor > kMaxSimulatedPoints / nominal) {
      nominal = kMaxSimulatedPoints + 1;
      break;
    }
    nominal *= factor;
  }
  if (nominal > kMaxSimulatedPoints) {
    return Status::InvalidArgument("Simulate: more than " +
                                   std::to_string(kMaxSimulatedPoints) +
                                   " points requested");
  }

  // Each orientation's frame, its inverse and whether it is non-linear.
  std::vector<TruthFrame> frames;
  std::vector<Eigen::Matrix3d> probe_from_machine_of;
  for (int k = 0; k < num_orientations; ++k) {
    frames.push_back(truth.FrameOf(k));
    probe_from_machine_of.emplace_back(
        frames.back().machine_from_probe.inverse());
  }
  const Eigen::Vector3d stem = plan.stem_direction.normalized();
  const bool has_stem = plan.stem_half_angle_deg > 0.0;
  const double cos_stem = std::cos(plan.stem_half_angle_deg * kPi / 180.0);
  const double big_r = truth.sphere_radius;
  const double f = plan.friction_ratio;
  const bool isotropic = plan.IsotropicCompliance();
  const Eigen::Vector3d& compliance = plan.compliance_in_probe;
  const double max_tilt_deg =
      std::acos(ScanPlan::kMinNormalFraction) * 180.0 / kPi;

  Random random(errors.seed);
  Dataset data;
  data.Reserve(static_cast<std::size_t>(nominal));
  int group = 0;
  for (int k = 0; k < num_orientations; ++k) {
    const Eigen::Vector3d& offset = truth.offset_in_machine[k];
    const TruthFrame& frame = frames[k];
    const Eigen::Matrix3d& machine_from_probe = frame.machine_from_probe;
    const Eigen::Matrix3d& probe_from_machine = probe_from_machine_of[k];
    const bool linear = frame.quadratic.isZero(0.0);
    for (int circle = 0; circle < num_circles; ++circle) {
      for (int di = 0; di < num_depths; ++di, ++group) {
        const double depth = plan.depths_mm[di];
        for (int j = 0; j < n; ++j) {
          // The fixed draw order of simulate.h ErrorModel, for every nominal
          // point, blocked or not.
          const Eigen::Vector3d path_draw = random.Normal3();
          const double touch_draw = random.Normal();
          const double form_draw = random.Normal();
          const Eigen::Vector3d scale_draw = random.Normal3();
          const Eigen::Vector3d probe_draw = random.Normal3();

          Eigen::Vector3d normal, tangent;
          NominalPoint(plan, circle, j, &normal, &tangent);
          if (has_stem && normal.dot(stem) > cos_stem) continue;

          // Positioning error (docs/physics.md P3 reading 1): move the contact
          // point along the surface, then re-orthogonalise the direction.
          const Eigen::Vector3d g = errors.path_sigma_mm * path_draw;
          const Eigen::Vector3d shift = g - g.dot(normal) * normal;
          normal = (normal + shift / big_r).normalized();
          tangent = (tangent - tangent.dot(normal) * normal).normalized();
          const double d = depth + errors.touch_sigma_mm * touch_draw;
          if (!(d > 0.0)) {  // Beyond the 8-sigma guard: about never.
            return Status::InvalidArgument(
                "Simulate: a drawn touch depth is not positive; reduce "
                "touch_sigma_mm");
          }

          // Surface: form error and lobing (measurement noise, P3 reading 2).
          const double local_r =
              big_r + errors.form_error_mm * form_draw +
              errors.lobing_amplitude_mm *
                  Sectoral(normal.x(), normal.y(), errors.lobing_order);

          // Geometry (simulate.h top): x = s + A p + offset[k] exactly.
          const Eigen::Vector3d tip =
              truth.sphere_center + (local_r + frame.tip_radius) * normal;
          Eigen::Vector3d deflection;
          if (isotropic) {
            // The model before anisotropy, expression unchanged: same bits.
            deflection = d * (normal - f * tangent);
          } else {
            // D = d M F / (n . M F), M = A C A^-1 (simulate.h top).
            const Eigen::Vector3d force = normal - f * tangent;
            const Eigen::Vector3d direction =
                machine_from_probe *
                compliance.cwiseProduct(probe_from_machine * force);
            const double along = normal.dot(direction);
            if (!(along > ScanPlan::kMinNormalFraction * direction.norm())) {
              return Status::InvalidArgument(
                  "Simulate: compliance_in_probe and friction_ratio tilt the "
                  "deflection of point " +
                  std::to_string(j) + " of group " + std::to_string(group) +
                  " more than " + Str(std::round(max_tilt_deg * 10) / 10) +
                  " degrees off the surface normal (|D| > " +
                  Str(1.0 / ScanPlan::kMinNormalFraction) +
                  " d); reduce the anisotropy or the friction");
            }
            deflection = (d / along) * direction;
          }
          Eigen::Vector3d reading = probe_from_machine * deflection;
          if (!linear && !ReadingOf(machine_from_probe, probe_from_machine,
                                    frame.quadratic, deflection, &reading)) {
            return Status::InvalidArgument(
                "Simulate: quadratic terms too large: no probe reading near "
                "A^-1 D solves A p + Q m(p) = D for point " +
                std::to_string(j) + " of group " + std::to_string(group));
          }
          const Eigen::Vector3d p = reading + errors.probe_noise_mm * probe_draw;
          const Eigen::Vector3d s =
              tip - deflection - offset + errors.scale_noise_mm * scale_draw;
          data.Add(s, p, group, k);
        }
      }
    }
  }
  *out = std::move(data);
  return Status::Ok();
}

Truth PaperTruth() {
  const Eigen::Vector3d x =
      Eigen::Vector3d(0.998062, 0.019898, 0.058962).normalized();
  const Eigen::Vector3d y_printed(-0.017928, 0.999269, -0.033759);
  const Eigen::Vector3d y =
      (y_printed - y_printed.dot(x) * x).normalized();  // Gram-Schmidt
  const Eigen::Vector3d z(x.y() * y.z() - x.z() * y.y(),
                          x.z() * y.x() - x.x() * y.z(),
                          x.x() * y.y() - x.y() * y.x());
  Truth truth;
  truth.sphere_radius = 25.0;
  truth.tip_radius = 5.0;
  truth.sphere_center.setZero();
  truth.machine_from_probe.col(0) = x;
  truth.machine_from_probe.col(1) = y;
  truth.machine_from_probe.col(2) = z;
  truth.offset_in_machine = {Eigen::Vector3d::Zero()};
  return truth;
}

ScanPlan PaperPlan() {
  ScanPlan plan;
  plan.points_per_circle = 128;
  plan.great_circles = true;
  plan.latitude_elevations_deg.clear();
  plan.depths_mm = {0.05};
  plan.friction_ratio = 0.0;
  plan.stem_half_angle_deg = 0.0;
  return plan;
}

ScanPlan ObservablePlan() {
  ScanPlan plan;
  plan.points_per_circle = 36;
  plan.great_circles = true;
  plan.latitude_elevations_deg = {30.0, 60.0};
  plan.depths_mm = {0.05, 0.3};
  plan.friction_ratio = 0.2;
  plan.stem_half_angle_deg = 0.0;
  return plan;
}

ErrorModel PaperErrors(int experiment, bool measurement_noise_reading,
                       std::uint64_t seed) {
  ErrorModel errors;
  errors.seed = seed;
  if (experiment < 1 || experiment > 4) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    errors.path_sigma_mm = errors.touch_sigma_mm = nan;
    errors.scale_noise_mm = errors.probe_noise_mm = errors.form_error_mm = nan;
    return errors;
  }
  constexpr double kPaperSigma = 0.002;  // 2.0 um, one standard deviation
  const double machine = experiment >= 2 ? kPaperSigma : 0.0;
  const double probe = experiment >= 3 ? kPaperSigma : 0.0;
  const double sphere = experiment >= 4 ? kPaperSigma : 0.0;
  if (measurement_noise_reading) {
    errors.scale_noise_mm = machine;
    errors.probe_noise_mm = probe;
  } else {
    errors.path_sigma_mm = machine;
    errors.touch_sigma_mm = probe;
  }
  errors.form_error_mm = sphere;  // Form error is noise in either reading.
  return errors;
}

}  // namespace sim
}  // namespace probecal
