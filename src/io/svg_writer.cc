#include "io/svg_writer.h"

#include <algorithm>
#include <cstdarg>
#include <cstddef>
#include <cstdio>

namespace probecal::internal {

std::string StringPrintf(const char* fmt, ...) {
  char buffer[512];
  va_list args;
  va_start(args, fmt);
  const int n = std::vsnprintf(buffer, sizeof buffer, fmt, args);
  va_end(args);
  if (n < 0) return std::string();
  return std::string(buffer, std::min<std::size_t>(n, sizeof buffer - 1));
}

std::string EscapeXml(std::string_view s) {
  std::string out;
  out.reserve(s.size());
  for (const char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&apos;";
        break;
      default:
        // XML 1.0 admits no control characters but tab, LF and CR.
        if (static_cast<unsigned char>(c) < 0x20 && c != '\t' && c != '\n' &&
            c != '\r') {
          out += '?';
        } else {
          out += c;
        }
    }
  }
  return out;
}

void Svg::Text(double x, double y, std::string_view text,
               std::string_view attrs) {
  out_ += StringPrintf(R"(<text x="%.1f" y="%.1f")", x, y);
  if (!attrs.empty()) {
    out_ += ' ';
    out_ += attrs;
  }
  out_ += '>';
  out_ += EscapeXml(text);
  out_ += "</text>\n";
}

void Svg::Line(double x1, double y1, double x2, double y2,
               std::string_view attrs) {
  out_ += StringPrintf(R"(<line x1="%.1f" y1="%.1f" x2="%.1f" y2="%.1f" )", x1,
                       y1, x2, y2);
  out_ += attrs;
  out_ += "/>\n";
}

void Svg::Rect(double x, double y, double w, double h, std::string_view attrs) {
  out_ += StringPrintf(R"(<rect x="%.1f" y="%.1f" width="%.1f" height="%.1f" )",
                       x, y, w, h);
  out_ += attrs;
  out_ += "/>\n";
}

void Svg::Polyline(const std::vector<Eigen::Vector2d>& points,
                   std::string_view attrs) {
  if (points.size() < 2) return;
  std::string s = "<polyline fill=\"none\" ";
  s += attrs;
  s += " points=\"";
  for (const Eigen::Vector2d& p : points)
    s += StringPrintf("%.1f,%.1f ", p.x(), p.y());
  s.back() = '"';
  s += "/>\n";
  out_ += s;
}

}  // namespace probecal::internal
