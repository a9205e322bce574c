// The SVG report's page geometry and colours, shared by its parts (header,
// residual plots, the page around them).
#ifndef PROBECAL_SRC_IO_SVG_REPORT_STYLE_H_
#define PROBECAL_SRC_IO_SVG_REPORT_STYLE_H_

#include <cmath>
#include <cstddef>
#include <cstdio>
#include <string>

namespace probecal::internal {

// Page width, left and right margin, header line height (pixels).
inline constexpr double kReportWidth = 1000.0;
inline constexpr double kReportMargin = 24.0;
inline constexpr double kReportLine = 17.0;
// The plots' frame: left edge and width (pixels).
inline constexpr double kPlotLeft = 80.0;
inline constexpr double kPlotWidth = 720.0;

// Red marks outliers and undetermined quantities, and nothing else.
inline constexpr const char* kRed = "#c62828";
inline constexpr const char* kGreen = "#2e7d32";
inline constexpr const char* kGrey = "#555555";
inline constexpr const char* kMono = "font-family=\"monospace\"";

// The colour of the i-th trace: a qualitative palette without red for the
// first 12, then hues a golden angle apart (the hues near red skipped) at
// three lightnesses, so that no two of the first 300 traces share a colour
// and neighbours in the legend differ.
inline std::string TraceColor(std::size_t i) {
  static constexpr const char* kPalette[] = {
      "#1f77b4", "#ff7f0e", "#2ca02c", "#9467bd", "#8c564b", "#e377c2",
      "#17becf", "#bcbd22", "#7f7f7f", "#393b79", "#637939", "#8c6d31"};
  constexpr std::size_t kNamed = sizeof kPalette / sizeof kPalette[0];
  if (i < kNamed) return kPalette[i];
  const std::size_t k = i - kNamed;
  // Hue in [25, 335) degrees: red (0) and its neighbours stay for outliers.
  const double hue = 25.0 + std::fmod(11.0 + 137.507764 * k, 310.0);
  const double lightness[3] = {0.38, 0.52, 0.30};
  const double l = lightness[(k / 7) % 3];
  const double sat = 0.70;
  const double c = (1.0 - std::abs(2.0 * l - 1.0)) * sat;
  const double h = hue / 60.0;
  const double x = c * (1.0 - std::abs(std::fmod(h, 2.0) - 1.0));
  double rgb[3] = {0.0, 0.0, 0.0};
  const int sector = static_cast<int>(h);
  // Per 60-degree sector: which component is c and which is x.
  const int order[6][2] = {{0, 1}, {1, 0}, {1, 2}, {2, 1}, {2, 0}, {0, 2}};
  rgb[order[sector][0]] = c;
  rgb[order[sector][1]] = x;
  const double m = l - c / 2.0;
  char text[8];
  std::snprintf(text, sizeof text, "#%02x%02x%02x",
                static_cast<int>(std::lround((rgb[0] + m) * 255.0)),
                static_cast<int>(std::lround((rgb[1] + m) * 255.0)),
                static_cast<int>(std::lround((rgb[2] + m) * 255.0)));
  return text;
}

}  // namespace probecal::internal

#endif  // PROBECAL_SRC_IO_SVG_REPORT_STYLE_H_
