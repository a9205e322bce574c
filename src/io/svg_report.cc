#include "probecal/io/svg_report.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <map>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "io/svg_plot.h"
#include "io/svg_report_header.h"
#include "io/svg_report_style.h"
#include "io/svg_residual_plots.h"
#include "io/svg_writer.h"
#include "probecal/io/atomic_file.h"

namespace probecal {

using internal::kGrey;
using internal::kRed;
using internal::kReportMargin;
using internal::kReportWidth;
using internal::ResidualGroup;
using internal::StringPrintf;

std::string CalibrationReportSvg(const Dataset& dataset,
                                 const CalibrationResult& calibration,
                                 std::string_view title) {
  const CalibrationResult& r = calibration;
  internal::Svg body;
  std::vector<double> angles;
  const Status angle_status =
      ComputeGroupAngles(dataset, r.parameters, &angles);
  const bool have_residuals = !dataset.empty() &&
                              r.point_residuals.size() == dataset.size() &&
                              angle_status.ok();

  // Groups in id order, each sorted by angle.
  std::map<int, std::vector<std::size_t>> by_id;
  for (std::size_t i = 0; i < dataset.group.size(); ++i) {
    by_id[dataset.group[i]].push_back(i);
  }
  std::vector<ResidualGroup> groups;
  for (auto& [id, members] : by_id) {
    ResidualGroup g;
    g.id = id;
    g.points = std::move(members);
    if (have_residuals) {
      std::stable_sort(
          g.points.begin(), g.points.end(),
          [&](std::size_t a, std::size_t b) { return angles[a] < angles[b]; });
      double sum2 = 0.0;
      for (const std::size_t i : g.points) {
        sum2 += r.point_residuals[i] * r.point_residuals[i];
      }
      g.rms = std::sqrt(sum2 / static_cast<double>(g.points.size()));
    }
    groups.push_back(std::move(g));
  }

  double y =
      internal::DrawReportHeader(&body, dataset, r, groups.size(), title, 10.0);

  if (!have_residuals) {
    const std::string why =
        !angle_status.ok() ? "no plots: " + angle_status.message()
        : dataset.empty()
            ? std::string("no plots: the dataset is empty")
            : StringPrintf("no plots: %zu residuals for %zu points",
                           r.point_residuals.size(), dataset.size());
    body.Text(kReportMargin, y + 20, why,
              StringPrintf(R"(fill="%s" font-size="14")", kRed));
    y += 40;
  } else {
    std::vector<bool> is_outlier(dataset.size(), false);
    for (const std::size_t i : r.outliers) {
      if (i < is_outlier.size()) is_outlier[i] = true;
    }
    // The residual range: that of the points that are not outliers, so that
    // one wild point does not flatten the rest; outliers beyond it are drawn
    // at the edge with their values.
    double max_abs = 0.0;
    for (std::size_t i = 0; i < dataset.size(); ++i) {
      if (!is_outlier[i]) {
        max_abs = std::max(max_abs, std::abs(r.point_residuals[i]) * 1e3);
      }
    }
    if (!(max_abs > 0.0) || !std::isfinite(max_abs)) max_abs = 1e-3;
    const double step = internal::NiceStep(max_abs * 1.05 / 3.0);
    const double range = std::ceil(max_abs * 1.05 / step) * step;
    y = internal::DrawResidualAnglePlot(&body, dataset, r, angles, groups,
                                        is_outlier, range, step, y);
    y = internal::DrawResidualDepthPlot(&body, dataset, r, is_outlier, range,
                                        step, y);
    y = internal::DrawOrientationMeans(&body, r, y);
    y = internal::DrawResidualHistogram(&body, r, is_outlier, range, step, y);
  }
  body.Text(kReportMargin, y,
            "Angle: azimuth of each tip centre about its group's circle axis "
            "(the least-variance direction of the group's centred tip "
            "centres), zero at the machine axis least aligned with it.",
            StringPrintf(R"(fill="%s" font-size="10")", kGrey));
  y += 14;
  body.Text(kReportMargin, y,
            "Standard deviations are 1 sigma; red: not determined by these "
            "data (docs/physics.md P4). Written by probecal.",
            StringPrintf(R"(fill="%s" font-size="10")", kGrey));
  y += 16;

  std::string svg = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  svg += StringPrintf(
      "<svg xmlns=\"http://www.w3.org/2000/svg\" version=\"1.1\" "
      "width=\"%.0f\" height=\"%.0f\" viewBox=\"0 0 %.0f %.0f\" "
      "font-family=\"sans-serif\" font-size=\"12\">\n",
      kReportWidth, std::ceil(y), kReportWidth, std::ceil(y));
  svg += "<title>Probe calibration report";
  if (!title.empty()) svg += ": " + internal::EscapeXml(title);
  svg += "</title>\n";
  svg += StringPrintf(
      "<rect x=\"0\" y=\"0\" width=\"%.0f\" height=\"%.0f\" "
      "fill=\"#ffffff\"/>\n",
      kReportWidth, std::ceil(y));
  svg += body.str();
  svg += "</svg>\n";
  return svg;
}

Status WriteCalibrationReportSvg(const std::string& path,
                                 const Dataset& dataset,
                                 const CalibrationResult& calibration,
                                 std::string_view title) {
  return WriteFileAtomically(path,
                             CalibrationReportSvg(dataset, calibration, title));
}

}  // namespace probecal
