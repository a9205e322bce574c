#include "io/svg_residual_plots.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <string>
#include <vector>

#include "io/svg_plot.h"
#include "io/svg_report_style.h"

namespace probecal::internal {
namespace {

// A panel's bold title at the left and, if given, a grey note at the right
// end of the plot; returns where the plot starts.
double DrawPanelHeading(Svg* svg, const std::string& title,
                        const std::string& note, double y) {
  svg->Text(kReportMargin, y + 16, title,
            R"(font-size="15" font-weight="bold")");
  if (!note.empty()) {
    svg->Text(
        kPlotLeft + kPlotWidth, y + 16, note,
        StringPrintf(R"(fill="%s" font-size="11" text-anchor="end")", kGrey));
  }
  return y + 30;
}

constexpr double kPi = 3.14159265358979323846;

// Groups past this many are summarised in the legend ("... N more").
constexpr std::size_t kMaxLegendGroups = 480;

// The group legend in columns across the page from `y` (swatch, id, rms);
// returns the y below it.
double DrawGroupLegendBelow(Svg* svg, const std::vector<ResidualGroup>& groups,
                            double y) {
  constexpr double kCellWidth = 128.0;
  constexpr double kRow = 15.0;
  const double left = kPlotLeft;
  const std::size_t columns = static_cast<std::size_t>(
      (kReportWidth - kReportMargin - left) / kCellWidth);
  svg->Text(left, y,
            StringPrintf("%zu groups: id and rms (\xC2\xB5m), in the traces' "
                         "colours",
                         groups.size()),
            StringPrintf(R"(fill="%s" font-size="11")", kGrey));
  y += 16;
  const std::size_t shown = std::min(groups.size(), kMaxLegendGroups);
  svg->Raw("<g class=\"legend\">\n");
  for (std::size_t g = 0; g < shown; ++g) {
    const double x = left + static_cast<double>(g % columns) * kCellWidth;
    const std::size_t row = g / columns;
    const double row_y = y + static_cast<double>(row) * kRow;
    svg->Line(x, row_y - 4, x + 14, row_y - 4,
              StringPrintf(R"(stroke="%s" stroke-width="3")",
                           TraceColor(g).c_str()));
    svg->Text(x + 18, row_y,
              StringPrintf("%-5d%8.3f", groups[g].id, groups[g].rms * 1e3),
              std::string(kMono) + R"( font-size="11" xml:space="preserve")");
  }
  svg->Raw("</g>\n");
  const std::size_t rows = (shown + columns - 1) / columns;
  y += static_cast<double>(rows) * kRow;
  if (shown < groups.size()) {
    svg->Text(left, y,
              StringPrintf("... %zu more groups", groups.size() - shown),
              StringPrintf(R"(fill="%s" font-size="11")", kGrey));
    y += kRow;
  }
  return y + 24;
}

// An error bar at x from lo to hi (pixels) with caps.
void ErrorBar(Svg* svg, double x, double lo, double hi, double cap) {
  svg->Line(x, lo, x, hi, "");
  svg->Line(x - cap, lo, x + cap, lo, "");
  svg->Line(x - cap, hi, x + cap, hi, "");
}

}  // namespace

double DrawResidualAnglePlot(Svg* svg, const Dataset& dataset,
                             const CalibrationResult& r,
                             const std::vector<double>& angles,
                             const std::vector<ResidualGroup>& groups,
                             const std::vector<bool>& is_outlier,
                             double range_um, double step_um, double y) {
  y = DrawPanelHeading(
      svg, "Residual along each group",
      "e = |s + A p + offset - c| - (R + r), one trace per group", y);
  const Plot p{kPlotLeft, y,     kPlotWidth, 320.0,
               -180.0,    180.0, -range_um,  range_um};
  DrawFrame(svg, p);
  DrawXTicks(svg, p, 45.0, 90.0);
  DrawYTicks(svg, p, step_um);
  svg->Text(p.left + p.width / 2, p.top + p.height + 34,
            "angle along the group (degrees)",
            R"(font-size="12" text-anchor="middle")");
  svg->Text(26, p.top + p.height / 2, "residual e (\xC2\xB5m)",
            StringPrintf("font-size=\"12\" text-anchor=\"middle\" "
                         "transform=\"rotate(-90 26 %.1f)\"",
                         p.top + p.height / 2));

  // Traces, clipped to the frame.
  svg->Raw(
      StringPrintf("<clipPath id=\"angle-plot\"><rect x=\"%.1f\" y=\"%.1f\" "
                   "width=\"%.1f\" height=\"%.1f\"/></clipPath>\n",
                   p.left, p.top, p.width, p.height));
  const bool markers = dataset.size() <= 4000;
  for (std::size_t g = 0; g < groups.size(); ++g) {
    const ResidualGroup& group = groups[g];
    const std::string colour = TraceColor(g);
    svg->Raw(
        StringPrintf("<g class=\"trace\" data-group=\"%d\" stroke=\"%s\" "
                     "fill=\"%s\" clip-path=\"url(#angle-plot)\">\n",
                     group.id, colour.c_str(), colour.c_str()));
    svg->Raw(StringPrintf(
        "<title>group %d: %zu points, rms %.4f \xC2\xB5m</title>\n", group.id,
        group.points.size(), group.rms * 1e3));
    // Break the line across large gaps in angle (partial arcs).
    std::vector<double> gaps;
    for (std::size_t j = 1; j < group.points.size(); ++j) {
      gaps.push_back(angles[group.points[j]] - angles[group.points[j - 1]]);
    }
    double median_gap = 0.0;
    if (!gaps.empty()) {
      std::vector<double> sorted = gaps;
      std::nth_element(
          sorted.begin(),
          sorted.begin() + static_cast<std::ptrdiff_t>(sorted.size() / 2),
          sorted.end());
      median_gap = sorted[sorted.size() / 2];
    }
    const double break_gap = std::max(30.0, 5.0 * median_gap);
    // Dense groups: per pixel column, the lowest and highest residual, so
    // the envelope is drawn exactly with a bounded number of vertices.
    const bool dense =
        group.points.size() > 2 * static_cast<std::size_t>(p.width);
    std::vector<Eigen::Vector2d> line;
    auto flush = [&]() {
      svg->Polyline(line,
                    "stroke-width=\"1.1\" stroke-opacity=\"0.85\" "
                    "stroke-linejoin=\"round\"");
      line.clear();
    };
    int column = -1;
    double column_lo = 0.0, column_hi = 0.0;
    for (std::size_t j = 0; j < group.points.size(); ++j) {
      const std::size_t i = group.points[j];
      if (j > 0 && gaps[j - 1] > break_gap) {
        if (dense && column >= 0) {
          line.emplace_back(column + 0.5, p.Y(column_lo));
          line.emplace_back(column + 0.5, p.Y(column_hi));
          column = -1;
        }
        flush();
      }
      const double x = p.X(angles[i]);
      const double e = p.ClampY(r.point_residuals[i] * 1e3);
      if (!dense) {
        line.emplace_back(x, p.Y(e));
        continue;
      }
      const int c = static_cast<int>(std::floor(x));
      if (c != column) {
        if (column >= 0) {
          line.emplace_back(column + 0.5, p.Y(column_lo));
          line.emplace_back(column + 0.5, p.Y(column_hi));
        }
        column = c;
        column_lo = column_hi = e;
      } else {
        column_lo = std::min(column_lo, e);
        column_hi = std::max(column_hi, e);
      }
    }
    if (dense && column >= 0) {
      line.emplace_back(column + 0.5, p.Y(column_lo));
      line.emplace_back(column + 0.5, p.Y(column_hi));
    }
    flush();
    if (markers) {
      std::string dots;
      for (const std::size_t i : group.points) {
        if (is_outlier[i]) continue;
        dots += StringPrintf(R"(<circle cx="%.1f" cy="%.1f" r="1.8"/>)",
                             p.X(angles[i]),
                             p.Y(p.ClampY(r.point_residuals[i] * 1e3)));
      }
      svg->Raw("<g stroke=\"none\">" + dots + "</g>\n");
    }
    svg->Raw("</g>\n");
  }

  // Outliers: ringed in red; beyond the range, a triangle at the edge with
  // the value.
  svg->Raw(
      StringPrintf("<g class=\"outliers\" stroke=\"%s\" fill=\"none\" "
                   "stroke-width=\"1.8\">\n",
                   kRed));
  const bool label_outliers = r.outliers.size() <= 20;
  for (const std::size_t i : r.outliers) {
    if (i >= dataset.size()) continue;
    const double e = r.point_residuals[i] * 1e3;
    const double x = p.X(angles[i]);
    const std::string tip =
        StringPrintf("<title>point %zu, group %d: e = %.4f \xC2\xB5m</title>",
                     i, dataset.group[i], e);
    if (e >= p.y_min && e <= p.y_max) {
      svg->Raw(
          StringPrintf("<circle class=\"outlier\" data-point=\"%zu\" "
                       "cx=\"%.1f\" cy=\"%.1f\" r=\"5\">%s</circle>\n",
                       i, x, p.Y(e), tip.c_str()));
    } else {
      const double edge = e > 0 ? p.top : p.top + p.height;
      const double dir = e > 0 ? 1.0 : -1.0;  // apex towards the value
      svg->Raw(StringPrintf(
          "<path class=\"outlier\" data-point=\"%zu\" "
          "d=\"M%.1f,%.1f l-5,%.1f h10 z\" fill=\"%s\">%s</path>\n",
          i, x, edge, 9.0 * dir, kRed, tip.c_str()));
      if (label_outliers) {
        svg->Text(
            x + 7, edge + (e > 0 ? 10.0 : -3.0), StringPrintf("%.3g", e),
            StringPrintf(R"(fill="%s" stroke="none" font-size="10")", kRed));
      }
    }
  }
  svg->Raw("</g>\n");

  // Legend: one row per group beside the plot or, for more groups than fit
  // there, in columns under it.
  const double lx = p.left + p.width + 16;
  double ly = p.top + 10;
  const std::size_t capacity = static_cast<std::size_t>((p.height - 40) / 15.0);
  const bool beside = groups.size() <= capacity;
  double bottom = p.top + p.height + 50;
  if (beside) {
    svg->Text(
        lx + 22, ly, "group points  rms/\xC2\xB5m",
        StringPrintf(R"(%s fill="%s" font-size="11" xml:space="preserve")",
                     kMono, kGrey));
    ly += 16;
    for (std::size_t g = 0; g < groups.size(); ++g) {
      svg->Line(lx, ly - 4, lx + 16, ly - 4,
                StringPrintf(R"(stroke="%s" stroke-width="2.5")",
                             TraceColor(g).c_str()));
      svg->Text(lx + 22, ly,
                StringPrintf("%-5d%7zu%9.3f", groups[g].id,
                             groups[g].points.size(), groups[g].rms * 1e3),
                std::string(kMono) + R"( font-size="11" xml:space="preserve")");
      ly += 15;
    }
  } else {
    bottom = DrawGroupLegendBelow(svg, groups, p.top + p.height + 52);
  }
  if (!r.outliers.empty()) {
    ly += 6;
    svg->Raw(
        StringPrintf("<circle cx=\"%.1f\" cy=\"%.1f\" r=\"5\" fill=\"none\" "
                     "stroke=\"%s\" stroke-width=\"1.8\"/>\n",
                     lx + 8, ly - 4, kRed));
    svg->Text(lx + 22, ly, StringPrintf("outlier (%zu)", r.outliers.size()),
              StringPrintf(R"(fill="%s" font-size="11")", kRed));
  }
  return bottom;
}

double DrawResidualHistogram(Svg* svg, const CalibrationResult& r,
                             const std::vector<bool>& is_outlier,
                             double range_um, double step_um, double y) {
  const std::vector<double>& e = r.point_residuals;
  y = DrawPanelHeading(svg, "Distribution of the residuals", "", y);

  // Bins over the plotted range; values beyond it are outliers, drawn as
  // ticks at the edge.
  std::size_t inliers = 0;
  double sum = 0.0, sum2 = 0.0;
  for (std::size_t i = 0; i < e.size(); ++i) {
    if (is_outlier[i]) continue;
    ++inliers;
    sum += e[i] * 1e3;
  }
  const double mean = inliers > 0 ? sum / inliers : 0.0;
  for (std::size_t i = 0; i < e.size(); ++i) {
    if (!is_outlier[i]) sum2 += (e[i] * 1e3 - mean) * (e[i] * 1e3 - mean);
  }
  const double sd = inliers > 1 ? std::sqrt(sum2 / (inliers - 1)) : 0.0;
  const int bins = std::clamp(
      static_cast<int>(std::lround(std::sqrt(static_cast<double>(e.size())))),
      8, 60);
  const double bin_width = 2.0 * range_um / bins;
  std::vector<std::size_t> counts(bins, 0);
  std::size_t beyond = 0;
  for (const double v : e) {
    const double u = v * 1e3;
    if (u < -range_um || u > range_um) {
      ++beyond;
      continue;
    }
    const int b =
        std::min(bins - 1, static_cast<int>((u + range_um) / bin_width));
    ++counts[std::max(b, 0)];
  }
  const std::size_t max_count =
      std::max<std::size_t>(1, *std::max_element(counts.begin(), counts.end()));
  double peak = static_cast<double>(max_count);
  if (sd > 0.0) {
    peak = std::max(peak, inliers * bin_width / (sd * std::sqrt(2.0 * kPi)));
  }
  const double count_step = NiceStep(peak / 4.0);
  const double count_max = std::ceil(peak * 1.05 / count_step) * count_step;
  const Plot p{kPlotLeft, y,        kPlotWidth, 200.0,
               -range_um, range_um, 0.0,        count_max};
  DrawFrame(svg, p);
  DrawYTicks(svg, p, count_step);
  {
    // x ticks at the residual plot's y ticks.
    const int last = static_cast<int>(std::floor(range_um / step_um + 1e-9));
    for (int k = -last; k <= last; ++k) {
      const double x = p.X(k * step_um);
      svg->Line(x, p.top + p.height, x, p.top + p.height + 4,
                "stroke=\"#888888\"");
      svg->Text(x, p.top + p.height + 16, TickLabel(k * step_um, step_um),
                R"(font-size="11" text-anchor="middle")");
    }
  }
  svg->Text(p.left + p.width / 2, p.top + p.height + 34,
            "residual e (\xC2\xB5m)", R"(font-size="12" text-anchor="middle")");
  svg->Text(26, p.top + p.height / 2, "points",
            StringPrintf("font-size=\"12\" text-anchor=\"middle\" "
                         "transform=\"rotate(-90 26 %.1f)\"",
                         p.top + p.height / 2));
  svg->Raw(
      "<g class=\"histogram\" fill=\"#4e79a7\" fill-opacity=\"0.85\" "
      "stroke=\"#ffffff\" stroke-width=\"0.5\">\n");
  for (int b = 0; b < bins; ++b) {
    if (counts[b] == 0) continue;
    const double x0 = p.X(-range_um + b * bin_width);
    const double x1 = p.X(-range_um + (b + 1) * bin_width);
    const double y1 = p.Y(static_cast<double>(counts[b]));
    svg->Raw(StringPrintf(
        "<rect x=\"%.1f\" y=\"%.1f\" width=\"%.1f\" "
        "height=\"%.1f\"><title>%zu points in [%.4g, %.4g) "
        "\xC2\xB5m</title></rect>\n",
        x0, y1, x1 - x0, p.top + p.height - y1, counts[b],
        -range_um + b * bin_width, -range_um + (b + 1) * bin_width));
  }
  svg->Raw("</g>\n");
  // The normal density of the inliers' mean and sd, as counts per bin.
  if (sd > 0.0) {
    std::vector<Eigen::Vector2d> curve;
    for (int k = 0; k <= 200; ++k) {
      const double u = -range_um + 2.0 * range_um * k / 200.0;
      const double z = (u - mean) / sd;
      const double density = inliers * bin_width * std::exp(-0.5 * z * z) /
                             (sd * std::sqrt(2.0 * kPi));
      curve.emplace_back(p.X(u), p.Y(density));
    }
    svg->Polyline(
        curve, R"(stroke="#222222" stroke-width="1.2" stroke-dasharray="5,3")");
  }
  // Outliers as red ticks under the axis.
  svg->Raw(StringPrintf("<g stroke=\"%s\" stroke-width=\"2\">\n", kRed));
  for (const std::size_t i : r.outliers) {
    if (i >= e.size()) continue;
    const double u = std::clamp(e[i] * 1e3, -range_um, range_um);
    const double x = p.X(u);
    svg->Line(x, p.top + p.height - 10, x, p.top + p.height, "");
  }
  svg->Raw("</g>\n");

  // Notes on the right.
  const double nx = p.left + p.width + 16;
  double ny = p.top + 14;
  auto note = [&](const std::string& text, const char* colour = nullptr) {
    svg->Text(
        nx, ny, text,
        StringPrintf(R"(fill="%s" font-size="11")", colour ? colour : kGrey));
    ny += 15;
  };
  note(StringPrintf("%zu points, %d bins", e.size(), bins));
  note(StringPrintf("bin %.3g \xC2\xB5m", bin_width));
  note(StringPrintf("mean %.4f \xC2\xB5m", std::abs(mean) < 5e-5 ? 0.0 : mean));
  note(StringPrintf("sd %.4f \xC2\xB5m", sd));
  note("dashed: normal density");
  note("with that mean and sd");
  if (!r.outliers.empty()) {
    ny += 6;
    note(StringPrintf("red ticks: %zu outlier%s", r.outliers.size(),
                      r.outliers.size() == 1 ? "" : "s"),
         kRed);
    if (beyond > 0) note(StringPrintf("(%zu beyond the range)", beyond), kRed);
  }
  return p.top + p.height + 50;
}

double DrawResidualDepthPlot(Svg* svg, const Dataset& dataset,
                             const CalibrationResult& r,
                             const std::vector<bool>& is_outlier,
                             double range_um, double step_um, double y) {
  y = DrawPanelHeading(svg, "Residual against the deflection",
                       "dark: mean of each depth band, bars \xC2\xB1"
                       "2 standard errors",
                       y);
  double max_depth = r.max_deflection;
  for (const Eigen::Vector3d& d : dataset.deflection_in_probe) {
    max_depth = std::max(max_depth, d.norm());
  }
  if (!(max_depth > 0.0) || !std::isfinite(max_depth)) max_depth = 1.0;
  const double depth_step = NiceStep(max_depth * 1.05 / 6.0);
  const double depth_max = std::ceil(max_depth * 1.05 / depth_step) * depth_step;
  const Plot p{kPlotLeft, y,         kPlotWidth, 240.0,
               0.0,       depth_max, -range_um,  range_um};
  DrawFrame(svg, p);
  DrawXTicks(svg, p, depth_step, depth_step);
  DrawYTicks(svg, p, step_um);
  svg->Text(p.left + p.width / 2, p.top + p.height + 34,
            "deflection |p| (mm)", R"(font-size="12" text-anchor="middle")");
  svg->Text(26, p.top + p.height / 2, "residual e (\xC2\xB5m)",
            StringPrintf("font-size=\"12\" text-anchor=\"middle\" "
                         "transform=\"rotate(-90 26 %.1f)\"",
                         p.top + p.height / 2));
  // The points, outliers left out (the angle plot marks them): a few as
  // dots, many as each pixel column's range.
  const std::size_t n =
      std::min(dataset.size(), r.point_residuals.size());
  std::string marks;
  if (n <= 4000) {
    for (std::size_t i = 0; i < n; ++i) {
      if (is_outlier[i]) continue;
      marks += StringPrintf(
          R"(<circle cx="%.1f" cy="%.1f" r="1.5"/>)",
          p.X(dataset.deflection_in_probe[i].norm()),
          p.Y(p.ClampY(r.point_residuals[i] * 1e3)));
    }
  } else {
    const std::size_t columns = static_cast<std::size_t>(p.width) + 1;
    std::vector<double> lo(columns, 0.0), hi(columns, 0.0);
    std::vector<bool> used(columns, false);
    for (std::size_t i = 0; i < n; ++i) {
      if (is_outlier[i]) continue;
      const double x = p.X(dataset.deflection_in_probe[i].norm()) - p.left;
      const std::size_t c = static_cast<std::size_t>(
          std::clamp(x, 0.0, static_cast<double>(columns - 1)));
      const double e = p.ClampY(r.point_residuals[i] * 1e3);
      lo[c] = used[c] ? std::min(lo[c], e) : e;
      hi[c] = used[c] ? std::max(hi[c], e) : e;
      used[c] = true;
    }
    for (std::size_t c = 0; c < columns; ++c) {
      if (!used[c]) continue;
      const double x = p.left + static_cast<double>(c) + 0.5;
      marks += StringPrintf(
          R"(<rect x="%.1f" y="%.1f" width="1" height="%.1f"/>)", x - 0.5,
          p.Y(hi[c]), std::max(1.0, p.Y(lo[c]) - p.Y(hi[c])));
    }
  }
  svg->Raw(R"(<g class="depth-points" fill="#9aa7b4" stroke="none">)" + marks +
           "</g>\n");
  // The depth bands' means: a segment over the band's |p| range, and the
  // error bar at its middle.
  svg->Raw(
      "<g class=\"depth-means\" stroke=\"#1b2a3a\" fill=\"#1b2a3a\" "
      "stroke-width=\"1.6\">\n");
  for (std::size_t b = 0; b < r.adequacy.by_depth.size(); ++b) {
    const ResidualBreakdown& band = r.adequacy.by_depth[b];
    const double mean = band.mean * 1e3;
    const double bar = 2.0 * band.se * 1e3;
    const double x0 = p.X(band.depth_min);
    const double x1 = std::max(p.X(band.depth_max), x0 + 2.0);
    const double xm = (x0 + x1) / 2.0;
    svg->Raw(StringPrintf(
        "<g class=\"depth-band\" data-band=\"%zu\"><title>|p| %.4f-%.4f mm: "
        "%zu points, mean %.4f \xC2\xB1 %.4f \xC2\xB5m (se), rms %.4f "
        "\xC2\xB5m</title>\n",
        b, band.depth_min, band.depth_max, band.count, mean, band.se * 1e3,
        band.rms * 1e3));
    svg->Line(x0, p.Y(p.ClampY(mean)), x1, p.Y(p.ClampY(mean)),
              R"(stroke-width="2.5")");
    ErrorBar(svg, xm, p.Y(p.ClampY(mean - bar)), p.Y(p.ClampY(mean + bar)),
             4.0);
    svg->Raw(StringPrintf(R"(<circle cx="%.1f" cy="%.1f" r="3"/>)", xm,
                          p.Y(p.ClampY(mean))));
    svg->Raw("</g>\n");
  }
  svg->Raw("</g>\n");
  if (r.adequacy.by_depth.empty()) {
    svg->Text(p.left + p.width + 16, p.top + 14, "no depth bands",
              StringPrintf(R"(fill="%s" font-size="11")", kGrey));
  } else {
    svg->Text(p.left + p.width + 16, p.top + 14,
              StringPrintf("%zu depth bands", r.adequacy.by_depth.size()),
              StringPrintf(R"(fill="%s" font-size="11")", kGrey));
  }
  return p.top + p.height + 50;
}

double DrawOrientationMeans(Svg* svg, const CalibrationResult& r, double y) {
  const std::vector<ResidualBreakdown>& parts = r.adequacy.by_orientation;
  if (parts.empty()) return y;
  y = DrawPanelHeading(svg, "Mean residual per head orientation",
                       "bars \xC2\xB1"
                       "2 standard errors; the offsets make each 0 in a fit",
                       y);
  double extent = 0.0;
  for (const ResidualBreakdown& o : parts) {
    extent = std::max(extent, std::abs(o.mean * 1e3) + 2.0 * o.se * 1e3);
  }
  if (!(extent > 0.0) || !std::isfinite(extent)) extent = 1e-3;
  const double step = NiceStep(extent * 1.1 / 2.0);
  const double range = std::ceil(extent * 1.1 / step) * step;
  const double count = static_cast<double>(parts.size());
  const Plot p{kPlotLeft, y,           kPlotWidth, 140.0,
               -0.5,      count - 0.5, -range,     range};
  DrawFrame(svg, p);
  DrawYTicks(svg, p, step);
  svg->Text(26, p.top + p.height / 2, "mean e (\xC2\xB5m)",
            StringPrintf("font-size=\"12\" text-anchor=\"middle\" "
                         "transform=\"rotate(-90 26 %.1f)\"",
                         p.top + p.height / 2));
  svg->Raw(
      "<g class=\"orientation-means\" stroke=\"#1b2a3a\" fill=\"#1b2a3a\" "
      "stroke-width=\"1.6\">\n");
  for (std::size_t k = 0; k < parts.size(); ++k) {
    const ResidualBreakdown& o = parts[k];
    const double x = p.X(static_cast<double>(k));
    const double mean = o.mean * 1e3;
    const double bar = 2.0 * o.se * 1e3;
    svg->Raw(StringPrintf(
        "<g class=\"orientation-mean\" data-orientation=\"%d\"><title>"
        "orientation %d: %zu points, mean %.4f \xC2\xB1 %.4f \xC2\xB5m (se), "
        "rms %.4f \xC2\xB5m</title>\n",
        o.id, o.id, o.count, mean, o.se * 1e3, o.rms * 1e3));
    ErrorBar(svg, x, p.Y(mean - bar), p.Y(mean + bar), 5.0);
    svg->Raw(StringPrintf(R"(<circle cx="%.1f" cy="%.1f" r="3.5"/>)", x,
                          p.Y(mean)));
    svg->Raw("</g>\n");
    svg->Text(x, p.top + p.height + 16, StringPrintf("%d", o.id),
              R"(font-size="11" text-anchor="middle")");
  }
  svg->Raw("</g>\n");
  svg->Text(p.left + p.width / 2, p.top + p.height + 34, "head orientation",
            R"(font-size="12" text-anchor="middle")");
  return p.top + p.height + 50;
}

}  // namespace probecal::internal
