// `probecal fit-sphere POINTS.csv [--radius MM] [--json OUT.json]`: the
// least-squares (geometric, Gaussian) sphere of a point file, as ISO 10360-6
// and the NIST Algorithm Testing System define it (src/sphere_fit.cc), to
// check a reference sphere or compare with other software.
#include "fit_sphere.h"

#include <CLI/CLI.hpp>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "exit_codes.h"
#include "max_points_option.h"
#include "probecal/io/atomic_file.h"
#include "probecal/io/csv.h"
#include "probecal/io/points_csv.h"
#include "probecal/sphere_fit.h"

namespace probecal::cli {
namespace {

struct FitSphereOptions {
  std::string points_path;
  std::optional<double> radius;  // fixed radius, mm
  std::string json_path;
  std::size_t max_points = kDefaultMaxPoints;  // --max-points
};

// The shortest decimal that reads back to the same double: the output loses
// nothing, so it can be compared with other software to the last bit.
std::string Shortest(double v) {
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, v);
  return std::string(buffer, result.ptr);
}

std::string FitJson(const SphereFit& fit, std::size_t count, bool fixed) {
  return "{\n  \"center\": [" + Shortest(fit.center.x()) + ", " +
         Shortest(fit.center.y()) + ", " + Shortest(fit.center.z()) +
         "],\n  \"radius\": " + Shortest(fit.radius) +
         ",\n  \"radius_fixed\": " + (fixed ? "true" : "false") +
         ",\n  \"rms\": " + Shortest(fit.rms) +
         ",\n  \"max_abs\": " + Shortest(fit.max_abs_residual) +
         ",\n  \"count\": " + std::to_string(count) +
         ",\n  \"iterations\": " + std::to_string(fit.iterations) + "\n}\n";
}

int RunFitSphere(const FitSphereOptions& o) {
  if (o.radius && !(*o.radius > 0.0 && std::isfinite(*o.radius))) {
    std::fprintf(stderr,
                 "probecal fit-sphere: --radius must be a positive, finite "
                 "number of mm, got %g\n",
                 *o.radius);
    return kExitBadInput;
  }
  std::vector<Eigen::Vector3d> points;
  // ReadPointsCsv reads the file whole: the limits are checked first.
  Status status =
      CheckCsvFileLimits(o.points_path, MaxPointsLimits(o.max_points));
  if (status.ok()) status = ReadPointsCsv(o.points_path, &points);
  if (!status.ok()) {
    std::fprintf(stderr, "probecal fit-sphere: %s\n", status.message().c_str());
    return kExitBadInput;
  }
  SphereFit fit;
  const SphereFitOptions options;
  status = o.radius ? FitSphereFixedRadius(points, *o.radius, options, &fit)
                    : FitSphere(points, options, &fit);
  if (!status.ok()) {
    std::fprintf(stderr, "probecal fit-sphere: %s: %s\n", o.points_path.c_str(),
                 status.message().c_str());
    return status.code() == StatusCode::kNumericalError ? kExitSolverFailed
                                                        : kExitBadInput;
  }
  if (!o.json_path.empty()) {
    status = WriteFileAtomically(
        o.json_path, FitJson(fit, points.size(), o.radius.has_value()));
    if (!status.ok()) {
      std::fprintf(stderr, "probecal fit-sphere: --json: %s\n",
                   status.message().c_str());
      return kExitBadInput;
    }
  }
  std::printf("%s: least-squares sphere, %s radius\n", o.points_path.c_str(),
              o.radius ? "fixed" : "free");
  std::printf("  center      %s, %s, %s mm\n", Shortest(fit.center.x()).c_str(),
              Shortest(fit.center.y()).c_str(),
              Shortest(fit.center.z()).c_str());
  std::printf("  radius      %s mm%s\n", Shortest(fit.radius).c_str(),
              o.radius ? " (fixed)" : "");
  std::printf("  diameter    %s mm\n", Shortest(2.0 * fit.radius).c_str());
  std::printf("  rms         %.6g mm\n", fit.rms);
  std::printf("  max |e|     %.6g mm\n", fit.max_abs_residual);
  std::printf("  count       %zu\n", points.size());
  std::printf("  iterations  %d\n", fit.iterations);
  return kExitOk;
}

}  // namespace

std::function<int()> SetupFitSphere(CLI::App& app) {
  auto o = std::make_shared<FitSphereOptions>();
  CLI::App* sub = app.add_subcommand(
      "fit-sphere",
      "Fit the least-squares (geometric) sphere to a point file x,y,z");
  sub->add_option("POINTS.csv", o->points_path,
                  "Point file: a header row x,y,z, then one point a row, mm")
      ->required();
  sub->add_option("--radius", o->radius,
                  "Fix the radius, mm (> 0), and fit the centre only");
  sub->add_option("--json", o->json_path,
                  "Write the fit as JSON (center [3], radius, rms, count, ...) "
                  "to this file");
  AddMaxPointsOption(sub, &o->max_points);
  sub->footer(
      "Minimises sum (|x_i - c| - r)^2, the ISO 10360-6 / NIST reference fit, "
      "started from the algebraic fit. Numbers are printed in the shortest "
      "form that reads back to the same double; rms and max |e| are of the "
      "residuals |x_i - c| - r.\n"
      "Examples:\n"
      "  probecal fit-sphere sphere.csv\n"
      "  probecal fit-sphere sphere.csv --radius 12.5 --json fit.json\n"
      "Exit codes: 0 fitted, 2 bad usage, a bad or unreadable file, too few "
      "points or points that cannot determine a sphere (coincident, "
      "collinear, coplanar), or a JSON file that cannot be written; 3 the fit "
      "did not converge.");
  return [o, sub]() -> int { return sub->parsed() ? RunFitSphere(*o) : -1; };
}

}  // namespace probecal::cli
