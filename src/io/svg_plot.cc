#include "io/svg_plot.h"

#include <cmath>

namespace probecal::internal {

double NiceStep(double x) {
  const double p = std::pow(10.0, std::floor(std::log10(x)));
  const double f = x / p;
  return (f <= 1.0 ? 1.0 : f <= 2.0 ? 2.0 : f <= 5.0 ? 5.0 : 10.0) * p;
}

std::string TickLabel(double v, double step) {
  if (std::abs(v) < 1e-9 * step) v = 0.0;  // No "-0".
  if (step < 1e-4 || step >= 1e6) return StringPrintf("%g", v);
  const int decimals =
      std::max(0, static_cast<int>(-std::floor(std::log10(step) + 1e-9)));
  return StringPrintf("%.*f", decimals, v);
}

void DrawFrame(Svg* svg, const Plot& p) {
  svg->Rect(p.left, p.top, p.width, p.height,
            R"(fill="#fafafa" stroke="#999999")");
}

void DrawYTicks(Svg* svg, const Plot& p, double step) {
  const int first = static_cast<int>(std::ceil(p.y_min / step - 1e-9));
  const int last = static_cast<int>(std::floor(p.y_max / step + 1e-9));
  for (int k = first; k <= last; ++k) {
    const double v = k * step;
    const double y = p.Y(v);
    svg->Line(p.left, y, p.left + p.width, y,
              k == 0 ? R"(stroke="#888888" stroke-width="1")"
                     : R"(stroke="#e3e3e3" stroke-width="1")");
    svg->Text(p.left - 6, y + 4, TickLabel(v, step),
              R"(font-size="11" text-anchor="end")");
  }
}

void DrawXTicks(Svg* svg, const Plot& p, double step, double label_step) {
  const int first = static_cast<int>(std::ceil(p.x_min / step - 1e-9));
  const int last = static_cast<int>(std::floor(p.x_max / step + 1e-9));
  for (int k = first; k <= last; ++k) {
    const double v = k * step;
    const double x = p.X(v);
    svg->Line(x, p.top, x, p.top + p.height,
              R"(stroke="#e3e3e3" stroke-width="1")");
    const double ratio = v / label_step;
    if (std::abs(ratio - std::round(ratio)) < 1e-6) {
      svg->Text(x, p.top + p.height + 16, TickLabel(v, label_step),
                R"(font-size="11" text-anchor="middle")");
    }
  }
}

}  // namespace probecal::internal
