// The SVG report's page geometry and colours, shared by its parts (header,
// residual plots, the page around them).
#ifndef PROBECAL_SRC_IO_SVG_REPORT_STYLE_H_
#define PROBECAL_SRC_IO_SVG_REPORT_STYLE_H_

#include <cstddef>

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

// The colour of the i-th trace: a qualitative palette without red.
inline const char* TraceColor(std::size_t i) {
  static constexpr const char* kPalette[] = {
      "#1f77b4", "#ff7f0e", "#2ca02c", "#9467bd", "#8c564b", "#e377c2",
      "#17becf", "#bcbd22", "#7f7f7f", "#393b79", "#637939", "#8c6d31"};
  return kPalette[i % (sizeof kPalette / sizeof kPalette[0])];
}

}  // namespace probecal::internal

#endif  // PROBECAL_SRC_IO_SVG_REPORT_STYLE_H_
