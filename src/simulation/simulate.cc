#include "probecal/simulation/simulate.h"

#include <Eigen/LU>
#include <charconv>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>
#include <utility>
#include <vector>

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

}  // namespace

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
  if (!(std::isfinite(tip_radius) && tip_radius > 0.0)) {
    return Fail(error,
                "tip_radius must be finite and > 0, got " + Str(tip_radius));
  }
  if (!sphere_center.allFinite()) {
    return Fail(error, "sphere_center must be finite");
  }
  if (!machine_from_probe.allFinite()) {
    return Fail(error, "machine_from_probe must be finite");
  }
  const Eigen::Matrix3d& a = machine_from_probe;
  const double scale = a.col(0).norm() * a.col(1).norm() * a.col(2).norm();
  const double det = a.determinant();
  if (!(std::abs(det) > kMinRelativeDeterminant * scale)) {
    return Fail(error,
                "machine_from_probe must be invertible: det = " + Str(det) +
                    " against column lengths' product " + Str(scale));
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
  for (const double d : plan.depths_mm) {
    if (!(d < truth.tip_radius)) {
      return Status::InvalidArgument("Simulate: depth " + Str(d) +
                                     " mm is not below the tip radius " +
                                     Str(truth.tip_radius) + " mm");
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

  const Eigen::Matrix3d probe_from_machine = truth.machine_from_probe.inverse();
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
              truth.sphere_center + (local_r + truth.tip_radius) * normal;
          Eigen::Vector3d deflection;
          if (isotropic) {
            // The model before anisotropy, expression unchanged: same bits.
            deflection = d * (normal - f * tangent);
          } else {
            // D = d M F / (n . M F), M = A C A^-1 (simulate.h top).
            const Eigen::Vector3d force = normal - f * tangent;
            const Eigen::Vector3d direction =
                truth.machine_from_probe *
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
          const Eigen::Vector3d p = probe_from_machine * deflection +
                                    errors.probe_noise_mm * probe_draw;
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
