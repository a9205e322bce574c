// The model-adequacy checks (adequacy.h, docs/adequacy.md): breakdowns of a
// calibration's residuals and the tests of them.
#include "probecal/calibration/adequacy.h"

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "calibration/format.h"

namespace probecal {
namespace {

using internal::Format;

// A partition of the inliers: each point's part (kLeftOut for the outliers)
// and each part's id (orientation, group, depth band index), ascending.
constexpr int kLeftOut = -1;
struct Labels {
  std::vector<int> part;  // per point
  std::vector<int> ids;   // per part
};

// Depth clusters: split the sorted |p| where consecutive values are further
// apart than this fraction of their whole range and than kMinDepthStepInRms
// residual rms ...
constexpr double kClusterGapFraction = 0.1;
// ... into at most this many clusters (more: a continuum, binned instead).
constexpr std::size_t kMaxDepthClusters = 12;
// Quantile bins of a continuum of depths, when its range exceeds
// kMinDepthStepInRms residual rms. The residual rms stands for the noise in
// |p|, which the residual shares: bands split by a smaller step would sort
// the points by that noise, and their means would differ by it.
constexpr std::size_t kDepthQuantileBins = 4;
constexpr double kMinDepthStepInRms = 20.0;

// Micrometres to the nanometre.
std::string Um(double mm) { return Format("%.3f", mm * 1e3); }
std::string SignedUm(double mm) { return Format("%+.3f", mm * 1e3); }

// A passed check's finding when the effect is significant but below its
// floor.
constexpr char kFloorReason[] =
    "no more than a good reference sphere's form error and a scan's dynamics "
    "leave";

std::string Threshold(double p_threshold) {
  return "fails below p = " + Format("%.2g", p_threshold) +
         " (alpha / checks run)";
}

// The breakdown of `e` over the parts of `labels`, the standard errors from
// the scatter within the parts, pooled (the model's noise is common to all
// points). `unknowns` is the fit's number of unknowns.
std::vector<ResidualBreakdown> Breakdown(const Labels& labels,
                                         const std::vector<double>& e,
                                         const std::vector<double>& depth,
                                         int unknowns) {
  std::vector<ResidualBreakdown> out(labels.ids.size());
  std::vector<double> sum(out.size(), 0.0), sum2(out.size(), 0.0);
  for (std::size_t j = 0; j < out.size(); ++j) {
    out[j].id = labels.ids[j];
    out[j].depth_min = std::numeric_limits<double>::infinity();
  }
  for (std::size_t i = 0; i < e.size(); ++i) {
    if (labels.part[i] == kLeftOut) continue;
    const auto j = static_cast<std::size_t>(labels.part[i]);
    ResidualBreakdown& b = out[j];
    ++b.count;
    sum[j] += e[i];
    sum2[j] += e[i] * e[i];
    b.depth_min = std::min(b.depth_min, depth[i]);
    b.depth_max = std::max(b.depth_max, depth[i]);
  }
  std::size_t total = 0;
  for (std::size_t j = 0; j < out.size(); ++j) {
    const double n = static_cast<double>(out[j].count);
    out[j].mean = sum[j] / n;
    out[j].rms = std::sqrt(sum2[j] / n);
    total += out[j].count;
  }
  double within = 0.0;
  for (std::size_t i = 0; i < e.size(); ++i) {
    if (labels.part[i] == kLeftOut) continue;
    const double d = e[i] - out[static_cast<std::size_t>(labels.part[i])].mean;
    within += d * d;
  }
  // Degrees of freedom within the parts: the points less the fit's unknowns
  // and the parts' means, plus one for the constant both count (the tip
  // radius shifts every residual alike); at least one.
  const double dof =
      std::max(1.0, static_cast<double>(total) - unknowns -
                        static_cast<double>(out.size()) + 1.0);
  const double pooled_sd = std::sqrt(within / dof);
  for (ResidualBreakdown& b : out) {
    b.se = pooled_sd / std::sqrt(static_cast<double>(b.count));
  }
  return out;
}

// The inliers labelled by a key (orientation or group id). The points of one
// part mostly come in runs: the map is looked up once a run.
Labels LabelsBy(const std::vector<int>& key, const std::vector<char>& inlier) {
  std::map<int, int> index;
  bool started = false;
  int run_key = 0;
  for (std::size_t i = 0; i < key.size(); ++i) {
    if (inlier[i] == 0 || (started && key[i] == run_key)) continue;
    index[key[i]] = 0;
    run_key = key[i];
    started = true;
  }
  Labels labels;
  for (auto& [id, part] : index) {
    part = static_cast<int>(labels.ids.size());
    labels.ids.push_back(id);
  }
  labels.part.assign(key.size(), kLeftOut);
  int last_key = 0, last_part = kLeftOut;
  for (std::size_t i = 0; i < key.size(); ++i) {
    if (inlier[i] == 0) continue;
    if (last_part == kLeftOut || key[i] != last_key) {
      last_key = key[i];
      last_part = index.at(key[i]);
    }
    labels.part[i] = last_part;
  }
  return labels;
}

// The depth bands of the inliers: the clusters of |p| where the depths form
// clear clusters, else quantile bins of a wide continuum, else one band.
Labels DepthBands(const std::vector<double>& depth,
                  const std::vector<char>& inlier, double rms) {
  double lo = std::numeric_limits<double>::infinity(), hi = 0.0;
  std::size_t n = 0;
  for (std::size_t i = 0; i < depth.size(); ++i) {
    if (inlier[i] == 0) continue;
    lo = std::min(lo, depth[i]);
    hi = std::max(hi, depth[i]);
    ++n;
  }
  const double range = hi - lo;
  // Noise alone leaves wide gaps in its tails: a gap between clear clusters
  // is also wide against it.
  const double min_gap =
      std::max(kClusterGapFraction * range, kMinDepthStepInRms * rms);
  std::vector<double> cuts;  // a point at or above cuts[b] is above band b
  if (range > 0.0) {
    // The gaps wider than min_gap, from the extremes of the points in bins
    // narrower than it: no such gap lies within a bin.
    constexpr std::size_t kBins = 1024;
    const double width = range / static_cast<double>(kBins);
    std::vector<double> bin_min(kBins, hi), bin_max(kBins, lo);
    std::vector<char> filled(kBins, 0);
    for (std::size_t i = 0; i < depth.size(); ++i) {
      if (inlier[i] == 0) continue;
      const auto b = std::min(
          kBins - 1, static_cast<std::size_t>((depth[i] - lo) / width));
      bin_min[b] = std::min(bin_min[b], depth[i]);
      bin_max[b] = std::max(bin_max[b], depth[i]);
      filled[b] = 1;
    }
    double previous_max = lo;
    for (std::size_t b = 0; b < kBins; ++b) {
      if (filled[b] == 0) continue;
      if (bin_min[b] - previous_max > min_gap) cuts.push_back(bin_min[b]);
      previous_max = bin_max[b];
    }
  }
  if (cuts.empty() || cuts.size() + 1 > kMaxDepthClusters) {
    cuts.clear();
    if (range > kMinDepthStepInRms * rms && n >= 2 * kDepthQuantileBins) {
      std::vector<double> sorted;
      sorted.reserve(n);
      for (std::size_t i = 0; i < depth.size(); ++i) {
        if (inlier[i] != 0) sorted.push_back(depth[i]);
      }
      for (std::size_t b = 1; b < kDepthQuantileBins; ++b) {
        const auto at = sorted.begin() + static_cast<std::ptrdiff_t>(
                                             b * n / kDepthQuantileBins);
        std::nth_element(sorted.begin(), at, sorted.end());
        cuts.push_back(*at);
      }
      std::sort(cuts.begin(), cuts.end());
      cuts.erase(std::unique(cuts.begin(), cuts.end()), cuts.end());
    }
  }
  Labels labels;
  for (std::size_t b = 0; b <= cuts.size(); ++b) {
    labels.ids.push_back(static_cast<int>(b));
  }
  labels.part.assign(depth.size(), kLeftOut);
  for (std::size_t i = 0; i < depth.size(); ++i) {
    if (inlier[i] == 0) continue;
    labels.part[i] = static_cast<int>(
        std::upper_bound(cuts.begin(), cuts.end(), depth[i]) - cuts.begin());
  }
  return labels;
}

// Whether the parts' means agree within the noise: the chi-square of their
// spread about the overall mean, with J - 1 degrees of freedom.
struct MeansTest {
  double statistic = 0.0;
  double dof = 0.0;
  double p_value = 1.0;
  std::size_t worst = 0;    // the part departing most, in standard errors
  double worst_z = 0.0;     // its departure in standard errors
  double departure = 0.0;   // its mean less the overall mean, mm
};

MeansTest TestMeans(const std::vector<ResidualBreakdown>& parts) {
  MeansTest t;
  double sum = 0.0, n = 0.0;
  for (const ResidualBreakdown& b : parts) {
    sum += b.mean * static_cast<double>(b.count);
    n += static_cast<double>(b.count);
  }
  const double overall = sum / n;
  for (std::size_t j = 0; j < parts.size(); ++j) {
    if (!(parts[j].se > 0.0)) continue;
    const double z = (parts[j].mean - overall) / parts[j].se;
    t.statistic += z * z;
    if (std::abs(z) > std::abs(t.worst_z)) {
      t.worst = j;
      t.worst_z = z;
      t.departure = parts[j].mean - overall;
    }
  }
  t.dof = static_cast<double>(parts.size()) - 1.0;
  t.p_value = ChiSquareUpperTail(t.statistic, t.dof);
  return t;
}

// What a means check says: its name, what its parts are called and, on
// failure, the likely cause and the remedy.
struct MeansCheckText {
  const char* check;
  const char* part;   // "orientation", "group"; nullptr: depth bands
  const char* parts;  // "orientations", "depth bands", "groups"
  const char* cause;  // after the finding and its figures
};

AdequacyCheck MeansCheck(const std::vector<ResidualBreakdown>& breakdown,
                         const MeansCheckText& text, double p_threshold) {
  const MeansTest t = TestMeans(breakdown);
  const ResidualBreakdown& worst = breakdown[t.worst];
  AdequacyCheck check;
  check.check = text.check;
  check.statistic = t.statistic;
  check.p_value = t.p_value;
  check.failed = t.p_value < p_threshold &&
                 std::abs(t.departure) > kAdequacyEffectFloor;
  const std::string name =
      text.part == nullptr ? "band " + Format("%.3g", worst.depth_min) + "-" +
                                 Format("%.3g", worst.depth_max) + " mm"
                           : std::string(text.part) + " " +
                                 std::to_string(worst.id);
  const std::string figures =
      "mean " + SignedUm(worst.mean) + " um, " +
      Format("%.1f", std::abs(t.worst_z)) +
      " standard errors from the overall mean; chi-square " +
      Format("%.3g", t.statistic) + " on " + Format("%.0f", t.dof) +
      " dof, p = " + Format("%.2g", t.p_value);
  const std::string rule = Threshold(p_threshold) +
                           " with a departure above " +
                           Um(kAdequacyEffectFloor) + " um";
  if (check.failed) {
    check.detail =
        text.part == nullptr
            ? "the residuals depend on the deflection depth (" + name + ": " +
                  figures + ")"
            : "the residuals of " + name + " are systematic (" + figures + ")";
    check.detail += std::string(text.cause) + " [" + rule + "]";
  } else {
    check.detail = "the mean residuals of the " +
                   std::to_string(breakdown.size()) + " " + text.parts +
                   (t.p_value < p_threshold
                        ? std::string(" differ beyond the noise, but by less "
                                      "than the floor: ") +
                              kFloorReason
                        : std::string(" agree within the noise")) +
                   " (most departing " + name + ": " + figures + "; " + rule +
                   ")";
  }
  return check;
}

// Structure along the groups: the lag-1 autocorrelation of each group's
// residuals (about its mean, in dataset order), combined over the groups:
// z = sum_g n_g (r_g + 1 / n_g) / sqrt(sum_g n_g), standard normal for white
// noise (r_g about -1/n_g with variance 1/n_g), upper tail.
AdequacyCheck SerialCheck(const Labels& groups,
                          const std::vector<ResidualBreakdown>& by_group,
                          const std::vector<double>& e, double p_threshold) {
  // Per group: the previous point's deviation from the group mean, the sums
  // of lag-1 products and of squares.
  const std::size_t num_groups = groups.ids.size();
  std::vector<double> previous(num_groups, 0.0), c(num_groups, 0.0),
      s(num_groups, 0.0);
  std::vector<char> started(num_groups, 0);
  for (std::size_t i = 0; i < e.size(); ++i) {
    if (groups.part[i] == kLeftOut) continue;
    const auto g = static_cast<std::size_t>(groups.part[i]);
    const double d = e[i] - by_group[g].mean;
    if (started[g] != 0) c[g] += d * previous[g];
    s[g] += d * d;
    previous[g] = d;
    started[g] = 1;
  }
  double z_sum = 0.0, n_sum = 0.0, cross = 0.0, squares = 0.0, pairs = 0.0;
  int used = 0;
  for (std::size_t g = 0; g < num_groups; ++g) {
    const double nd = static_cast<double>(by_group[g].count);
    if (by_group[g].count < 3 || !(s[g] > 0.0)) continue;
    z_sum += nd * (c[g] / s[g] + 1.0 / nd);
    n_sum += nd;
    cross += c[g];
    squares += s[g];
    pairs += nd - 1.0;
    ++used;
  }
  AdequacyCheck check;
  check.check = "serial_correlation";
  if (used == 0) {
    check.detail = "no group has three points with scatter to test";
    return check;
  }
  const double z = z_sum / std::sqrt(n_sum);
  const double r = cross / squares;
  // The smooth part's rms: the lag-1 autocovariance is its variance where
  // it changes little from one point to the next.
  const double smooth = std::sqrt(std::max(0.0, cross / pairs));
  check.statistic = z;
  check.p_value = NormalUpperTail(z);
  check.failed = check.p_value < p_threshold && smooth > kAdequacyEffectFloor;
  const std::string figures =
      "lag-1 autocorrelation " + Format("%.2f", r) + " over " +
      std::to_string(used) + " groups in path order, smooth part rms " +
      Um(smooth) + " um, z = " + Format("%.3g", z) + ", p = " +
      Format("%.2g", check.p_value);
  const std::string rule = Threshold(p_threshold) +
                           " with a smooth part above " +
                           Um(kAdequacyEffectFloor) + " um";
  if (check.failed) {
    check.detail =
        "the residuals are smooth along the scan path, not noise (" + figures +
        "): a systematic error the model cannot represent: a probe frame "
        "that changes (head rotation between orientations, a non-linear "
        "probe; see the orientation and depth breakdowns), the sphere's form "
        "error, or scanning dynamics; check the sphere's certificate, scan "
        "slower, or calibrate with --orientations frame or --model auto [" +
        rule + "]";
  } else {
    check.detail =
        "the residuals along the groups " +
        (check.p_value < p_threshold
             ? std::string("are smooth beyond the noise, but their smooth "
                           "part is below the floor: ") +
                   kFloorReason
             : std::string("are consistent with noise")) +
        " (" + figures + "; " + rule + ")";
  }
  return check;
}

// The residuals against the noise given: sum e_i^2 / sigma_i^2, sigma_i^2 =
// scale^2 + probe^2 |A^T u_i|^2, chi-square with N - unknowns dof.
AdequacyCheck NoiseCheck(const Dataset& dataset,
                         const CalibrationOptions& options,
                         const CalibrationParameters& c,
                         const std::vector<char>& inlier,
                         const std::vector<double>& e, int unknowns,
                         double p_threshold) {
  const double scale = options.noise.scale.value_or(0.0);
  const double probe = options.noise.probe.value_or(0.0);
  double statistic = 0.0, sum2 = 0.0, expected2 = 0.0;
  std::size_t count = 0;
  for (std::size_t i = 0; i < e.size(); ++i) {
    if (inlier[i] == 0) continue;
    ++count;
    double variance = scale * scale;
    if (probe > 0.0) {
      const int k = dataset.orientation[i];
      const Eigen::Matrix3d& a = c.FrameOf(k).machine_from_probe;
      const Eigen::Vector3d offset =
          static_cast<std::size_t>(k) < c.offsets.size()
              ? c.offsets[static_cast<std::size_t>(k)]
              : Eigen::Vector3d::Zero();
      const Eigen::Vector3d x = dataset.scale_in_machine[i] +
                                a * dataset.deflection_in_probe[i] + offset -
                                c.sphere_center;
      const double norm = x.norm();
      const Eigen::Vector3d u =
          norm > 0.0 ? Eigen::Vector3d(x / norm) : Eigen::Vector3d::UnitZ();
      variance += probe * probe * (a.transpose() * u).squaredNorm();
    }
    statistic += e[i] * e[i] / variance;
    sum2 += e[i] * e[i];
    expected2 += variance;
  }
  const double n = static_cast<double>(count);
  const double dof = std::max(1.0, n - unknowns);
  const double rms = std::sqrt(sum2 / n);
  const double expected = std::sqrt(expected2 / n);
  AdequacyCheck check;
  check.check = "noise";
  check.statistic = statistic;
  check.p_value = ChiSquareUpperTail(statistic, dof);
  check.failed = check.p_value < p_threshold &&
                 rms > kAdequacyNoiseRatioFloor * expected;
  const std::string figures =
      "chi-square " + Format("%.4g", statistic) + " on " +
      Format("%.0f", dof) + " dof, p = " + Format("%.2g", check.p_value);
  const std::string rule = Threshold(p_threshold) + " with the rms above " +
                           Format("%.2g", kAdequacyNoiseRatioFloor) +
                           " times the expected";
  if (check.failed) {
    check.detail =
        "the residuals (rms " + Um(rms) + " um) exceed the expected noise (" +
        Um(expected) + " um) (" + figures +
        "): the noise is larger than stated (--scale-noise, --probe-noise), "
        "the machine or the sphere mount vibrates, or the model does not fit "
        "(see the other checks); measure the noise and state it, or find its "
        "source [" +
        rule + "]";
  } else {
    check.detail =
        "the residuals (rms " + Um(rms) + " um) are " +
        (check.p_value < p_threshold
             ? "above the expected noise, but by less than a noise "
               "specification's accuracy ("
             : "consistent with the expected noise (") +
        Um(expected) + " um; " + figures + "; " + rule + ")";
  }
  return check;
}

}  // namespace

double RegularizedGammaQ(double a, double x) {
  if (!(a > 0.0) || !(x >= 0.0)) {
    return std::numeric_limits<double>::quiet_NaN();
  }
  if (x == 0.0) return 1.0;
  if (std::isinf(x)) return 0.0;
  constexpr double kEpsilon = 1e-15;
  constexpr double kTiny = 1e-300;
  // Enough terms for either expansion near x = a: about sqrt(a) of them.
  const int max_terms = 1000 + static_cast<int>(100.0 * std::sqrt(a));
  const double log_prefactor = -x + a * std::log(x) - std::lgamma(a);
  if (x < a + 1.0) {
    // P(a, x) by its series; Q = 1 - P is not small here.
    double term = 1.0 / a, sum = term, ap = a;
    for (int k = 0; k < max_terms; ++k) {
      ap += 1.0;
      term *= x / ap;
      sum += term;
      if (std::abs(term) < std::abs(sum) * kEpsilon) break;
    }
    return std::max(0.0, 1.0 - sum * std::exp(log_prefactor));
  }
  // Q(a, x) by its continued fraction (modified Lentz).
  double b = x + 1.0 - a, c = 1.0 / kTiny, d = 1.0 / b, h = d;
  for (int k = 1; k < max_terms; ++k) {
    const double an = -k * (k - a);
    b += 2.0;
    d = an * d + b;
    if (std::abs(d) < kTiny) d = kTiny;
    c = b + an / c;
    if (std::abs(c) < kTiny) c = kTiny;
    d = 1.0 / d;
    const double delta = d * c;
    h *= delta;
    if (std::abs(delta - 1.0) < kEpsilon) break;
  }
  return std::exp(log_prefactor) * h;
}

double ChiSquareUpperTail(double statistic, double dof) {
  return RegularizedGammaQ(0.5 * dof, 0.5 * std::max(0.0, statistic));
}

double NormalUpperTail(double z) { return 0.5 * std::erfc(z / std::sqrt(2.0)); }

Status AssessAdequacy(const Dataset& dataset, const CalibrationOptions& options,
                      const CalibrationResult& fit, ModelAdequacy* out) {
  if (out == nullptr) {
    return Status::InvalidArgument("AssessAdequacy: out is null");
  }
  const std::size_t n = dataset.size();
  const std::vector<double>& e = fit.point_residuals;
  if (e.size() != n || dataset.deflection_in_probe.size() != n ||
      dataset.group.size() != n || dataset.orientation.size() != n) {
    return Status::InvalidArgument(
        "the residuals and the dataset differ in length");
  }
  const CalibrationParameters& c = fit.parameters;
  for (std::size_t i = 0; i < n; ++i) {
    const int k = dataset.orientation[i];
    if (k < 0 || (c.frames.size() > 1 &&
                  static_cast<std::size_t>(k) >= c.frames.size())) {
      return Status::InvalidArgument("point " + std::to_string(i) +
                                     " has an orientation without a frame");
    }
  }
  // The inliers: the points not flagged as outliers.
  std::vector<char> inlier(n, 1);
  for (const std::size_t i : fit.outliers) {
    if (i < n) inlier[i] = 0;
  }
  std::size_t num_inliers = 0;
  double sum2 = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    if (inlier[i] == 0) continue;
    ++num_inliers;
    sum2 += e[i] * e[i];
  }
  ModelAdequacy result;
  if (num_inliers == 0) {
    *out = std::move(result);
    return Status::Ok();
  }
  const double rms = std::sqrt(sum2 / static_cast<double>(num_inliers));
  std::vector<double> depth(n);
  for (std::size_t i = 0; i < n; ++i) {
    depth[i] = dataset.deflection_in_probe[i].norm();
  }
  const int unknowns = fit.uncertainty.num_unknowns;
  const Labels groups = LabelsBy(dataset.group, inlier);
  result.by_orientation = Breakdown(LabelsBy(dataset.orientation, inlier), e,
                                    depth, unknowns);
  result.by_depth =
      Breakdown(DepthBands(depth, inlier, rms), e, depth, unknowns);
  result.by_group = Breakdown(groups, e, depth, unknowns);

  const bool serial = std::any_of(
      result.by_group.begin(), result.by_group.end(),
      [](const ResidualBreakdown& g) { return g.count >= 3; });
  // The means checks, each where its breakdown has two or more parts.
  const std::pair<const std::vector<ResidualBreakdown>*, MeansCheckText>
      means[] = {
          {&result.by_orientation,
           {"orientation_means", "orientation", "orientations",
            ": the head may rotate the probe frame between orientations, or "
            "an orientation's data disagree with the others; calibrate with "
            "--orientations frame (each orientation its own frame) or tip "
            "(its own tip radius too), or --model auto, or check the head's "
            "repeatability"}},
          {&result.by_depth,
           {"depth_means", nullptr, "depth bands",
            ": a non-linear probe, or depths that disagree; calibrate with "
            "--model quadratic (or auto), at the depth the probe will scan "
            "at, or within a narrower range of depths"}},
          {&result.by_group,
           {"group_means", "group", "groups",
            ": that scan segment disagrees with the others (dirt or a form "
            "error of the sphere where it ran, a collision, a wrong group or "
            "orientation id); clean the sphere, check that segment's data "
            "and rescan it"}}};
  // With a tip radius per orientation each orientation's mean residual is
  // fitted away: its means check cannot fail and is not run.
  const auto runs = [&](const std::vector<ResidualBreakdown>* breakdown) {
    return breakdown->size() > 1 &&
           !(breakdown == &result.by_orientation &&
             HasTipPerOrientation(options.orientations));
  };
  int num_checks = (serial ? 1 : 0) + (options.noise.given() ? 1 : 0);
  for (const auto& [breakdown, text] : means) {
    num_checks += runs(breakdown) ? 1 : 0;
  }
  result.p_threshold = options.adequacy.alpha / std::max(1, num_checks);
  const double t = result.p_threshold;
  for (const auto& [breakdown, text] : means) {
    if (runs(breakdown)) {
      result.checks.push_back(MeansCheck(*breakdown, text, t));
    }
  }
  if (serial) {
    result.checks.push_back(SerialCheck(groups, result.by_group, e, t));
  }
  if (options.noise.given()) {
    result.checks.push_back(
        NoiseCheck(dataset, options, c, inlier, e, unknowns, t));
  }
  for (const AdequacyCheck& check : result.checks) {
    if (check.failed) result.inadequacies.push_back(check);
  }
  result.adequate = result.inadequacies.empty();
  *out = std::move(result);
  return Status::Ok();
}

}  // namespace probecal
