#include "calibration/initial_guess.h"

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "calibration/problem.h"
#include "probecal/sphere_fit.h"

namespace probecal::internal {
namespace {

// Rounds of the closed-form estimate, each refitting c and r: enough to
// bring even a probe turned 90 degrees close to the truth
// (docs/performance.md); O(N) each, so 8 is cheap.
constexpr int kClosedFormRounds = 8;
// Eigen-directions of the 9x9 normal matrix weaker than this, relative to the
// strongest, are left at the previous estimate (the data do not fix them).
constexpr double kClosedFormRelativeEigenvalue = 1e-10;

// Start values only seed the solve, which refines them to the optimum: past
// kStartValueMaxPoints they come from a subsample, so that their nine sphere
// fits and eight closed-form passes cost the same at 10^6 points as at 10^4
// (docs/performance.md). Each orientation keeps at least
// kStartValueMinPerOrientation points (all of them if it has fewer).
constexpr std::size_t kStartValueMaxPoints = 2048;
constexpr std::size_t kStartValueMinPerOrientation = 64;
// A closed-form round that changes no matrix entry by more than this (a
// 0.1 um effect of a 1 mm deflection) ends the rounds: the start is then far
// inside the solve's basin, which converges the rest in the same iterations.
constexpr double kClosedFormConverged = 1e-7;

// splitmix64: a fixed, portable hash, so the subsample is reproducible and
// does not alias with any periodic order of the points (interleaved depths).
std::uint64_t Mix(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

// A reproducible pseudo-random subsample with about kStartValueMaxPoints
// points, proportionally from every orientation.
Dataset StartSubsample(const Dataset& dataset, int num_orientations) {
  const std::size_t n = dataset.size();
  std::vector<std::size_t> count(num_orientations, 0);
  for (int k : dataset.orientation) ++count[k];
  // Keep point i of orientation k when its hash falls below the fraction.
  std::vector<std::uint64_t> threshold(num_orientations);
  for (int k = 0; k < num_orientations; ++k) {
    const double want = std::max<double>(
        static_cast<double>(kStartValueMinPerOrientation),
        static_cast<double>(kStartValueMaxPoints) *
            static_cast<double>(count[k]) / static_cast<double>(n));
    const double fraction = std::min(1.0, want / static_cast<double>(count[k]));
    threshold[k] = fraction >= 0.999
                       ? UINT64_MAX
                       : static_cast<std::uint64_t>(fraction * 0x1p64);
  }
  Dataset sub;
  sub.Reserve(2 * kStartValueMaxPoints);
  std::vector<std::size_t> kept(num_orientations, 0);
  for (std::size_t i = 0; i < n; ++i) {
    const int k = dataset.orientation[i];
    if (threshold[k] == UINT64_MAX || Mix(i) < threshold[k]) {
      sub.AddPointOf(dataset, i);
      ++kept[k];
    }
  }
  // The hash may keep a few points too few of a small orientation; a sphere
  // fit needs 4 (ValidateCalibrationInput guarantees the full set has them).
  for (int k = 0; k < num_orientations; ++k) {
    if (kept[k] >= kStartValueMinPerOrientation || kept[k] == count[k]) {
      continue;
    }
    for (std::size_t i = 0; i < n && kept[k] < count[k]; ++i) {
      if (dataset.orientation[i] == k && !(Mix(i) < threshold[k])) {
        sub.AddPointOf(dataset, i);
        if (++kept[k] >= kStartValueMinPerOrientation) break;
      }
    }
  }
  return sub;
}

std::vector<Eigen::Vector3d> TipCenters(
    const Dataset& dataset, const Eigen::Matrix3d& a,
    const std::vector<Eigen::Vector3d>& offsets) {
  std::vector<Eigen::Vector3d> x(dataset.size());
  for (std::size_t i = 0; i < dataset.size(); ++i) {
    x[i] = dataset.scale_in_machine[i] + a * dataset.deflection_in_probe[i] +
           offsets[dataset.orientation[i]];
  }
  return x;
}

}  // namespace

bool IsPlausibleProbeMatrix(const Eigen::Matrix3d& machine_from_probe) {
  for (int j = 0; j < 3; ++j) {
    const double gain = machine_from_probe.col(j).norm();
    if (!(gain >= kMinPlausibleGain && gain <= kMaxPlausibleGain)) return false;
  }
  return true;
}

Status FitCenterRadiusOffsets(const Dataset& dataset, int num_orientations,
                              const Eigen::Matrix3d& machine_from_probe,
                              double sphere_radius,
                              const std::optional<double>& tip_radius,
                              StartValues* start, const StartValues* near) {
  // Per orientation: a sphere fit of its own transformed points; the offset
  // of orientation k moves its centre onto the reference centre (M4).
  std::vector<std::vector<Eigen::Vector3d>> points(num_orientations);
  for (std::size_t i = 0; i < dataset.size(); ++i) {
    points[dataset.orientation[i]].push_back(
        dataset.scale_in_machine[i] +
        machine_from_probe * dataset.deflection_in_probe[i]);
  }
  SphereFitOptions fit_options;
  std::vector<Eigen::Vector3d> centers(num_orientations);
  double radius_sum = 0.0;
  std::size_t radius_count = 0;
  for (int k = 0; k < num_orientations; ++k) {
    SphereFit fit;
    Status status;
    if (tip_radius) {
      status =
          FitSphereFixedRadius(points[k].data(), points[k].size(),
                               sphere_radius + *tip_radius, fit_options, &fit);
    } else if (near != nullptr) {
      // The previous round's spheres, whose points FitSphere accepted: the
      // same minimum from a warm start, without the moments and shape checks.
      fit.center = near->sphere_center - near->offsets[k];
      fit.radius = sphere_radius + near->tip_radius;
      status =
          RefineSphere(points[k].data(), points[k].size(), fit_options, &fit);
    } else {
      status = FitSphere(points[k].data(), points[k].size(), fit_options, &fit);
    }
    if (!status.ok()) {
      return Status(status.code(), "start values, orientation " +
                                       std::to_string(k) + ": " +
                                       status.message());
    }
    centers[k] = fit.center;
    radius_sum += fit.radius * static_cast<double>(points[k].size());
    radius_count += points[k].size();
  }
  start->machine_from_probe = machine_from_probe;
  start->sphere_center = centers[0];
  start->tip_radius =
      tip_radius
          ? *tip_radius
          : radius_sum / static_cast<double>(radius_count) - sphere_radius;
  start->offsets.assign(num_orientations, Eigen::Vector3d::Zero());
  for (int k = 1; k < num_orientations; ++k) {
    start->offsets[k] = centers[0] - centers[k];
  }
  const double rho = sphere_radius + start->tip_radius;
  const std::vector<Eigen::Vector3d> x =
      TipCenters(dataset, machine_from_probe, start->offsets);
  double ssr = 0.0;
  for (const Eigen::Vector3d& xi : x) {
    const double e = (xi - start->sphere_center).norm() - rho;
    ssr += e * e;
  }
  start->sum_squared_residuals = ssr;
  return Status::Ok();
}

Eigen::Matrix3d ProjectToModel(core::ModelType model,
                               const Eigen::Matrix3d& matrix) {
  switch (model) {
    case core::ModelType::kLinear:
    case core::ModelType::kQuadratic:
      return matrix;
    case core::ModelType::kRigid: {
      const Eigen::JacobiSVD<Eigen::Matrix3d> svd(
          matrix, Eigen::ComputeFullU | Eigen::ComputeFullV);
      Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
      d(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0
                    ? -1.0
                    : 1.0;
      return svd.matrixU() * d * svd.matrixV().transpose();
    }
    case core::ModelType::kPaper5: {
      const Eigen::Vector3d x = matrix.col(0);
      Eigen::Vector3d y = matrix.col(1);
      y -= (x.dot(y) / x.squaredNorm()) * x;
      Eigen::Matrix3d out;
      out << x, y, x.cross(y);
      return out;
    }
  }
  return matrix;
}

Status ComputeStartValues(const Dataset& full_dataset, int num_orientations,
                          const CalibrationOptions& options,
                          StartValues* start) {
  Dataset subsample;
  if (full_dataset.size() > kStartValueMaxPoints) {
    subsample = StartSubsample(full_dataset, num_orientations);
  }
  const Dataset& dataset = subsample.empty() ? full_dataset : subsample;
  const double big_r = options.sphere_radius;
  if (options.initial_matrix) {
    Status status = FitCenterRadiusOffsets(
        dataset, num_orientations,
        ProjectToModel(options.model, *options.initial_matrix), big_r,
        options.tip_radius, start);
    start->kind = StartKind::kUser;
    return status;
  }

  StartValues identity;
  Status status = FitCenterRadiusOffsets(dataset, num_orientations,
                                         Eigen::Matrix3d::Identity(), big_r,
                                         options.tip_radius, &identity);
  if (!status.ok()) return status;
  identity.kind = StartKind::kIdentity;

  // Closed form, from the identity start's centre, radius and offsets.
  StartValues closed = identity;
  closed.kind = StartKind::kClosedForm;
  // Column-major: each column of the rows is contiguous for the dots below.
  Eigen::Matrix<double, Eigen::Dynamic, 10> rows(dataset.size(), 10);
  Eigen::VectorXd misfits(dataset.size());
  for (int round = 0; round < kClosedFormRounds; ++round) {
    // Unknowns: the change of A (9, row-major) and of k = (R + r)^2, so that
    // a poor start radius is not absorbed into the gain of A.
    using Vector10 = Eigen::Matrix<double, 10, 1>;
    using Matrix10 = Eigen::Matrix<double, 10, 10>;
    const double rho = big_r + closed.tip_radius;
    for (std::size_t i = 0; i < dataset.size(); ++i) {
      const Eigen::Vector3d v = dataset.scale_in_machine[i] +
                                closed.offsets[dataset.orientation[i]] -
                                closed.sphere_center;
      const Eigen::Vector3d& p = dataset.deflection_in_probe[i];
      const Eigen::Vector3d ap = closed.machine_from_probe * p;
      // Row: d(v^T A p)/dA_jk = v_j p_k, and -1/2 for k.
      const auto i_row = static_cast<Eigen::Index>(i);
      for (int j = 0; j < 3; ++j) {
        for (int k = 0; k < 3; ++k) rows(i_row, 3 * j + k) = v(j) * p(k);
      }
      rows(i_row, 9) = -0.5;
      const double target =
          0.5 * (rho * rho - v.squaredNorm() - ap.squaredNorm());
      misfits(i_row) = target - v.dot(ap);
    }
    // The normal equations as 55 vectorised column dot products, mirrored
    // into the upper triangle, rather than a 10x10 outer product per point
    // (docs/performance.md).
    Matrix10 normal;
    Vector10 rhs;
    for (int c = 0; c < 10; ++c) {
      for (int r = c; r < 10; ++r) {
        normal(r, c) = rows.col(r).dot(rows.col(c));
        normal(c, r) = normal(r, c);
      }
      rhs(c) = rows.col(c).dot(misfits);
    }
    // Scale k's column to the others' size before the eigen-decomposition.
    const double k_scale =
        std::sqrt(normal.diagonal().head<9>().mean() / normal(9, 9));
    normal.col(9) *= k_scale;
    normal.row(9) *= k_scale;
    rhs(9) *= k_scale;
    const Eigen::SelfAdjointEigenSolver<Matrix10> eig(normal);
    const double lambda_max = eig.eigenvalues().maxCoeff();
    if (!(lambda_max > 0.0)) break;
    Vector10 delta = Vector10::Zero();
    for (int j = 0; j < 10; ++j) {
      const double lambda = eig.eigenvalues()(j);
      if (lambda > kClosedFormRelativeEigenvalue * lambda_max) {
        const auto u = eig.eigenvectors().col(j);
        delta += u * (u.dot(rhs) / lambda);
      }
    }
    Eigen::Matrix3d a = closed.machine_from_probe;
    for (int j = 0; j < 3; ++j) {
      for (int k = 0; k < 3; ++k) a(j, k) += delta(3 * j + k);
    }
    const bool converged =
        delta.head<9>().cwiseAbs().maxCoeff() <= kClosedFormConverged;
    if (!a.allFinite() || !IsPlausibleProbeMatrix(a)) break;
    StartValues next;
    status = FitCenterRadiusOffsets(dataset, num_orientations,
                                    ProjectToModel(options.model, a), big_r,
                                    options.tip_radius, &next, &closed);
    // On radial data the linearised equation is also solved exactly by the
    // collapse A = -(R + r - d)/d I, k = 0 (every tip centre at c): such a
    // round is no estimate, and the previous one is kept.
    if (!status.ok() || !(next.tip_radius > 0.0)) break;
    next.kind = StartKind::kClosedForm;
    closed = next;
    if (converged) break;
  }
  const bool closed_better =
      closed.sum_squared_residuals < identity.sum_squared_residuals;
  // paper5 cannot represent a probe whose X axis is (near) perpendicular to
  // machine X (docs/method.md M2). When the data say the probe is mounted so, no
  // paper5 solution can be trusted: refuse rather than return a distorted
  // frame near the singularity.
  if (options.model == core::ModelType::kPaper5 && closed_better) {
    double params[5];
    if (core::Paper5Model::ParametersFromMatrix(
            closed.machine_from_probe, params) == core::CoreStatus::kSingular) {
      return Status::InvalidArgument(
          "the probe's X axis is perpendicular to machine X (start estimate "
          "X = (" +
          std::to_string(closed.machine_from_probe(0, 0)) + ", " +
          std::to_string(closed.machine_from_probe(1, 0)) + ", " +
          std::to_string(closed.machine_from_probe(2, 0)) +
          ")): paper5 is singular at Xi = 0 (docs/method.md M2) and cannot "
          "calibrate this probe; use --model rigid or linear");
    }
  }
  *start = closed_better ? closed : identity;
  return Status::Ok();
}

Status ComputeStartParameters(const Dataset& dataset, int num_orientations,
                              const CalibrationOptions& options,
                              CalibrationParameters* start, StartKind* kind) {
  CalibrationParameters out;
  out.model = options.model;
  out.orientation_model = options.orientations;
  out.sphere_radius = options.sphere_radius;
  auto frame_of = [](const StartValues& values) {
    ProbeFrame frame;
    frame.machine_from_probe = values.machine_from_probe;
    frame.tip_radius = values.tip_radius;
    return frame;
  };
  if (!HasFramePerOrientation(options.orientations) ||
      num_orientations == 1) {
    StartValues values;
    const Status status =
        ComputeStartValues(dataset, num_orientations, options, &values);
    if (!status.ok()) return status;
    out.frames.assign(NumFrames(options.orientations, num_orientations),
                      frame_of(values));
    out.sphere_center = values.sphere_center;
    out.offsets = values.offsets;
    *kind = values.kind;
    *start = std::move(out);
    return Status::Ok();
  }
  // A frame per orientation: each orientation's start from its points alone
  // (its own sphere center c_k), then one center, c_0, and the offsets
  // c_0 - c_k that put every orientation's spheres on it.
  std::vector<std::vector<std::size_t>> indices(num_orientations);
  for (std::size_t i = 0; i < dataset.size(); ++i) {
    indices[dataset.orientation[i]].push_back(i);
  }
  out.frames.resize(num_orientations);
  out.offsets.assign(num_orientations, Eigen::Vector3d::Zero());
  std::vector<Eigen::Vector3d> centers(num_orientations);
  double radius_sum = 0.0;
  for (int k = 0; k < num_orientations; ++k) {
    Dataset alone = dataset.Select(indices[k]);
    std::fill(alone.orientation.begin(), alone.orientation.end(), 0);
    StartValues values;
    const Status status = ComputeStartValues(alone, 1, options, &values);
    if (!status.ok()) {
      // The fit saw orientation k's points as orientation 0.
      std::string message = status.message();
      const std::string inner = "orientation 0";
      const std::size_t at = message.find(inner);
      if (at != std::string::npos) {
        message.replace(at, inner.size(), "orientation " + std::to_string(k));
      }
      return Status(status.code(), "orientation " + std::to_string(k) +
                                       " (fitted alone for its start): " +
                                       message);
    }
    out.frames[k] = frame_of(values);
    centers[k] = values.sphere_center;
    radius_sum += values.tip_radius * static_cast<double>(indices[k].size());
    if (k == 0) *kind = values.kind;
  }
  out.sphere_center = centers[0];
  for (int k = 1; k < num_orientations; ++k) {
    out.offsets[k] = centers[0] - centers[k];
  }
  if (!HasTipPerOrientation(options.orientations)) {
    const double shared = radius_sum / static_cast<double>(dataset.size());
    for (ProbeFrame& frame : out.frames) frame.tip_radius = shared;
  }
  *start = std::move(out);
  return Status::Ok();
}

}  // namespace probecal::internal
