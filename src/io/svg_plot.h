// A plot's frame in an SVG: the mapping from data to pixels, and the frame,
// grid lines and tick labels drawn around it.
#ifndef PROBECAL_SRC_IO_SVG_PLOT_H_
#define PROBECAL_SRC_IO_SVG_PLOT_H_

#include <algorithm>
#include <string>

#include "io/svg_writer.h"

namespace probecal::internal {

// 1, 2 or 5 times a power of ten, at least x (> 0).
double NiceStep(double x);

// A tick label with as many decimals as the step needs; no "-0".
std::string TickLabel(double v, double step);

// A plot's frame (pixels) and its data ranges; y grows upwards.
struct Plot {
  double left, top, width, height;  // pixels
  double x_min, x_max, y_min, y_max;

  double X(double v) const {
    return left + (v - x_min) / (x_max - x_min) * width;
  }
  double Y(double v) const {
    return top + height - (v - y_min) / (y_max - y_min) * height;
  }
  double ClampY(double v) const { return std::clamp(v, y_min, y_max); }
};

// The frame's background and border.
void DrawFrame(Svg* svg, const Plot& p);

// Horizontal grid lines at multiples of `step` with labels on the left, the
// zero line darker; for a symmetric or positive y range.
void DrawYTicks(Svg* svg, const Plot& p, double step);

// Vertical grid lines at multiples of `step`, labelled below at multiples of
// `label_step`.
void DrawXTicks(Svg* svg, const Plot& p, double step, double label_step);

}  // namespace probecal::internal

#endif  // PROBECAL_SRC_IO_SVG_PLOT_H_
