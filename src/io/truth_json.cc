#include "probecal/io/truth_json.h"

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <system_error>
#include <vector>

#include "io/json_values.h"
#include "probecal/io/atomic_file.h"
#include "probecal/io/csv.h"

namespace probecal {
namespace {

using nlohmann::json;

Status Validate(const sim::Truth& truth, const sim::ScanPlan& plan,
                const sim::ErrorModel& errors) {
  std::string error;
  if (!truth.IsValid(&error)) return Status::InvalidArgument("truth: " + error);
  if (!plan.IsValid(&error)) {
    return Status::InvalidArgument("scan plan: " + error);
  }
  if (!errors.IsValid(&error)) {
    return Status::InvalidArgument("error model: " + error);
  }
  return Status::Ok();
}

// A name beside `path` for staging its content: hidden, unique per process
// and call.
std::string StagingPath(const std::string& path) {
  static std::atomic<unsigned> counter{0};
  const std::string::size_type slash = path.rfind('/');
  const std::string dir =
      slash == std::string::npos ? std::string() : path.substr(0, slash + 1);
  const std::string base =
      slash == std::string::npos ? path : path.substr(slash + 1);
  return dir + "." + base + ".staged." + std::to_string(::getpid()) + "." +
         std::to_string(counter++);
}

// Best effort, as in atomic_file.cc: make a rename in `path`'s directory
// durable.
void SyncDirectoryOf(const std::string& path) {
  const std::string::size_type slash = path.rfind('/');
  const std::string dir =
      slash == std::string::npos
          ? std::string(".")
          : (slash == 0 ? std::string("/") : path.substr(0, slash));
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd >= 0) {
    ::fsync(fd);
    ::close(fd);
  }
}

bool IsDirectory(const std::string& path) {
  std::error_code ec;
  return std::filesystem::is_directory(path, ec);
}

bool SameFile(const std::string& a, const std::string& b) {
  if (a == b) return true;
  std::error_code ec_a, ec_b;
  const std::filesystem::path ca = std::filesystem::weakly_canonical(a, ec_a);
  const std::filesystem::path cb = std::filesystem::weakly_canonical(b, ec_b);
  return !ec_a && !ec_b && ca == cb;
}

json AxesJson(const Eigen::Matrix3d& a) {
  return {{"x", internal::JsonVector(a.col(0).normalized())},
          {"y", internal::JsonVector(a.col(1).normalized())},
          {"z", internal::JsonVector(a.col(2).normalized())}};
}

// Q's 3 rows (machine x, y, z) of 6 columns in the order of m(p).
json QuadraticJson(const Eigen::Matrix<double, 3, 6>& q) {
  json rows = json::array();
  for (int i = 0; i < 3; ++i) {
    std::vector<double> row(6);
    for (int j = 0; j < 6; ++j) row[j] = q(i, j);
    rows.push_back(internal::JsonNumbers(row));
  }
  return rows;
}

}  // namespace

std::string TruthToJson(const sim::Truth& truth, const sim::ScanPlan& plan,
                        const sim::ErrorModel& errors) {
  const sim::TruthFrame frame0 = truth.FrameOf(0);
  const Eigen::Matrix3d& a = frame0.machine_from_probe;
  json offsets = json::array();
  for (const Eigen::Vector3d& o : truth.offset_in_machine) {
    offsets.push_back(internal::JsonVector(o));
  }
  json orientations = json::array();
  for (int k = 0; k < truth.NumOrientations(); ++k) {
    const sim::TruthFrame frame = truth.FrameOf(k);
    orientations.push_back(
        {{"index", k},
         {"matrix", internal::JsonMatrix(frame.machine_from_probe)},
         {"axes", AxesJson(frame.machine_from_probe)},
         {"gains", internal::JsonVector(
                       frame.machine_from_probe.colwise().norm().transpose())},
         {"quadratic", QuadraticJson(frame.quadratic)},
         {"tip_radius", internal::JsonNumber(frame.tip_radius)},
         {"offset", internal::JsonVector(truth.offset_in_machine[k])}});
  }
  const char* orientation_model =
      truth.TipRadiiDiffer()  ? "tip"
      : truth.FramesDiffer() ? "frame"
                              : "offset";
  const bool exactly_consistent =
      errors.scale_noise_mm == 0.0 && errors.probe_noise_mm == 0.0 &&
      errors.form_error_mm == 0.0 && errors.lobing_amplitude_mm == 0.0;
  json doc = {
      {"format", "probecal-truth"},
      {"version", 1},
      {"format_version", 2},
      {"sphere_radius", internal::JsonNumber(truth.sphere_radius)},
      {"tip_radius", internal::JsonNumber(frame0.tip_radius)},
      {"sphere_center", internal::JsonVector(truth.sphere_center)},
      {"matrix", internal::JsonMatrix(a)},
      {"axes", AxesJson(a)},
      {"gains", internal::JsonVector(a.colwise().norm().transpose())},
      {"quadratic", QuadraticJson(frame0.quadratic)},
      {"offsets", offsets},
      {"orientation_model", orientation_model},
      {"orientations", orientations},
      {"plan",
       {{"points_per_circle", plan.points_per_circle},
        {"great_circles", plan.great_circles},
        {"latitude_elevations_deg",
         internal::JsonNumbers(plan.latitude_elevations_deg)},
        {"depths_mm", internal::JsonNumbers(plan.depths_mm)},
        {"friction_ratio", internal::JsonNumber(plan.friction_ratio)},
        {"compliance_in_probe", internal::JsonVector(plan.compliance_in_probe)},
        {"stem_direction", internal::JsonVector(plan.stem_direction)},
        {"stem_half_angle_deg", internal::JsonNumber(plan.stem_half_angle_deg)},
        {"num_circles", plan.NumCircles()}}},
      {"errors",
       {{"seed", errors.seed},
        {"path_sigma_mm", internal::JsonNumber(errors.path_sigma_mm)},
        {"touch_sigma_mm", internal::JsonNumber(errors.touch_sigma_mm)},
        {"scale_noise_mm", internal::JsonNumber(errors.scale_noise_mm)},
        {"probe_noise_mm", internal::JsonNumber(errors.probe_noise_mm)},
        {"form_error_mm", internal::JsonNumber(errors.form_error_mm)},
        {"lobing_amplitude_mm",
         internal::JsonNumber(errors.lobing_amplitude_mm)},
        {"lobing_order", errors.lobing_order},
        {"exactly_consistent", exactly_consistent}}},
  };
  return doc.dump(2) + "\n";
}

Status WriteTruthJson(const std::string& path, const sim::Truth& truth,
                      const sim::ScanPlan& plan,
                      const sim::ErrorModel& errors) {
  const Status valid = Validate(truth, plan, errors);
  if (!valid.ok()) {
    return Status::InvalidArgument("WriteTruthJson: " + valid.message());
  }
  return WriteFileAtomically(path, TruthToJson(truth, plan, errors));
}

Status WriteSimulationFiles(const std::string& data_path, const Dataset& data,
                            const std::string& truth_path,
                            const sim::Truth& truth, const sim::ScanPlan& plan,
                            const sim::ErrorModel& errors) {
  const bool with_truth = !truth_path.empty();
  if (with_truth) {
    const Status valid = Validate(truth, plan, errors);
    if (!valid.ok()) return valid;
    if (SameFile(data_path, truth_path)) {
      return Status::InvalidArgument(
          "the data set and the truth name the "
          "same file '" +
          data_path + "'");
    }
  }
  for (const std::string* path : {&data_path, &truth_path}) {
    if (!path->empty() && IsDirectory(*path)) {
      return Status::IoError("cannot write '" + *path + "': is a directory");
    }
  }
  if (!with_truth) return WriteDatasetCsv(data_path, data);

  const std::string staged = StagingPath(truth_path);
  Status status = WriteFileAtomically(staged, TruthToJson(truth, plan, errors));
  if (!status.ok()) {
    return Status(status.code(),
                  status.message() + " (staging '" + truth_path + "')");
  }
  status = WriteDatasetCsv(data_path, data);
  if (!status.ok()) {
    std::remove(staged.c_str());
    return status;
  }
  if (std::rename(staged.c_str(), truth_path.c_str()) != 0) {
    const int error = errno;
    std::remove(staged.c_str());
    std::remove(data_path.c_str());
    return Status::IoError("cannot replace '" + truth_path +
                           "': " + std::strerror(error) + " (removed '" +
                           data_path + "' again)");
  }
  SyncDirectoryOf(truth_path);
  return Status::Ok();
}

}  // namespace probecal
