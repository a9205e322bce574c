// Plausibility of a calibration's input and result (see plausibility.h).
#include "calibration/plausibility.h"

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "calibration/format.h"
#include "probecal/sphere_fit.h"

namespace probecal::internal {
namespace {

// Rounds of pushing the s points outward by |p| from the last fit's center
// and refitting: the first fixes the depth-dependent part of the radius, the
// second the small change of direction from the moved center.
constexpr int kTipCenterRounds = 2;

// The fits use at most this many points of the orientation, spread over it
// by a golden-ratio (Weyl) sequence of ranks, which no periodic order of the
// points (circles, interleaved depths) aliases with: the rules' bands are
// factors wide, far above the fitted radius' noise at 4096 points, and the
// check then costs the same at 10^6 points as at 10^4.
constexpr std::size_t kScaleSphereMaxPoints = 4096;
constexpr double kGoldenRatioFraction = 0.6180339887498949;

// The ranks (within the orientation, ascending) of the points to fit.
std::vector<std::size_t> SampleRanks(std::size_t count) {
  std::vector<std::size_t> ranks;
  if (count <= kScaleSphereMaxPoints) {
    ranks.resize(count);
    for (std::size_t j = 0; j < count; ++j) ranks[j] = j;
    return ranks;
  }
  ranks.reserve(kScaleSphereMaxPoints);
  for (std::size_t k = 0; k < kScaleSphereMaxPoints; ++k) {
    const double u =
        std::fmod((static_cast<double>(k) + 0.5) * kGoldenRatioFraction, 1.0);
    ranks.push_back(static_cast<std::size_t>(u * static_cast<double>(count)));
  }
  std::sort(ranks.begin(), ranks.end());
  ranks.erase(std::unique(ranks.begin(), ranks.end()), ranks.end());
  return ranks;
}

// The units a file is likely written in when its s cloud is `factor` times
// what R + r allows: micrometres (1000) and inches (1 / 25.4).
struct UnitGuess {
  double factor;
  const char* name;
  const char* conversion;
};
constexpr UnitGuess kUnitGuesses[] = {
    {1000.0, "micrometres", "divide every value by 1000"},
    {1.0 / 25.4, "inches", "multiply every value by 25.4"},
};

bool InScaleSphereBand(double radius, double sphere_radius) {
  return radius >= kMinScaleSphereRatio * sphere_radius &&
         radius <= kMaxScaleSphereRatio * sphere_radius;
}

// The unit the radius points to, or nullptr.
const UnitGuess* GuessUnit(double radius, double sphere_radius) {
  for (const UnitGuess& guess : kUnitGuesses) {
    if (InScaleSphereBand(radius / guess.factor, sphere_radius)) return &guess;
  }
  return nullptr;
}

std::string Mm(double value) { return Format("%.6g", value) + " mm"; }

std::string UnitsMessage(const std::string& what, const UnitGuess& guess) {
  return what + ": the values look like " + guess.name +
         "; convert the file to mm (" + guess.conversion + ")";
}

std::string SwappedMessage(const std::string& evidence) {
  return "s and p may be swapped: the s cloud is not a sphere of radius "
         "R + r: " +
         evidence +
         "; check which columns hold the scale readings sx, sy, sz and "
         "which the deflections px, py, pz";
}

// "the scale readings lie on a sphere of radius X (R = Y mm)".
std::string CloudText(const ScaleSphere& cloud, double sphere_radius,
                      bool tip_centers) {
  std::string text = tip_centers ? "the tip centers (s pushed outward by |p|) "
                                   "lie on a sphere of radius "
                     : cloud.fitted ? "the scale readings lie on a sphere of "
                                      "radius "
                                    : "the scale readings spread over ";
  text += Format("%.6g", tip_centers ? cloud.tip_center_radius : cloud.radius);
  if (cloud.orientation > 0) {
    text += " in orientation " + std::to_string(cloud.orientation);
  }
  return text + " (R = " + Mm(sphere_radius) + ")";
}

}  // namespace

ScaleSphere FitScaleSphere(const Dataset& dataset) {
  ScaleSphere out;
  std::vector<std::size_t> count;
  for (int k : dataset.orientation) {
    if (static_cast<std::size_t>(k) >= count.size()) count.resize(k + 1, 0);
    ++count[k];
  }
  for (std::size_t k = 0; k < count.size(); ++k) {
    if (count[k] > out.count) {
      out.count = count[k];
      out.orientation = static_cast<int>(k);
    }
  }
  const std::vector<std::size_t> ranks = SampleRanks(out.count);
  std::vector<Eigen::Vector3d> s;
  std::vector<double> depth;
  s.reserve(ranks.size());
  depth.reserve(ranks.size());
  std::size_t rank = 0;
  for (std::size_t i = 0; i < dataset.size() && s.size() < ranks.size();
       ++i) {
    if (dataset.orientation[i] != out.orientation) continue;
    if (rank++ != ranks[s.size()]) continue;
    s.push_back(dataset.scale_in_machine[i]);
    depth.push_back(dataset.deflection_in_probe[i].norm());
  }
  if (s.empty()) return out;
  SphereFit fit;
  if (!FitSphere(s, SphereFitOptions(), &fit).ok()) {
    // No sphere (coplanar, or a fit that did not converge): the cloud's
    // size stands in for its radius.
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (const Eigen::Vector3d& x : s) mean += x;
    mean /= static_cast<double>(s.size());
    double sum = 0.0;
    for (const Eigen::Vector3d& x : s) sum += (x - mean).squaredNorm();
    out.radius = std::sqrt(sum / static_cast<double>(s.size()));
    return out;
  }
  out.fitted = true;
  out.radius = fit.radius;
  std::vector<Eigen::Vector3d> pushed(s.size());
  for (int round = 0; round < kTipCenterRounds; ++round) {
    for (std::size_t i = 0; i < s.size(); ++i) {
      const Eigen::Vector3d outward = s[i] - fit.center;
      const double distance = outward.norm();
      pushed[i] = distance > 0.0 ? s[i] + (depth[i] / distance) * outward
                                 : s[i];
    }
    if (!FitSphere(pushed, SphereFitOptions(), &fit).ok()) return out;
  }
  out.tip_center_radius = fit.radius;
  return out;
}

Status CheckInputPlausibility(const Dataset& dataset,
                              const CalibrationOptions& options) {
  const double sphere_radius = options.sphere_radius;
  double max_deflection = 0.0;
  std::size_t max_point = 0;
  std::size_t beyond_range = 0;
  for (std::size_t i = 0; i < dataset.size(); ++i) {
    const double d = dataset.deflection_in_probe[i].norm();
    if (d > kMaxPlausibleDeflection) ++beyond_range;
    if (d > max_deflection) {
      max_deflection = d;
      max_point = i;
    }
  }
  const ScaleSphere cloud = FitScaleSphere(dataset);

  if (max_deflection > kMaxPlausibleDeflection) {
    const std::string deflections =
        "the deflections reach " + Format("%.6g", max_deflection) +
        " (point " + std::to_string(max_point) +
        "), beyond any analog probe's range (" + Mm(kMaxPlausibleDeflection) +
        ")";
    const std::string scale = CloudText(cloud, sphere_radius, false);
    if (const UnitGuess* guess = GuessUnit(cloud.radius, sphere_radius)) {
      return Status::InvalidArgument(
          UnitsMessage(scale + " and " + deflections, *guess));
    }
    if (cloud.radius <= kMaxPlausibleDeflection) {
      return Status::InvalidArgument(
          SwappedMessage(scale + ", the size of a deflection, and " +
                         deflections));
    }
    if (InScaleSphereBand(cloud.radius, sphere_radius)) {
      if (beyond_range * 2 <= dataset.size()) {
        return Status::InvalidArgument(
            deflections + ", at " + std::to_string(beyond_range) + " of " +
            std::to_string(dataset.size()) +
            " points: readings past the probe's stop or glitches; remove "
            "them");
      }
      return Status::InvalidArgument(
          deflections + ", while the scale readings fit the R = " +
          Mm(sphere_radius) +
          " sphere: the deflections look like micrometres; convert px, py, "
          "pz to mm");
    }
    return Status::InvalidArgument(
        deflections + " and " + scale +
        ": neither is a probe's; check the file's units and columns");
  }

  if (cloud.tip_center_radius > 0.0 &&
      !InScaleSphereBand(cloud.tip_center_radius, sphere_radius)) {
    const std::string tips = CloudText(cloud, sphere_radius, true);
    if (const UnitGuess* guess =
            GuessUnit(cloud.tip_center_radius, sphere_radius)) {
      return Status::InvalidArgument(UnitsMessage(tips, *guess));
    }
    if (cloud.radius <= kMaxPlausibleDeflection &&
        sphere_radius > kMaxPlausibleDeflection) {
      return Status::InvalidArgument(
          SwappedMessage(CloudText(cloud, sphere_radius, false) +
                         ", the size of a deflection"));
    }
    return Status::InvalidArgument(
        tips + ": R + r must lie in " +
        Format("%.6g", kMinScaleSphereRatio * sphere_radius) + " to " +
        Mm(kMaxScaleSphereRatio * sphere_radius) +
        " for a tip radius up to R; check --sphere-radius and the file's "
        "units");
  }
  return Status::Ok();
}

Status CheckResultPlausibility(const CalibrationResult& result) {
  const CalibrationParameters& p = result.parameters;
  const auto refuse = [](const std::string& message) {
    return Status::NumericalError(
        "the calibration is non-physical, not a probe's: " + message);
  };
  for (std::size_t f = 0; f < p.frames.size(); ++f) {
    const ProbeFrame& frame = p.frames[f];
    for (int j = 0; j < 3; ++j) {
      const double gain = frame.machine_from_probe.col(j).norm();
      if (!(gain >= kMinPlausibleGain && gain <= kMaxPlausibleGain)) {
        return refuse(
            "the gain of probe axis " + std::string(1, "XYZ"[j]) + " is " +
            Format("%.6g", gain) + ", outside " +
            Format("%.3g", kMinPlausibleGain) + " to " +
            Format("%.3g", kMaxPlausibleGain) +
            " (a probe reading in mm has gains near 1): the deflections are "
            "not in mm, or single-depth data let the gain trade against the "
            "tip radius (docs/physics.md P1); scan at two deflection depths "
            "or give --tip-radius");
      }
    }
    // A probe's second-order terms are a small fraction of its deflection
    // (analog probes: under 1% over their range); |Q m(p)| / |p| is at most
    // |Q|_F |p| (|m(p)| <= |p|^2).
    const double non_linearity =
        frame.quadratic.norm() * result.max_deflection;
    if (!(non_linearity <= kMaxPlausibleNonLinearity)) {
      return refuse("the quadratic terms reach " +
                    Format("%.3g", 100.0 * non_linearity) +
                    "% of the deflection at its largest (" +
                    Mm(result.max_deflection) + "), above " +
                    Format("%.3g", 100.0 * kMaxPlausibleNonLinearity) +
                    "%: a probe this non-linear is not one; check the file's "
                    "units and the deflection columns");
    }
    if (!(frame.tip_radius <= p.sphere_radius)) {
      return refuse("the tip radius " + Mm(frame.tip_radius) +
                    " exceeds the reference sphere's R = " +
                    Mm(p.sphere_radius) +
                    ": check --sphere-radius and the file's units");
    }
  }
  for (std::size_t k = 1; k < p.offsets.size(); ++k) {
    const double length = p.offsets[k].norm();
    if (!(length <= kMaxPlausibleOffset)) {
      return refuse("the offset of orientation " + std::to_string(k) + " is " +
                    Mm(length) + " long, beyond any head's reach (" +
                    Mm(kMaxPlausibleOffset) +
                    "): check the orientation ids and the file's units");
    }
  }
  return Status::Ok();
}

}  // namespace probecal::internal
