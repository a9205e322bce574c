#include "probecal/io/svg_report.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstddef>
#include <cstdio>
#include <map>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include "probecal/core/apply.h"
#include "probecal/io/atomic_file.h"

namespace probecal {
namespace {

constexpr double kPi = 3.14159265358979323846;

std::string Format(const char* fmt, ...) {
  char buffer[512];
  va_list args;
  va_start(args, fmt);
  const int n = std::vsnprintf(buffer, sizeof buffer, fmt, args);
  va_end(args);
  if (n < 0) return std::string();
  return std::string(buffer, std::min<std::size_t>(n, sizeof buffer - 1));
}

// A number for the header: `fmt` if finite, else "n/a".
std::string Num(const char* fmt, double v) {
  return std::isfinite(v) ? Format(fmt, v) : std::string("n/a");
}

std::string Escape(std::string_view s) {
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

// --- Drawing helpers ----------------------------------------------------

// The colour of the i-th trace: a qualitative palette without red, which
// marks outliers and undetermined quantities.
const char* TraceColour(std::size_t i) {
  static constexpr const char* kPalette[] = {
      "#1f77b4", "#ff7f0e", "#2ca02c", "#9467bd", "#8c564b", "#e377c2",
      "#17becf", "#bcbd22", "#7f7f7f", "#393b79", "#637939", "#8c6d31"};
  return kPalette[i % (sizeof kPalette / sizeof kPalette[0])];
}

constexpr const char* kRed = "#c62828";
constexpr const char* kGreen = "#2e7d32";
constexpr const char* kGrey = "#555555";
constexpr const char* kMono = "font-family=\"monospace\"";

// 1, 2 or 5 times a power of ten, at least x (> 0).
double NiceStep(double x) {
  const double p = std::pow(10.0, std::floor(std::log10(x)));
  const double f = x / p;
  return (f <= 1.0 ? 1.0 : f <= 2.0 ? 2.0 : f <= 5.0 ? 5.0 : 10.0) * p;
}

// A tick label with as many decimals as the step needs.
std::string TickLabel(double v, double step) {
  if (std::abs(v) < 1e-9 * step) v = 0.0;  // No "-0".
  if (step < 1e-4 || step >= 1e6) return Format("%g", v);
  const int decimals =
      std::max(0, static_cast<int>(-std::floor(std::log10(step) + 1e-9)));
  return Format("%.*f", decimals, v);
}

class Svg {
 public:
  void Raw(std::string_view s) { out_ += s; }
  void Text(double x, double y, std::string_view text,
            std::string_view attrs = {}) {
    out_ += Format(R"(<text x="%.1f" y="%.1f")", x, y);
    if (!attrs.empty()) {
      out_ += ' ';
      out_ += attrs;
    }
    out_ += '>';
    out_ += Escape(text);
    out_ += "</text>\n";
  }
  void Line(double x1, double y1, double x2, double y2,
            std::string_view attrs) {
    out_ += Format(R"(<line x1="%.1f" y1="%.1f" x2="%.1f" y2="%.1f" )", x1, y1,
                   x2, y2);
    out_ += attrs;
    out_ += "/>\n";
  }
  void Rect(double x, double y, double w, double h, std::string_view attrs) {
    out_ += Format(R"(<rect x="%.1f" y="%.1f" width="%.1f" height="%.1f" )", x,
                   y, w, h);
    out_ += attrs;
    out_ += "/>\n";
  }
  const std::string& str() const { return out_; }

 private:
  std::string out_;
};

// A polyline through `points` (pixel coordinates).
void Polyline(Svg* svg, const std::vector<Eigen::Vector2d>& points,
              std::string_view attrs) {
  if (points.size() < 2) return;
  std::string s = "<polyline fill=\"none\" ";
  s += attrs;
  s += " points=\"";
  for (const Eigen::Vector2d& p : points)
    s += Format("%.1f,%.1f ", p.x(), p.y());
  s.back() = '"';
  s += "/>\n";
  svg->Raw(s);
}

// --- The header ---------------------------------------------------------

constexpr double kWidth = 1000.0;
constexpr double kMargin = 24.0;
constexpr double kLine = 17.0;

struct HeaderLayout {
  double label = kMargin;
  double value[3] = {262.0, 357.0, 452.0};  // right edges
  double sd[3] = {560.0, 628.0, 696.0};     // right edges
  double stat_label = 740.0;
  double stat_value = 846.0;
};

// One row of the calibration table: a label, up to three values with a unit,
// and their standard deviations with theirs; red marks undetermined cells.
struct Row {
  std::string label;
  int count = 0;  // values used, 0..3
  std::string value[3];
  std::string unit;
  std::string sd[3];
  std::string sd_unit;
  bool red[3] = {false, false, false};
};

void DrawRow(Svg* svg, const HeaderLayout& l, double y, const Row& row) {
  const bool any_red = row.red[0] || row.red[1] || row.red[2];
  svg->Text(l.label, y, row.label,
            any_red ? Format(R"(fill="%s" font-weight="bold")", kRed)
                    : Format("fill=\"%s\"", kGrey));
  for (int j = 0; j < row.count; ++j) {
    const std::string colour =
        row.red[j] ? Format(R"( fill="%s" font-weight="bold")", kRed) : "";
    svg->Text(l.value[j], y, row.value[j],
              std::string(kMono) + " text-anchor=\"end\"" + colour);
    if (!row.sd[j].empty()) {
      svg->Text(l.sd[j], y, row.sd[j],
                std::string(kMono) + " text-anchor=\"end\"" +
                    (row.red[j] ? colour : Format(" fill=\"%s\"", kGrey)));
    }
  }
  // Units beside the last value and the last sd of the row.
  if (!row.unit.empty() && row.count > 0) {
    svg->Text(l.value[row.count - 1] + 6, y, row.unit,
              Format("fill=\"%s\"", kGrey));
  }
  if (!row.sd_unit.empty() && row.count > 0) {
    svg->Text(l.sd[row.count - 1] + 6, y, row.sd_unit,
              Format("fill=\"%s\"", kGrey));
  }
}

// Draws the header from `y`; returns the y below it.
double DrawHeader(Svg* svg, const Dataset& dataset, const CalibrationResult& r,
                  std::size_t num_groups, std::string_view title, double y) {
  const HeaderLayout l;
  std::set<std::string> undetermined;
  for (const Undetermined& u : r.undetermined) undetermined.insert(u.quantity);
  auto is_red = [&](const std::string& name) {
    return undetermined.count(name) > 0;
  };

  // Heading and the verdict.
  svg->Text(kMargin, y + 22, "Probe calibration report",
            R"(font-size="22" font-weight="bold")");
  {
    const bool ok = r.determined && r.undetermined.empty();
    const std::string verdict =
        ok ? std::string("DETERMINED")
           : Format("NOT DETERMINED: %zu quantit%s", r.undetermined.size(),
                    r.undetermined.size() == 1 ? "y" : "ies");
    const double w = 20.0 + 9.6 * static_cast<double>(verdict.size());
    svg->Rect(kWidth - kMargin - w, y + 4, w, 26,
              Format(R"(rx="4" fill="%s")", ok ? kGreen : kRed));
    svg->Text(kWidth - kMargin - w / 2, y + 22, verdict,
              "fill=\"#ffffff\" font-size=\"14\" font-weight=\"bold\" "
              "text-anchor=\"middle\"");
  }
  y += 44;
  if (!title.empty()) {
    svg->Text(kMargin, y, title, Format(R"(fill="%s" font-size="13")", kGrey));
    y += 20;
  }
  y += 8;

  // Column heads.
  const double top = y;
  svg->Raw("<g font-size=\"12\">\n");
  const char* axis_names[3] = {"x", "y", "z"};
  for (int j = 0; j < 3; ++j) {
    svg->Text(
        l.value[j], y, axis_names[j],
        Format(R"(fill="%s" text-anchor="end" font-style="italic")", kGrey));
    svg->Text(
        l.sd[j], y, std::string("sd ") + axis_names[j],
        Format(R"(fill="%s" text-anchor="end" font-style="italic")", kGrey));
  }
  y += kLine;

  std::vector<Row> rows;
  {
    Row row;
    row.label = "model";
    row.count = 1;
    row.value[0] = core::ModelName(r.model);
    rows.push_back(row);
  }
  {
    Row row;
    row.label = "sphere radius R";
    row.count = 1;
    row.value[0] = Num("%.6f", r.sphere_radius);
    row.unit = "mm (given)";
    rows.push_back(row);
  }
  {
    Row row;
    row.label = "tip radius r";
    row.count = 1;
    row.value[0] = Num("%.6f", r.tip_radius);
    row.unit = "mm";
    row.sd[0] = Num("%.3f", r.tip_radius_sd * 1e3);
    row.sd_unit = "\xC2\xB5m";  // µm
    row.red[0] = is_red("tip_radius");
    rows.push_back(row);
  }
  {
    Row row;
    row.label = "sphere centre c";
    row.count = 3;
    for (int j = 0; j < 3; ++j) {
      row.value[j] = Num("%.6f", r.sphere_center(j));
      row.sd[j] = Num("%.3f", r.sphere_center_sd(j) * 1e3);
      row.red[j] = is_red("sphere_center[" + std::to_string(j) + "]");
    }
    row.unit = "mm";
    row.sd_unit = "\xC2\xB5m";
    rows.push_back(row);
  }
  for (int i = 0; i < 3; ++i) {
    Row row;
    row.label = i == 0 ? "matrix A (rows)" : "";
    row.count = 3;
    for (int j = 0; j < 3; ++j) {
      row.value[j] = Num("%.8f", r.machine_from_probe(i, j));
      row.sd[j] = Num("%.1e", r.matrix_sd(i, j));
      row.red[j] = is_red(Format("matrix[%d][%d]", i, j));
    }
    rows.push_back(row);
  }
  const char* axis_labels[3] = {"axis X", "axis Y", "axis Z"};
  for (int a = 0; a < 3; ++a) {
    Row row;
    row.label = axis_labels[a];
    row.count = 3;
    for (int i = 0; i < 3; ++i) {
      row.value[i] = Num("%.8f", r.unit_axes(i, a));
      row.sd[i] = Num("%.1e", r.unit_axes_sd(i, a));
      row.red[i] = is_red(Format("axes.%s[%d]", axis_names[a], i));
    }
    rows.push_back(row);
  }
  constexpr std::size_t kMaxOffsets = 12;
  const std::size_t num_offsets =
      r.offsets.size() > 1 ? r.offsets.size() - 1 : 0;
  for (std::size_t k = 1; k < r.offsets.size() && k <= kMaxOffsets; ++k) {
    Row row;
    row.label = Format("offset %zu", k);
    row.count = 3;
    for (int j = 0; j < 3; ++j) {
      row.value[j] = Num("%.6f", r.offsets[k](j));
      row.sd[j] = k < r.offsets_sd.size()
                      ? Num("%.3f", r.offsets_sd[k](j) * 1e3)
                      : std::string("n/a");
      row.red[j] = is_red(Format("offsets[%zu][%d]", k, j));
    }
    row.unit = "mm";
    row.sd_unit = "\xC2\xB5m";
    rows.push_back(row);
  }
  for (const Row& row : rows) {
    DrawRow(svg, l, y, row);
    y += kLine;
  }
  if (num_offsets > kMaxOffsets) {
    svg->Text(l.label, y,
              Format("... and %zu more head offsets (see the JSON)",
                     num_offsets - kMaxOffsets),
              Format("fill=\"%s\"", kGrey));
    y += kLine;
  }
  const double left_bottom = y;

  // Statistics on the right.
  y = top;
  svg->Text(l.stat_label, y, "residuals and identifiability",
            Format(R"(fill="%s" font-style="italic")", kGrey));
  y += kLine;
  const bool have_residuals = !r.point_residuals.empty();
  auto stat = [&](const std::string& label, const std::string& value,
                  const char* colour = nullptr) {
    svg->Text(l.stat_label, y, label, Format("fill=\"%s\"", kGrey));
    svg->Text(l.stat_value, y, value,
              std::string(kMono) +
                  (colour ? Format(R"( fill="%s" font-weight="bold")", colour)
                          : std::string()));
    y += kLine;
  };
  stat("points", Format("%zu in %zu group%s", dataset.size(), num_groups,
                        num_groups == 1 ? "" : "s"));
  const char* um = " \xC2\xB5m";
  if (have_residuals) {
    stat("rms", Num("%.4f", r.residuals.rms * 1e3) + um);
    stat("max |e|", Num("%.4f", r.residuals.max_abs * 1e3) + um);
    stat("form", Num("%.4f", r.residuals.form * 1e3) + um);
  }
  stat("residual \xCF\x83", Num("%.4f", r.residual_sigma * 1e3) + um);
  stat("outliers", Format("%zu", r.outliers.size()),
       r.outliers.empty() ? nullptr : kRed);
  stat("rank", Format("%d of %d unknowns", r.rank, r.num_unknowns),
       r.rank < r.num_unknowns ? kRed : nullptr);
  stat("condition", Num("%.3g", r.condition_number));
  stat("max |p|", Num("%.4f", r.max_deflection) + " mm");
  stat("determined", r.determined ? "yes" : "NO", r.determined ? kGreen : kRed);
  y = std::max(y, left_bottom);
  svg->Text(l.label, y, "solver  " + r.summary.BriefReport(),
            Format(R"(fill="%s" font-size="11")", kGrey));
  y += kLine;
  svg->Raw("</g>\n");

  // The undetermined quantities, loud (physics.md P4).
  if (!r.undetermined.empty()) {
    constexpr std::size_t kMaxListed = 40;
    const std::size_t listed = std::min(r.undetermined.size(), kMaxListed);
    const std::size_t columns = listed > 4 ? 2 : 1;
    const std::size_t per_column = (listed + columns - 1) / columns;
    const double line = 15.0;
    const double height = 34.0 + line * static_cast<double>(per_column) +
                          (r.undetermined.size() > listed ? line : 0.0);
    y += 6;
    svg->Rect(kMargin, y, kWidth - 2 * kMargin, height,
              Format(R"(rx="4" fill="#fdecea" stroke="%s")", kRed));
    svg->Text(kMargin + 10, y + 20,
              Format("%zu quantit%s NOT DETERMINED by these data: do not use "
                     "%s (physics.md P4)",
                     r.undetermined.size(),
                     r.undetermined.size() == 1 ? "y is" : "ies are",
                     r.undetermined.size() == 1 ? "it" : "them"),
              Format(R"(fill="%s" font-size="13" font-weight="bold")", kRed));
    const double column_width = (kWidth - 2 * kMargin - 20) / columns;
    for (std::size_t i = 0; i < listed; ++i) {
      const std::size_t column = i / per_column;
      const double x =
          kMargin + 10 + column_width * static_cast<double>(column);
      const double yy = y + 20 + line * static_cast<double>(i % per_column + 1);
      const Undetermined& u = r.undetermined[i];
      svg->Text(x, yy, u.quantity,
                Format(R"(%s fill="%s" font-size="11" font-weight="bold")",
                       kMono, kRed));
      std::string reason = u.reason;
      const std::size_t max_chars = columns == 2 ? 62 : 130;
      if (reason.size() > max_chars)
        reason = reason.substr(0, max_chars - 3) + "...";
      svg->Text(x + 100, yy, reason,
                Format(R"(fill="%s" font-size="11")", kRed));
    }
    if (r.undetermined.size() > listed) {
      svg->Text(kMargin + 10,
                y + 20 + line * static_cast<double>(per_column + 1),
                Format("... and %zu more", r.undetermined.size() - listed),
                Format(R"(fill="%s" font-size="11")", kRed));
    }
    y += height;
  }
  return y + 10;
}

// --- The plots ----------------------------------------------------------

constexpr double kPlotLeft = 80.0;
constexpr double kPlotWidth = 720.0;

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

void DrawFrame(Svg* svg, const Plot& p) {
  svg->Rect(p.left, p.top, p.width, p.height,
            R"(fill="#fafafa" stroke="#999999")");
}

// Horizontal grid lines and labels for a symmetric or positive y range.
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

struct Group {
  int id = 0;
  std::vector<std::size_t> points;  // dataset indices, sorted by angle
  double rms = 0.0;                 // mm
};

// Residual versus angle, one trace per group; returns the y below it.
double DrawAnglePlot(Svg* svg, const Dataset& dataset,
                     const CalibrationResult& r,
                     const std::vector<double>& angles,
                     const std::vector<Group>& groups,
                     const std::vector<bool>& is_outlier, double range_um,
                     double step_um, double y) {
  svg->Text(kMargin, y + 16, "Residual along each group",
            R"(font-size="15" font-weight="bold")");
  svg->Text(kPlotLeft + kPlotWidth, y + 16,
            "e = |s + A p + offset - c| - (R + r), one trace per group",
            Format(R"(fill="%s" font-size="11" text-anchor="end")", kGrey));
  y += 30;
  const Plot p{kPlotLeft, y,     kPlotWidth, 320.0,
               -180.0,    180.0, -range_um,  range_um};
  DrawFrame(svg, p);
  DrawXTicks(svg, p, 45.0, 90.0);
  DrawYTicks(svg, p, step_um);
  svg->Text(p.left + p.width / 2, p.top + p.height + 34,
            "angle along the group (degrees)",
            R"(font-size="12" text-anchor="middle")");
  svg->Text(26, p.top + p.height / 2, "residual e (\xC2\xB5m)",
            Format("font-size=\"12\" text-anchor=\"middle\" "
                   "transform=\"rotate(-90 26 %.1f)\"",
                   p.top + p.height / 2));

  // Traces, clipped to the frame.
  svg->Raw(
      Format("<clipPath id=\"angle-plot\"><rect x=\"%.1f\" y=\"%.1f\" "
             "width=\"%.1f\" height=\"%.1f\"/></clipPath>\n",
             p.left, p.top, p.width, p.height));
  const bool markers = dataset.size() <= 4000;
  for (std::size_t g = 0; g < groups.size(); ++g) {
    const Group& group = groups[g];
    const char* colour = TraceColour(g);
    svg->Raw(
        Format("<g class=\"trace\" data-group=\"%d\" stroke=\"%s\" "
               "fill=\"%s\" clip-path=\"url(#angle-plot)\">\n",
               group.id, colour, colour));
    svg->Raw(Format("<title>group %d: %zu points, rms %.4f \xC2\xB5m</title>\n",
                    group.id, group.points.size(), group.rms * 1e3));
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
      Polyline(svg, line,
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
        dots +=
            Format(R"(<circle cx="%.1f" cy="%.1f" r="1.8"/>)", p.X(angles[i]),
                   p.Y(p.ClampY(r.point_residuals[i] * 1e3)));
      }
      svg->Raw("<g stroke=\"none\">" + dots + "</g>\n");
    }
    svg->Raw("</g>\n");
  }

  // Outliers: ringed in red; beyond the range, a triangle at the edge with
  // the value.
  svg->Raw(
      Format("<g class=\"outliers\" stroke=\"%s\" fill=\"none\" "
             "stroke-width=\"1.8\">\n",
             kRed));
  const bool label_outliers = r.outliers.size() <= 20;
  for (const std::size_t i : r.outliers) {
    if (i >= dataset.size()) continue;
    const double e = r.point_residuals[i] * 1e3;
    const double x = p.X(angles[i]);
    const std::string tip =
        Format("<title>point %zu, group %d: e = %.4f \xC2\xB5m</title>", i,
               dataset.group[i], e);
    if (e >= p.y_min && e <= p.y_max) {
      svg->Raw(
          Format("<circle class=\"outlier\" data-point=\"%zu\" "
                 "cx=\"%.1f\" cy=\"%.1f\" r=\"5\">%s</circle>\n",
                 i, x, p.Y(e), tip.c_str()));
    } else {
      const double edge = e > 0 ? p.top : p.top + p.height;
      const double dir = e > 0 ? 1.0 : -1.0;  // apex towards the value
      svg->Raw(
          Format("<path class=\"outlier\" data-point=\"%zu\" "
                 "d=\"M%.1f,%.1f l-5,%.1f h10 z\" fill=\"%s\">%s</path>\n",
                 i, x, edge, 9.0 * dir, kRed, tip.c_str()));
      if (label_outliers) {
        svg->Text(x + 7, edge + (e > 0 ? 10.0 : -3.0), Format("%.3g", e),
                  Format(R"(fill="%s" stroke="none" font-size="10")", kRed));
      }
    }
  }
  svg->Raw("</g>\n");

  // Legend: one row per group.
  const double lx = p.left + p.width + 16;
  double ly = p.top + 10;
  svg->Text(lx + 22, ly, "group points  rms/\xC2\xB5m",
            Format(R"(%s fill="%s" font-size="11" xml:space="preserve")", kMono,
                   kGrey));
  ly += 16;
  const std::size_t capacity = static_cast<std::size_t>((p.height - 40) / 15.0);
  const std::size_t shown =
      groups.size() <= capacity ? groups.size() : capacity - 1;
  for (std::size_t g = 0; g < shown; ++g) {
    svg->Line(lx, ly - 4, lx + 16, ly - 4,
              Format(R"(stroke="%s" stroke-width="2.5")", TraceColour(g)));
    svg->Text(lx + 22, ly,
              Format("%-5d%7zu%9.3f", groups[g].id, groups[g].points.size(),
                     groups[g].rms * 1e3),
              std::string(kMono) + R"( font-size="11" xml:space="preserve")");
    ly += 15;
  }
  if (shown < groups.size()) {
    svg->Text(lx, ly, Format("... %zu more groups", groups.size() - shown),
              Format(R"(fill="%s" font-size="11")", kGrey));
    ly += 15;
  }
  if (!r.outliers.empty()) {
    ly += 6;
    svg->Raw(
        Format("<circle cx=\"%.1f\" cy=\"%.1f\" r=\"5\" fill=\"none\" "
               "stroke=\"%s\" stroke-width=\"1.8\"/>\n",
               lx + 8, ly - 4, kRed));
    svg->Text(lx + 22, ly, Format("outlier (%zu)", r.outliers.size()),
              Format(R"(fill="%s" font-size="11")", kRed));
  }
  return p.top + p.height + 50;
}

// The histogram of the residuals; returns the y below it.
double DrawHistogram(Svg* svg, const CalibrationResult& r,
                     const std::vector<bool>& is_outlier, double range_um,
                     double step_um, double y) {
  const std::vector<double>& e = r.point_residuals;
  svg->Text(kMargin, y + 16, "Distribution of the residuals",
            R"(font-size="15" font-weight="bold")");
  y += 30;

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
            Format("font-size=\"12\" text-anchor=\"middle\" "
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
    svg->Raw(
        Format("<rect x=\"%.1f\" y=\"%.1f\" width=\"%.1f\" "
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
    Polyline(svg, curve,
             R"(stroke="#222222" stroke-width="1.2" stroke-dasharray="5,3")");
  }
  // Outliers as red ticks under the axis.
  svg->Raw(Format("<g stroke=\"%s\" stroke-width=\"2\">\n", kRed));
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
    svg->Text(nx, ny, text,
              Format(R"(fill="%s" font-size="11")", colour ? colour : kGrey));
    ny += 15;
  };
  note(Format("%zu points, %d bins", e.size(), bins));
  note(Format("bin %.3g \xC2\xB5m", bin_width));
  note(Format("mean %.4f \xC2\xB5m", std::abs(mean) < 5e-5 ? 0.0 : mean));
  note(Format("sd %.4f \xC2\xB5m", sd));
  note("dashed: normal density");
  note("with that mean and sd");
  if (!r.outliers.empty()) {
    ny += 6;
    note(Format("red ticks: %zu outlier%s", r.outliers.size(),
                r.outliers.size() == 1 ? "" : "s"),
         kRed);
    if (beyond > 0) note(Format("(%zu beyond the range)", beyond), kRed);
  }
  return p.top + p.height + 50;
}

}  // namespace

std::string CalibrationReportSvg(const Dataset& dataset,
                                 const CalibrationResult& calibration,
                                 std::string_view title) {
  const CalibrationResult& r = calibration;
  Svg body;
  std::vector<double> angles;
  const Status angle_status = ComputeGroupAngles(dataset, r, &angles);
  const bool have_residuals = !dataset.empty() &&
                              r.point_residuals.size() == dataset.size() &&
                              angle_status.ok();

  // Groups in id order, each sorted by angle.
  std::map<int, std::vector<std::size_t>> by_id;
  for (std::size_t i = 0; i < dataset.group.size(); ++i) {
    by_id[dataset.group[i]].push_back(i);
  }
  std::vector<Group> groups;
  for (auto& [id, members] : by_id) {
    Group g;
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

  double y = DrawHeader(&body, dataset, r, groups.size(), title, 10.0);

  if (!have_residuals) {
    const std::string why =
        !angle_status.ok() ? "no plots: " + angle_status.message()
        : dataset.empty()  ? std::string("no plots: the dataset is empty")
                           : Format("no plots: %zu residuals for %zu points",
                                    r.point_residuals.size(), dataset.size());
    body.Text(kMargin, y + 20, why,
              Format(R"(fill="%s" font-size="14")", kRed));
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
    const double step = NiceStep(max_abs * 1.05 / 3.0);
    const double range = std::ceil(max_abs * 1.05 / step) * step;
    y = DrawAnglePlot(&body, dataset, r, angles, groups, is_outlier, range,
                      step, y);
    y = DrawHistogram(&body, r, is_outlier, range, step, y);
  }
  body.Text(kMargin, y,
            "Angle: azimuth of each tip centre about its group's circle axis "
            "(the least-variance direction of the group's centred tip "
            "centres), zero at the machine axis least aligned with it.",
            Format(R"(fill="%s" font-size="10")", kGrey));
  y += 14;
  body.Text(kMargin, y,
            "Standard deviations are 1 sigma; red: not determined by these "
            "data (physics.md P4). Written by probecal.",
            Format(R"(fill="%s" font-size="10")", kGrey));
  y += 16;

  std::string svg = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  svg += Format(
      "<svg xmlns=\"http://www.w3.org/2000/svg\" version=\"1.1\" "
      "width=\"%.0f\" height=\"%.0f\" viewBox=\"0 0 %.0f %.0f\" "
      "font-family=\"sans-serif\" font-size=\"12\">\n",
      kWidth, std::ceil(y), kWidth, std::ceil(y));
  svg += "<title>Probe calibration report";
  if (!title.empty()) svg += ": " + Escape(title);
  svg += "</title>\n";
  svg += Format(
      "<rect x=\"0\" y=\"0\" width=\"%.0f\" height=\"%.0f\" "
      "fill=\"#ffffff\"/>\n",
      kWidth, std::ceil(y));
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
