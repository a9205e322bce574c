// Writing SVG text: printf-style formatting, XML escaping, and the few
// elements the report draws (text, line, rect, polyline), with coordinates
// to 0.1 pixel.
#ifndef PROBECAL_SRC_IO_SVG_WRITER_H_
#define PROBECAL_SRC_IO_SVG_WRITER_H_

#include <Eigen/Core>
#include <string>
#include <string_view>
#include <vector>

namespace probecal::internal {

// printf into a string, cut to 511 bytes ("" on an encoding error).
std::string StringPrintf(const char* fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 1, 2)))
#endif
    ;

// `s` as XML character data or attribute value: the five special characters
// as entities, control characters XML 1.0 does not admit (all but tab, LF
// and CR) as '?'.
std::string EscapeXml(std::string_view s);

// An SVG body being written. `attrs` arguments are written verbatim (the
// caller's attribute text, e.g. R"(fill="#555555")").
class Svg {
 public:
  // `s` verbatim.
  void Raw(std::string_view s) { out_ += s; }
  // <text x y attrs>text</text>, `text` escaped.
  void Text(double x, double y, std::string_view text,
            std::string_view attrs = {});
  void Line(double x1, double y1, double x2, double y2, std::string_view attrs);
  void Rect(double x, double y, double w, double h, std::string_view attrs);
  // An unfilled polyline through `points` (pixels); nothing for fewer than
  // two points.
  void Polyline(const std::vector<Eigen::Vector2d>& points,
                std::string_view attrs);

  const std::string& str() const { return out_; }

 private:
  std::string out_;
};

}  // namespace probecal::internal

#endif  // PROBECAL_SRC_IO_SVG_WRITER_H_
