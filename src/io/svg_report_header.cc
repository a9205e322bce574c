#include "io/svg_report_header.h"

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <set>
#include <string>
#include <vector>

#include "calibration/format.h"
#include "probecal/calibration/report.h"
#include "io/svg_report_style.h"
#include "probecal/core/probe_model.h"

namespace probecal::internal {
namespace {

// A number for the header: `fmt` if finite, else "n/a".
std::string Num(const char* fmt, double v) {
  return std::isfinite(v) ? StringPrintf(fmt, v) : std::string("n/a");
}

struct HeaderLayout {
  double label = kReportMargin;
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
            any_red ? StringPrintf(R"(fill="%s" font-weight="bold")", kRed)
                    : StringPrintf("fill=\"%s\"", kGrey));
  for (int j = 0; j < row.count; ++j) {
    const std::string colour =
        row.red[j] ? StringPrintf(R"( fill="%s" font-weight="bold")", kRed)
                   : "";
    svg->Text(l.value[j], y, row.value[j],
              std::string(kMono) + " text-anchor=\"end\"" + colour);
    if (!row.sd[j].empty()) {
      svg->Text(
          l.sd[j], y, row.sd[j],
          std::string(kMono) + " text-anchor=\"end\"" +
              (row.red[j] ? colour : StringPrintf(" fill=\"%s\"", kGrey)));
    }
  }
  // Units beside the last value and the last sd of the row.
  if (!row.unit.empty() && row.count > 0) {
    svg->Text(l.value[row.count - 1] + 6, y, row.unit,
              StringPrintf("fill=\"%s\"", kGrey));
  }
  if (!row.sd_unit.empty() && row.count > 0) {
    svg->Text(l.sd[row.count - 1] + 6, y, row.sd_unit,
              StringPrintf("fill=\"%s\"", kGrey));
  }
}

// A light red box of `height` at `y` across the page, with a bold red
// heading: the loud blocks (a model that does not fit, undetermined
// quantities).
void DrawWarningBox(Svg* svg, double y, double height,
                    const std::string& heading) {
  svg->Rect(kReportMargin, y, kReportWidth - 2 * kReportMargin, height,
            StringPrintf(R"(rx="4" fill="#fdecea" stroke="%s")", kRed));
  svg->Text(
      kReportMargin + 10, y + 20, heading,
      StringPrintf(R"(fill="%s" font-size="13" font-weight="bold")", kRed));
}

// The rows of a 3x3 matrix and its sds; `name` prefixes the undetermined
// quantities' names ("matrix", "orientations[1].matrix").
template <typename IsRed>
void AddMatrixRows(const std::string& label, const Eigen::Matrix3d& m,
                   const Eigen::Matrix3d& sd, const std::string& name,
                   const IsRed& is_red, std::vector<Row>* rows) {
  for (int i = 0; i < 3; ++i) {
    Row row;
    row.label = i == 0 ? label : "";
    row.count = 3;
    for (int j = 0; j < 3; ++j) {
      row.value[j] = Num("%.8f", m(i, j));
      row.sd[j] = Num("%.1e", sd(i, j));
      row.red[j] = is_red(StringPrintf("%s[%d][%d]", name.c_str(), i, j));
    }
    rows->push_back(row);
  }
}

// Q (mm^-1) in two blocks of three columns, the squares then the cross
// terms, with its largest effect at the data's largest deflection.
template <typename IsRed>
void AddQuadraticRows(const ProbeFrame& frame, const FrameUncertainty& sd,
                      double max_deflection, const std::string& name,
                      const IsRed& is_red, std::vector<Row>* rows) {
  static constexpr const char* kBlocks[2] = {
      "Q px\xC2\xB2 py\xC2\xB2 pz\xC2\xB2",
      "Q px\xC2\xB7py px\xC2\xB7pz py\xC2\xB7pz"};
  for (int block = 0; block < 2; ++block) {
    for (int i = 0; i < 3; ++i) {
      Row row;
      row.label = i == 0 ? kBlocks[block] : "";
      row.count = 3;
      for (int j = 0; j < 3; ++j) {
        const int c = 3 * block + j;
        row.value[j] = Num("%.3e", frame.quadratic(i, c));
        row.sd[j] = Num("%.1e", sd.quadratic_sd(i, c));
        row.red[j] = is_red(StringPrintf("%s[%d][%d]", name.c_str(), i, c));
      }
      if (block == 1 && i == 2) row.unit = "mm\xE2\x81\xBB\xC2\xB9";  // mm⁻¹
      rows->push_back(row);
    }
  }
  Row effect;
  effect.label = "Q largest effect";
  effect.count = 1;
  effect.value[0] =
      Num("%.4f", LargestQuadraticEffect(frame, max_deflection) * 1e3);
  effect.unit = StringPrintf("\xC2\xB5m at |p| %.4f mm", max_deflection);
  rows->push_back(effect);
}

// `--model auto`'s candidates, one line each, the chosen one in bold.
double DrawModelSelection(Svg* svg, const HeaderLayout& l,
                          const ModelSelection& s, double y) {
  svg->Raw("<g class=\"model-selection\">\n");
  svg->Text(l.label, y, "model selection: " + s.criterion,
            StringPrintf(R"(fill="%s" font-style="italic")", kGrey));
  y += kReportLine;
  for (std::size_t i = 0; i < s.candidates.size(); ++i) {
    const ModelCandidate& c = s.candidates[i];
    const bool chosen = static_cast<int>(i) == s.chosen;
    const std::string name = std::string(core::ModelName(c.model)) + "/" +
                             OrientationModelName(c.orientations);
    const std::string text =
        c.solved
            ? StringPrintf("%-18s %3d unknowns  \xCF\x83 %.4f \xC2\xB5m  "
                           "BIC %.1f  adequate %s  determined %s",
                           name.c_str(), c.unknowns, c.sigma * 1e3,
                           c.criterion, c.adequate ? "yes" : "NO",
                           c.determined ? "yes" : "NO")
            : name + "  not solved: " + c.message.substr(0, 90);
    svg->Text(l.label + 10, y, (chosen ? "* " : "  ") + text,
              std::string(kMono) + " font-size=\"11\"" +
                  (chosen ? " font-weight=\"bold\"" : ""));
    y += kReportLine;
  }
  svg->Raw("</g>\n");
  return y;
}

}  // namespace

double DrawReportHeader(Svg* svg, const Dataset& dataset,
                        const CalibrationResult& r, std::size_t num_groups,
                        std::string_view title, double y) {
  const HeaderLayout l;
  const CalibrationParameters& p = r.parameters;
  const CalibrationUncertainty& unc = r.uncertainty;
  const ProbeFrame& frame = p.frame();
  const FrameUncertainty& frame_sd = unc.frame();
  std::set<std::string> undetermined;
  for (const Undetermined& u : unc.undetermined)
    undetermined.insert(u.quantity);
  auto is_red = [&](const std::string& name) {
    return undetermined.count(name) > 0;
  };
  // Orientation 0's frame quantities, named with or without their prefix.
  const bool per_orientation = p.frames.size() > 1;
  auto is_red_0 = [&](const std::string& name) {
    return is_red(name) ||
           (per_orientation && is_red("orientations[0]." + name));
  };

  // Heading and the verdict.
  svg->Text(kReportMargin, y + 22, "Probe calibration report",
            R"(font-size="22" font-weight="bold")");
  {
    // Green only when the data determine everything and the model fits.
    const bool determined = unc.determined && unc.undetermined.empty();
    const bool ok = determined && r.adequacy.adequate;
    std::string verdict =
        determined ? std::string("DETERMINED")
                   : StringPrintf("NOT DETERMINED: %zu quantit%s",
                                  unc.undetermined.size(),
                                  unc.undetermined.size() == 1 ? "y" : "ies");
    if (!r.adequacy.adequate) verdict += ", MODEL DOES NOT FIT";
    const double w = 20.0 + 9.6 * static_cast<double>(verdict.size());
    svg->Rect(kReportWidth - kReportMargin - w, y + 4, w, 26,
              StringPrintf(R"(rx="4" fill="%s")", ok ? kGreen : kRed));
    svg->Text(kReportWidth - kReportMargin - w / 2, y + 22, verdict,
              "fill=\"#ffffff\" font-size=\"14\" font-weight=\"bold\" "
              "text-anchor=\"middle\"");
  }
  y += 44;
  if (!title.empty()) {
    svg->Text(kReportMargin, y, title,
              StringPrintf(R"(fill="%s" font-size="13")", kGrey));
    y += 20;
  }
  y += 8;

  // Column heads.
  const double top = y;
  svg->Raw("<g font-size=\"12\">\n");
  const char* axis_names[3] = {"x", "y", "z"};
  for (int j = 0; j < 3; ++j) {
    svg->Text(l.value[j], y, axis_names[j],
              StringPrintf(R"(fill="%s" text-anchor="end" font-style="italic")",
                           kGrey));
    svg->Text(l.sd[j], y, std::string("sd ") + axis_names[j],
              StringPrintf(R"(fill="%s" text-anchor="end" font-style="italic")",
                           kGrey));
  }
  y += kReportLine;

  std::vector<Row> rows;
  {
    Row row;
    row.label = "model";
    row.count = 1;
    row.value[0] = core::ModelName(p.model);
    rows.push_back(row);
  }
  if (p.orientation_model != OrientationModel::kOffset) {
    Row row;
    row.label = "orientations";
    row.count = 1;
    row.value[0] = OrientationModelName(p.orientation_model);
    row.unit = HasTipPerOrientation(p.orientation_model)
                   ? "each its own frame and tip radius; rows below: "
                     "orientation 0"
                   : "each its own frame, one tip radius; rows below: "
                     "orientation 0";
    rows.push_back(row);
  }
  {
    Row row;
    row.label = "sphere radius R";
    row.count = 1;
    row.value[0] = Num("%.6f", p.sphere_radius);
    row.unit = "mm (given)";
    rows.push_back(row);
  }
  {
    Row row;
    row.label = "tip radius r";
    row.count = 1;
    row.value[0] = Num("%.6f", frame.tip_radius);
    row.unit = "mm";
    row.sd[0] = Num("%.3f", frame_sd.tip_radius_sd * 1e3);
    row.sd_unit = "\xC2\xB5m";  // µm
    row.red[0] = is_red_0("tip_radius");
    rows.push_back(row);
  }
  {
    Row row;
    row.label = "sphere centre c";
    row.count = 3;
    for (int j = 0; j < 3; ++j) {
      row.value[j] = Num("%.6f", p.sphere_center(j));
      row.sd[j] = Num("%.3f", unc.sphere_center_sd(j) * 1e3);
      row.red[j] = is_red("sphere_center[" + std::to_string(j) + "]");
    }
    row.unit = "mm";
    row.sd_unit = "\xC2\xB5m";
    rows.push_back(row);
  }
  AddMatrixRows("matrix A (rows)", frame.machine_from_probe,
                frame_sd.matrix_sd, "matrix", is_red_0, &rows);
  const char* axis_labels[3] = {"axis X", "axis Y", "axis Z"};
  for (int a = 0; a < 3; ++a) {
    Row row;
    row.label = axis_labels[a];
    row.count = 3;
    for (int i = 0; i < 3; ++i) {
      row.value[i] = Num("%.8f", frame.unit_axes(i, a));
      row.sd[i] = Num("%.1e", frame_sd.unit_axes_sd(i, a));
      row.red[i] = is_red_0(StringPrintf("axes.%s[%d]", axis_names[a], i));
    }
    rows.push_back(row);
  }
  if (core::HasQuadratic(p.model)) {
    AddQuadraticRows(frame, frame_sd, r.max_deflection, "quadratic", is_red_0,
                     &rows);
  }
  constexpr std::size_t kMaxOffsets = 12;
  const std::size_t num_offsets =
      p.offsets.size() > 1 ? p.offsets.size() - 1 : 0;
  for (std::size_t k = 1; k < p.offsets.size() && k <= kMaxOffsets; ++k) {
    Row row;
    row.label = StringPrintf("offset %zu", k);
    row.count = 3;
    for (int j = 0; j < 3; ++j) {
      row.value[j] = Num("%.6f", p.offsets[k](j));
      row.sd[j] = k < unc.offsets_sd.size()
                      ? Num("%.3f", unc.offsets_sd[k](j) * 1e3)
                      : std::string("n/a");
      row.red[j] = is_red(StringPrintf("offsets[%zu][%d]", k, j));
    }
    row.unit = "mm";
    row.sd_unit = "\xC2\xB5m";
    rows.push_back(row);
  }
  // The other orientations' own frames, as many as fit.
  constexpr std::size_t kMaxFrames = 4;
  for (std::size_t k = 1; per_orientation && k < p.frames.size() &&
                          k <= kMaxFrames;
       ++k) {
    const FrameUncertainty& sd =
        k < unc.frames.size() ? unc.frames[k] : unc.frames[0];
    const std::string prefix = StringPrintf("orientations[%zu].", k);
    if (HasTipPerOrientation(p.orientation_model)) {
      Row row;
      row.label = StringPrintf("orientation %zu tip radius", k);
      row.count = 1;
      row.value[0] = Num("%.6f", p.frames[k].tip_radius);
      row.unit = "mm";
      row.sd[0] = Num("%.3f", sd.tip_radius_sd * 1e3);
      row.sd_unit = "\xC2\xB5m";
      row.red[0] = is_red(prefix + "tip_radius");
      rows.push_back(row);
    }
    AddMatrixRows(StringPrintf("orientation %zu A", k),
                  p.frames[k].machine_from_probe, sd.matrix_sd,
                  prefix + "matrix", is_red, &rows);
    if (core::HasQuadratic(p.model)) {
      AddQuadraticRows(p.frames[k], sd, r.max_deflection, prefix + "quadratic",
                       is_red, &rows);
    }
  }
  for (const Row& row : rows) {
    DrawRow(svg, l, y, row);
    y += kReportLine;
  }
  if (num_offsets > kMaxOffsets) {
    svg->Text(l.label, y,
              StringPrintf("... and %zu more head offsets (see the JSON)",
                           num_offsets - kMaxOffsets),
              StringPrintf("fill=\"%s\"", kGrey));
    y += kReportLine;
  }
  if (per_orientation && p.frames.size() > kMaxFrames + 1) {
    svg->Text(l.label, y,
              StringPrintf("... and %zu more orientations' frames (see the "
                           "JSON)",
                           p.frames.size() - kMaxFrames - 1),
              StringPrintf("fill=\"%s\"", kGrey));
    y += kReportLine;
  }
  const double left_bottom = y;

  // Statistics on the right.
  y = top;
  svg->Text(l.stat_label, y, "residuals and identifiability",
            StringPrintf(R"(fill="%s" font-style="italic")", kGrey));
  y += kReportLine;
  const bool have_residuals = !r.point_residuals.empty();
  auto stat = [&](const std::string& label, const std::string& value,
                  const char* colour = nullptr) {
    svg->Text(l.stat_label, y, label, StringPrintf("fill=\"%s\"", kGrey));
    svg->Text(
        l.stat_value, y, value,
        std::string(kMono) +
            (colour ? StringPrintf(R"( fill="%s" font-weight="bold")", colour)
                    : std::string()));
    y += kReportLine;
  };
  stat("points", StringPrintf("%zu in %zu group%s", dataset.size(), num_groups,
                              num_groups == 1 ? "" : "s"));
  const char* um = " \xC2\xB5m";
  if (have_residuals) {
    stat("rms", Num("%.4f", r.residuals.rms * 1e3) + um);
    stat("max |e|", Num("%.4f", r.residuals.max_abs * 1e3) + um);
    stat("form", Num("%.4f", r.residuals.form * 1e3) + um);
  }
  stat("residual \xCF\x83", Num("%.4f", r.residuals.sigma * 1e3) + um);
  stat("outliers", StringPrintf("%zu", r.outliers.size()),
       r.outliers.empty() ? nullptr : kRed);
  stat("rank", StringPrintf("%d of %d unknowns", unc.rank, unc.num_unknowns),
       unc.rank < unc.num_unknowns ? kRed : nullptr);
  stat("condition", Num("%.3g", unc.condition_number));
  stat("max |p|", Num("%.4f", r.max_deflection) + " mm");
  stat("determined", unc.determined ? "yes" : "NO",
       unc.determined ? kGreen : kRed);
  y = std::max(y, left_bottom);
  svg->Text(l.label, y, "solver  " + r.summary.BriefReport(),
            StringPrintf(R"(fill="%s" font-size="11")", kGrey));
  y += kReportLine;
  if (r.model_selection.used) {
    y = DrawModelSelection(svg, l, r.model_selection, y);
  }
  svg->Raw("</g>\n");

  // A model that does not fit the data, loud (docs/adequacy.md): each failed
  // check with its detail (the likely cause and the remedy).
  const ModelAdequacy& adequacy = r.adequacy;
  if (!adequacy.adequate) {
    const double line = 15.0;
    const double height =
        34.0 + line * static_cast<double>(adequacy.inadequacies.size());
    y += 6;
    svg->Raw("<g class=\"inadequacies\">\n");
    DrawWarningBox(
        svg, y, height,
        StringPrintf("The model does not fit these data: %zu of %zu checks "
                     "failed (p below %.2g, docs/adequacy.md)",
                     adequacy.inadequacies.size(), adequacy.checks.size(),
                     adequacy.p_threshold));
    for (std::size_t i = 0; i < adequacy.inadequacies.size(); ++i) {
      const AdequacyCheck& c = adequacy.inadequacies[i];
      const double yy = y + 20 + line * static_cast<double>(i + 1);
      svg->Text(
          kReportMargin + 10, yy, c.check,
          StringPrintf(R"(%s fill="%s" font-size="11" font-weight="bold")",
                       kMono, kRed));
      std::string detail = internal::PValueText(c.p_value) + "  " + c.detail;
      constexpr std::size_t kMaxChars = 118;
      if (detail.size() > kMaxChars) {
        std::size_t cut = kMaxChars - 3;  // not inside a UTF-8 character
        while (cut > 0 && (static_cast<unsigned char>(detail[cut]) & 0xC0) ==
                              0x80) {
          --cut;
        }
        detail = detail.substr(0, cut) + "...";
      }
      svg->Text(kReportMargin + 150, yy, detail,
                StringPrintf(R"(fill="%s" font-size="11")", kRed));
    }
    svg->Raw("</g>\n");
    y += height;
  }

  // The undetermined quantities, loud (docs/physics.md P4).
  if (!unc.undetermined.empty()) {
    constexpr std::size_t kMaxListed = 40;
    const std::size_t listed = std::min(unc.undetermined.size(), kMaxListed);
    const std::size_t columns = listed > 4 ? 2 : 1;
    const std::size_t per_column = (listed + columns - 1) / columns;
    const double line = 15.0;
    const double height = 34.0 + line * static_cast<double>(per_column) +
                          (unc.undetermined.size() > listed ? line : 0.0);
    y += 6;
    DrawWarningBox(
        svg, y, height,
        StringPrintf("%zu quantit%s NOT DETERMINED by these data: do not use "
                     "%s (docs/physics.md P4)",
                     unc.undetermined.size(),
                     unc.undetermined.size() == 1 ? "y is" : "ies are",
                     unc.undetermined.size() == 1 ? "it" : "them"));
    const double column_width =
        (kReportWidth - 2 * kReportMargin - 20) / columns;
    // The reasons start after the longest name listed (bold monospace 11 px:
    // about 6.7 px a character), at least 100 px in, and are cut to the
    // column's width (about 6 px a character of the sans-serif text).
    std::size_t longest = 0;
    for (std::size_t i = 0; i < listed; ++i) {
      longest = std::max(longest, unc.undetermined[i].quantity.size());
    }
    const double name_width =
        std::max(100.0, 6.7 * static_cast<double>(longest) + 12.0);
    const std::size_t max_chars = static_cast<std::size_t>(
        std::max(20.0, (column_width - name_width - 10.0) / 6.0));
    for (std::size_t i = 0; i < listed; ++i) {
      const std::size_t column = i / per_column;
      const double x =
          kReportMargin + 10 + column_width * static_cast<double>(column);
      const double yy = y + 20 + line * static_cast<double>(i % per_column + 1);
      const Undetermined& u = unc.undetermined[i];
      svg->Text(
          x, yy, u.quantity,
          StringPrintf(R"(%s fill="%s" font-size="11" font-weight="bold")",
                       kMono, kRed));
      std::string reason = u.reason;
      if (reason.size() > max_chars)
        reason = reason.substr(0, max_chars - 3) + "...";
      svg->Text(x + name_width, yy, reason,
                StringPrintf(R"(fill="%s" font-size="11")", kRed));
    }
    if (unc.undetermined.size() > listed) {
      svg->Text(
          kReportMargin + 10,
          y + 20 + line * static_cast<double>(per_column + 1),
          StringPrintf("... and %zu more", unc.undetermined.size() - listed),
          StringPrintf(R"(fill="%s" font-size="11")", kRed));
    }
    y += height;
  }
  return y + 10;
}

}  // namespace probecal::internal
