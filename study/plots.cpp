#include "study/plots.h"

#include "core/format.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <string>
#include <system_error>
#include <utility>
#include <variant>

namespace habanero::study {

namespace {

// Both back-ends draw one scene: a list of primitives in pixel coordinates (y down), painted
// in order. The SVG keeps the coordinates as they are; the raster rounds them to the nearest
// pixel.

struct Rgb {
  unsigned char r = 0, g = 0, b = 0;
};

constexpr Rgb kBlack{0, 0, 0};
constexpr Rgb kWhite{255, 255, 255};
constexpr Rgb kFrame{96, 96, 96};
constexpr Rgb kGrid{225, 225, 225};
constexpr Rgb kText{0, 0, 0};
constexpr Rgb kDesignFill{230, 230, 230};
constexpr Rgb kRealityFill{170, 170, 170};

enum class Anchor { start, middle, end };

struct Line {
  cv::Point2d a, b;
  double width = 1.0;
  Rgb stroke = kBlack;
  std::string css;
};

struct Polygon {
  std::vector<cv::Point2d> points;
  Rgb fill = kWhite;
  Rgb stroke = kBlack;
  double width = 1.0;
  std::string css;
};

struct Circle {
  cv::Point2d centre;
  double radius = 3.0;
  Rgb fill = kBlack;
  std::string css;
};

struct Text {
  cv::Point2d at;  // the baseline's anchor point; for vertical text, the baseline is vertical
  std::string text;
  double px = 13.0;  // the SVG font size; the raster matches its cap height
  Anchor anchor = Anchor::start;
  bool vertical = false;  // reads bottom to top, glyphs' tops to the left
  bool bold = false;
  std::string css;
};

using Item = std::variant<Line, Polygon, Circle, Text>;

struct Scene {
  FigureSize size;
  std::vector<Item> items;

  void line(cv::Point2d a, cv::Point2d b, double width, Rgb stroke, std::string css) {
    items.push_back(Line{a, b, width, stroke, std::move(css)});
  }
  void text(cv::Point2d at, std::string s, double px, Anchor anchor, std::string css,
            bool vertical = false, bool bold = false) {
    items.push_back(Text{at, std::move(s), px, anchor, vertical, bold, std::move(css)});
  }
};

// ---------------------------------------------------------------------------------------------
// Text metrics: both back-ends lay text out with the Hershey font's metrics (the SVG's
// sans-serif is slightly narrower, so what fits in the raster fits in the SVG).

constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;
constexpr double kTickPx = 13.0;
constexpr double kLabelPx = 14.0;
constexpr double kTitlePx = 17.0;
constexpr double kMinLabelPx = 9.0;
constexpr double kCapRatio = 0.72;  // cap height / font size of a typical sans-serif
constexpr double kPad = 10.0;
constexpr double kTick = 5.0;

double hershey_cap() {
  static const double cap = [] {
    int baseline = 0;
    return static_cast<double>(cv::getTextSize("X", kFont, 1.0, 1, &baseline).height);
  }();
  return cap;
}

double cap_height(double px) { return px * kCapRatio; }
double hershey_scale(double px) { return cap_height(px) / hershey_cap(); }
// Strokes of one pixel at every size: thicker Hershey strokes blur small text (a bold title
// is bold in the SVG only).
constexpr int kTextThickness = 1;

// The Hershey font draws ASCII only: every other code point becomes one '?', control
// characters are dropped.
std::string ascii(const std::string& text) {
  std::string out;
  for (unsigned char c : text) {
    if (c >= 0x80) {
      if (c >= 0xC0) out += '?';  // a UTF-8 lead byte; continuation bytes are skipped
    } else if (c >= 0x20 && c != 0x7F) {
      out += static_cast<char>(c);
    }
  }
  return out;
}

double text_width(const std::string& text, double px) {
  int baseline = 0;
  return cv::getTextSize(ascii(text), kFont, hershey_scale(px), kTextThickness, &baseline).width;
}

// ---------------------------------------------------------------------------------------------
// Numbers.

void check_size(const FigureSize& size) {
  if (size.width < 160 || size.height < 120) {
    throw std::invalid_argument("figure size " + std::to_string(size.width) + " x " +
                                std::to_string(size.height) + " below 160 x 120");
  }
}

std::string fixed(double value, int decimals) { return core::fixed_number(value, decimals); }

std::string general(double value, int digits) { return core::general_number(value, digits); }

// A coordinate of the SVG: two decimals, no trailing zeros.
std::string coordinate(double value) {
  std::string s = fixed(value, 2);
  while (s.back() == '0') s.pop_back();
  if (s.back() == '.') s.pop_back();
  if (s == "-0") s = "0";
  return s;
}

// ---------------------------------------------------------------------------------------------
// SVG back-end.

std::string xml_escape(const std::string& text) {
  std::string out;
  for (char ch : text) {
    const auto c = static_cast<unsigned char>(ch);
    switch (ch) {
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
        // XML 1.0 allows no control characters but tab, newline and carriage return.
        if (c >= 0x20 || ch == '\t' || ch == '\n' || ch == '\r') out += ch;
    }
  }
  return out;
}

std::string hex(Rgb c) {
  static const char* digits = "0123456789abcdef";
  std::string s = "#";
  for (unsigned char v : {c.r, c.g, c.b}) {
    s += digits[v >> 4];
    s += digits[v & 15];
  }
  return s;
}

std::string class_attribute(const std::string& css) {
  return css.empty() ? std::string() : " class=\"" + xml_escape(css) + "\"";
}

std::string render_svg(const Scene& scene) {
  const std::string w = std::to_string(scene.size.width);
  const std::string h = std::to_string(scene.size.height);
  std::string out = "<?xml version=\"1.0\" encoding=\"UTF-8\" standalone=\"no\"?>\n";
  out += "<svg xmlns=\"http://www.w3.org/2000/svg\" version=\"1.1\" width=\"" + w + "\" height=\"" +
         h + "\" viewBox=\"0 0 " + w + " " + h + "\">\n";
  out += "<rect x=\"0\" y=\"0\" width=\"" + w + "\" height=\"" + h + "\" fill=\"#ffffff\"/>\n";
  for (const Item& item : scene.items) {
    if (const auto* line = std::get_if<Line>(&item)) {
      out += "<line" + class_attribute(line->css) + " x1=\"" + coordinate(line->a.x) + "\" y1=\"" +
             coordinate(line->a.y) + "\" x2=\"" + coordinate(line->b.x) + "\" y2=\"" +
             coordinate(line->b.y) + "\" stroke=\"" + hex(line->stroke) + "\" stroke-width=\"" +
             coordinate(line->width) + "\"/>\n";
    } else if (const auto* polygon = std::get_if<Polygon>(&item)) {
      std::string points;
      for (const auto& p : polygon->points) {
        if (!points.empty()) points += ' ';
        points += coordinate(p.x) + "," + coordinate(p.y);
      }
      out += "<polygon" + class_attribute(polygon->css) + " points=\"" + points + "\" fill=\"" +
             hex(polygon->fill) + "\" stroke=\"" + hex(polygon->stroke) + "\" stroke-width=\"" +
             coordinate(polygon->width) + "\"/>\n";
    } else if (const auto* circle = std::get_if<Circle>(&item)) {
      out += "<circle" + class_attribute(circle->css) + " cx=\"" + coordinate(circle->centre.x) +
             "\" cy=\"" + coordinate(circle->centre.y) + "\" r=\"" + coordinate(circle->radius) +
             "\" fill=\"" + hex(circle->fill) + "\"/>\n";
    } else if (const auto* text = std::get_if<Text>(&item)) {
      const char* anchor = text->anchor == Anchor::start    ? "start"
                           : text->anchor == Anchor::middle ? "middle"
                                                            : "end";
      const std::string x = coordinate(text->at.x), y = coordinate(text->at.y);
      out += "<text" + class_attribute(text->css) + " x=\"" + x + "\" y=\"" + y + "\"";
      if (text->vertical) out += " transform=\"rotate(-90 " + x + " " + y + ")\"";
      out += " font-family=\"sans-serif\" font-size=\"" + coordinate(text->px) +
             "\" text-anchor=\"" + anchor + "\" fill=\"" + hex(kText) + "\"";
      if (text->bold) out += " font-weight=\"bold\"";
      out += ">" + xml_escape(text->text) + "</text>\n";
    }
  }
  out += "</svg>\n";
  return out;
}

// ---------------------------------------------------------------------------------------------
// Raster back-end.

cv::Scalar bgr(Rgb c) { return cv::Scalar(c.b, c.g, c.r); }

cv::Point pixel(const cv::Point2d& p) {
  return cv::Point(static_cast<int>(std::lround(p.x)), static_cast<int>(std::lround(p.y)));
}

int stroke(double width) { return std::max(1, static_cast<int>(std::lround(width))); }

void draw_text(cv::Mat& image, const Text& text) {
  const std::string s = ascii(text.text);
  if (s.empty()) return;
  const double scale = hershey_scale(text.px);
  const int thickness = kTextThickness;
  int baseline = 0;
  const cv::Size extent = cv::getTextSize(s, kFont, scale, thickness, &baseline);
  const double shift = text.anchor == Anchor::start    ? 0.0
                       : text.anchor == Anchor::middle ? extent.width / 2.0
                                                       : static_cast<double>(extent.width);
  if (!text.vertical) {
    cv::putText(image, s, pixel({text.at.x - shift, text.at.y}), kFont, scale, bgr(kText),
                thickness, cv::LINE_AA);
    return;
  }
  // Vertical: draw horizontally on a white patch, turn it a quarter counter-clockwise (its
  // top row becomes its left column) and darken the image with it.
  const int ascent = extent.height + thickness;
  cv::Mat patch(ascent + baseline + thickness, extent.width + 2 * thickness, CV_8UC3, bgr(kWhite));
  cv::putText(patch, s, cv::Point(thickness, ascent), kFont, scale, bgr(kText), thickness,
              cv::LINE_AA);
  cv::Mat turned;
  cv::rotate(patch, turned, cv::ROTATE_90_COUNTERCLOCKWISE);
  // In `turned`, the baseline is column `ascent` and the text starts at the bottom row.
  const int left = static_cast<int>(std::lround(text.at.x)) - ascent;
  const int bottom = static_cast<int>(std::lround(text.at.y + shift)) + thickness;
  const cv::Rect where(left, bottom - turned.rows, turned.cols, turned.rows);
  const cv::Rect visible = where & cv::Rect(0, 0, image.cols, image.rows);
  if (visible.empty()) return;
  cv::Mat target = image(visible);
  cv::min(target, turned(visible - where.tl()), target);
}

cv::Mat render_image(const Scene& scene) {
  cv::Mat image(scene.size.height, scene.size.width, CV_8UC3, bgr(kWhite));
  for (const Item& item : scene.items) {
    if (const auto* line = std::get_if<Line>(&item)) {
      cv::line(image, pixel(line->a), pixel(line->b), bgr(line->stroke), stroke(line->width),
               cv::LINE_8);
    } else if (const auto* polygon = std::get_if<Polygon>(&item)) {
      std::vector<cv::Point> points;
      for (const auto& p : polygon->points) points.push_back(pixel(p));
      const std::vector<std::vector<cv::Point>> contours{points};
      cv::fillPoly(image, contours, bgr(polygon->fill), cv::LINE_8);
      cv::polylines(image, contours, true, bgr(polygon->stroke), stroke(polygon->width),
                    cv::LINE_8);
    } else if (const auto* circle = std::get_if<Circle>(&item)) {
      cv::circle(image, pixel(circle->centre), static_cast<int>(std::lround(circle->radius)),
                 bgr(circle->fill), cv::FILLED, cv::LINE_AA);
    } else if (const auto* text = std::get_if<Text>(&item)) {
      draw_text(image, *text);
    }
  }
  return image;
}

// ---------------------------------------------------------------------------------------------
// Ticks. Candidate steps are 1, 2, 2.5 and 5 times a power of ten (2.5 left out, and steps
// below 1, for integer axes); each candidate's ticks are the multiples of the step that enclose
// the range. The chosen one minimises |ticks − target| + 12 × (the share of the axis the data
// leave empty): near the target count without wasting much of the plot (the weight lets
// -3..47 take -10..50 by tens, 7 ticks, rather than -20..60 by twenties).

std::vector<double> ticks_at(double low, double high, double step) {
  // A relative slack so that a bound sitting on a multiple of the step gets no extra tick.
  const double first = std::floor(low / step + 1e-9);
  const double last = std::ceil(high / step - 1e-9);
  std::vector<double> ticks;
  for (double i = first; i <= last + 0.5; i += 1.0) {
    const double t = i * step;
    ticks.push_back(t == 0.0 ? 0.0 : t);  // no -0
  }
  return ticks;
}

std::vector<double> nice_ticks_of(double low, double high, int target, bool integer) {
  if (!std::isfinite(low) || !std::isfinite(high) || low > high || target < 2) {
    throw std::invalid_argument("nice ticks: range [" + std::to_string(low) + ", " +
                                std::to_string(high) + "] with " + std::to_string(target) +
                                " ticks");
  }
  if (low == high) {
    const double pad = integer ? 1.0 : low == 0.0 ? 1.0 : 0.1 * std::abs(low);
    low -= pad;
    high += pad;
  }
  const double raw = (high - low) / static_cast<double>(target - 1);
  const double decade = std::floor(std::log10(raw));
  std::vector<double> best;
  double best_score = std::numeric_limits<double>::infinity();
  for (double e = decade - 1.0; e <= decade + 1.0; e += 1.0) {
    for (double m : {1.0, 2.0, 2.5, 5.0}) {
      const double step = m * std::pow(10.0, e);
      if (integer && (step < 1.0 || m == 2.5)) continue;
      std::vector<double> ticks = ticks_at(low, high, step);
      const double waste = 1.0 - (high - low) / (ticks.back() - ticks.front());
      const double score =
          std::abs(static_cast<double>(ticks.size()) - static_cast<double>(target)) + 12.0 * waste;
      if (score < best_score) {
        best_score = score;
        best = std::move(ticks);
      }
    }
  }
  if (best.empty()) best = ticks_at(low, high, 1.0);  // an integer axis on a tiny range
  return best;
}

// ---------------------------------------------------------------------------------------------
// Shared pieces of the figures.

// The largest font size from `px` down to kMinLabelPx at which `text` is at most `room` wide.
double fitting_px(const std::string& text, double px, double room) {
  while (px > kMinLabelPx && text_width(text, px) > room) px -= 0.5;
  return px;
}

// Where to centre a text `width` wide near `x` so that it stays inside the figure.
double inside(double x, double width, const FigureSize& size) {
  return std::clamp(x, width / 2.0 + 2.0,
                    std::max(width / 2.0 + 2.0, size.width - width / 2.0 - 2.0));
}

// A line of text centred on the figure at baseline y, shrunk to fit its width.
void add_centred(Scene& scene, const std::string& text, double y, double px, bool bold,
                 const char* css) {
  const double fitted = fitting_px(text, px, scene.size.width - 2.0 * kPad);
  scene.text({scene.size.width / 2.0, y}, text, fitted, Anchor::middle, css, false, bold);
}

// The title, centred on the top line; returns the y below it.
double add_title(Scene& scene, const std::string& title) {
  if (title.empty()) return kPad;
  add_centred(scene, title, kPad + cap_height(kTitlePx), kTitlePx, true, "title");
  return kPad + kTitlePx + 6.0;
}

void add_frame(Scene& scene, const PlotArea& a) {
  const cv::Point2d tl{a.left, a.top}, tr{a.right, a.top}, bl{a.left, a.bottom},
      br{a.right, a.bottom};
  scene.line(tl, tr, 1.0, kFrame, "frame");
  scene.line(tr, br, 1.0, kFrame, "frame");
  scene.line(bl, br, 1.0, kFrame, "frame");
  scene.line(tl, bl, 1.0, kFrame, "frame");
}

double tick_step(const std::vector<double>& ticks) {
  return ticks.size() > 1 ? ticks[1] - ticks[0] : 1.0;
}

double max_tick_label_width(const std::vector<double>& ticks) {
  double width = 0.0;
  for (double t : ticks)
    width = std::max(width, text_width(tick_label(t, tick_step(ticks)), kTickPx));
  return width;
}

void check_values(const std::vector<double>& values, const std::string& what) {
  for (double v : values) {
    if (!std::isfinite(v)) throw std::invalid_argument(what + " holds a non-finite value");
  }
}

// ---------------------------------------------------------------------------------------------
// Box plot.

struct BoxSizes {
  double thin = 0.0, thick = 0.0, gap = 0.0;
};

BoxSizes box_sizes(double slot) {
  BoxSizes s;
  s.thick = std::min(0.36 * slot, 90.0);
  s.thin = s.thick / 2.0;
  s.gap = std::min(0.06 * slot, 12.0);
  return s;
}

// How the group labels fit under their slots: on one row in a font shrunk down to 10 px if
// need be; else staggered on two rows (odd groups lower), each label then having two slots'
// width, in a font shrunk down to kMinLabelPx (beyond which they may overlap).
struct GroupLabels {
  double px = kTickPx;
  bool staggered = false;
};

GroupLabels group_labels(const BoxPlot& plot, double slot) {
  const auto fits = [&](double px, double room) {
    for (const auto& g : plot.groups) {
      if (text_width(g.label, px) > room) return false;
    }
    return true;
  };
  GroupLabels labels;
  for (labels.px = kTickPx; labels.px >= 10.0; labels.px -= 0.5) {
    if (fits(labels.px, 0.95 * slot)) return labels;
  }
  labels.staggered = true;
  for (labels.px = kTickPx; labels.px > kMinLabelPx; labels.px -= 0.5) {
    if (fits(labels.px, 1.9 * slot)) break;
  }
  return labels;
}

// The height the group labels take below the plot area's tick marks.
double group_labels_height(const GroupLabels& labels) {
  return 4.0 + labels.px + (labels.staggered ? labels.px + 3.0 : 0.0);
}

struct Legend {
  bool design = false, reality = false;
};

Legend legend_of(const BoxPlot& plot) {
  Legend l;
  for (const auto& g : plot.groups) {
    l.design = l.design || !g.design.empty();
    l.reality = l.reality || !g.reality.empty();
  }
  return l;
}

constexpr const char* kDesignLegend = "design model";
constexpr const char* kRealityLegend = "reality";

// The box's outline, notched: it narrows to half its width at the median.
std::vector<cv::Point2d> notched_box(const BoxStats& s, double left, double right, const Axis& y) {
  const double indent = (right - left) / 4.0;
  const double q1 = y.to_pixel(s.lower_hinge), q3 = y.to_pixel(s.upper_hinge);
  const double lo = y.to_pixel(s.notch_low), hi = y.to_pixel(s.notch_high);
  const double m = y.to_pixel(s.median);
  return {{left, q1},  {left, lo},  {left + indent, m},  {left, hi},  {left, q3},
          {right, q3}, {right, hi}, {right - indent, m}, {right, lo}, {right, q1}};
}

Scene box_plot_scene(const BoxPlot& plot, const BoxPlotLayout& layout) {
  Scene scene;
  scene.size = layout.size;
  const PlotArea& a = layout.area;
  const Axis& y = layout.y;
  add_title(scene, plot.title);

  // Legend, right-aligned above the plot area: a thin and a thick swatch with their names.
  const Legend legend = legend_of(plot);
  {
    const double base = a.top - 8.0;  // baseline of the legend's text
    const double swatch_h = cap_height(kTickPx) + 2.0;
    double x = a.right;
    auto entry = [&](const char* name, double swatch_w, Rgb fill, const char* css) {
      x -= text_width(name, kTickPx);
      scene.text({x, base}, name, kTickPx, Anchor::start, "legend");
      x -= 5.0 + swatch_w;
      const std::vector<cv::Point2d> swatch = {
          {x, base - swatch_h}, {x + swatch_w, base - swatch_h}, {x + swatch_w, base}, {x, base}};
      scene.items.push_back(Polygon{swatch, fill, kBlack, 1.0, css});
      x -= 16.0;
    };
    if (legend.reality) entry(kRealityLegend, 14.0, kRealityFill, "legend reality");
    if (legend.design) entry(kDesignLegend, 7.0, kDesignFill, "legend design");
  }

  // Grid and y axis.
  const double step = tick_step(y.ticks);
  for (double t : y.ticks) {
    const double py = y.to_pixel(t);
    scene.line({a.left, py}, {a.right, py}, 1.0, kGrid, "grid");
    scene.line({a.left - kTick, py}, {a.left, py}, 1.0, kFrame, "tick");
    scene.text({a.left - kTick - 3.0, py + cap_height(kTickPx) / 2.0}, tick_label(t, step), kTickPx,
               Anchor::end, "tick-label");
  }
  add_frame(scene, a);
  if (!plot.y_label.empty()) {
    scene.text({kPad + cap_height(kLabelPx), (a.top + a.bottom) / 2.0}, plot.y_label, kLabelPx,
               Anchor::middle, "y-label", true);
  }

  // Group labels.
  const double slot = (a.right - a.left) / static_cast<double>(plot.groups.size());
  const GroupLabels labels = group_labels(plot, slot);
  for (std::size_t g = 0; g < plot.groups.size(); ++g) {
    const bool lower = labels.staggered && g % 2 == 1;
    const double tick = kTick + (lower ? labels.px + 3.0 : 0.0);
    scene.line({layout.slots[g], a.bottom}, {layout.slots[g], a.bottom + tick}, 1.0, kFrame,
               "tick");
    const double x =
        inside(layout.slots[g], text_width(plot.groups[g].label, labels.px), scene.size);
    scene.text({x, a.bottom + tick + 4.0 + cap_height(labels.px)}, plot.groups[g].label, labels.px,
               Anchor::middle, "group-label");
  }

  // Boxes: whiskers and staples first, then the box, then its median on top.
  for (const BoxGeometry& box : layout.boxes) {
    const BoxStats& s = box.stats;
    const double centre = (box.left + box.right) / 2.0;
    const double staple = (box.right - box.left) / 4.0;
    const std::string kind = box.reality ? "reality" : "design";
    for (const auto& [hinge, end] :
         {std::pair{s.upper_hinge, s.max}, std::pair{s.lower_hinge, s.min}}) {
      const double at = y.to_pixel(end);
      scene.line({centre, y.to_pixel(hinge)}, {centre, at}, 1.0, kBlack, "whisker " + kind);
      scene.line({centre - staple, at}, {centre + staple, at}, 1.0, kBlack, "staple " + kind);
    }
    scene.items.push_back(Polygon{notched_box(s, box.left, box.right, y),
                                  box.reality ? kRealityFill : kDesignFill, kBlack, 1.0,
                                  "box " + kind});
    const double indent = (box.right - box.left) / 4.0;
    const double m = y.to_pixel(s.median);
    scene.line({box.left + indent, m}, {box.right - indent, m}, box.reality ? 3.0 : 2.0, kBlack,
               "median " + kind);
  }
  return scene;
}

// ---------------------------------------------------------------------------------------------
// Rank plot.

void check_rank_plot(const RankPlot& plot) {
  const std::size_t k = plot.methods.size();
  const RankSummary& s = plot.summary;
  if (k == 0) throw std::invalid_argument("rank plot: no method");
  if (s.average_ranks.size() != k || s.ci_low.size() != k || s.ci_high.size() != k) {
    throw std::invalid_argument(
        "rank plot: " + std::to_string(k) + " method names for a summary of " +
        std::to_string(s.average_ranks.size()) + " ranks and " + std::to_string(s.ci_low.size()) +
        "/" + std::to_string(s.ci_high.size()) + " interval bounds");
  }
  check_values(s.average_ranks, "rank plot: the average ranks");
}

// The caption under the title: the Friedman test, and what the bars are. On one line if it
// fits the figure's width in a font of 10 px or more, else on two.
std::vector<std::string> rank_caption(const RankPlot& plot, const FigureSize& size) {
  const RankSummary& s = plot.summary;
  std::vector<std::string> parts;
  if (std::isnan(s.statistic)) {
    parts.push_back("Friedman test undefined (every block tied), " + std::to_string(s.blocks) +
                    " blocks");
  } else {
    parts.push_back("Friedman chi-squared = " + fixed(s.statistic, 2) +
                    ", df = " + std::to_string(s.df) + ", p = " + general(s.p_value, 3) + ", " +
                    std::to_string(s.blocks) + " blocks");
  }
  if (std::isfinite(s.critical_difference)) {
    parts.push_back("bars: Conover " + general(100.0 * plot.confidence, 3) + "% intervals");
  }
  if (parts.size() == 1) return parts;
  const std::string joined = parts[0] + "; " + parts[1];
  if (fitting_px(joined, kTickPx, size.width - 2.0 * kPad) >= 10.0) return {joined};
  return parts;
}

// Height of the title and caption above a rank plot's area.
double rank_heading_height(const RankPlot& plot, const FigureSize& size) {
  const double title = plot.title.empty() ? kPad : kPad + kTitlePx + 6.0;
  return title + static_cast<double>(rank_caption(plot, size).size()) * (kTickPx + 3.0) + 9.0;
}

Scene rank_plot_scene(const RankPlot& plot, const RankPlotLayout& layout) {
  Scene scene;
  scene.size = layout.size;
  const PlotArea& a = layout.area;
  const Axis& x = layout.x;
  const RankSummary& s = plot.summary;
  double baseline = add_title(scene, plot.title) + cap_height(kTickPx);
  for (const std::string& line : rank_caption(plot, scene.size)) {
    add_centred(scene, line, baseline, kTickPx, false, "caption");
    baseline += kTickPx + 3.0;
  }

  const double step = tick_step(x.ticks);
  for (double t : x.ticks) {
    const double px = x.to_pixel(t);
    scene.line({px, a.top}, {px, a.bottom}, 1.0, kGrid, "grid");
    scene.line({px, a.bottom}, {px, a.bottom + kTick}, 1.0, kFrame, "tick");
    scene.text({px, a.bottom + kTick + 4.0 + cap_height(kTickPx)}, tick_label(t, step), kTickPx,
               Anchor::middle, "tick-label");
  }
  add_frame(scene, a);
  scene.text({(a.left + a.right) / 2.0, scene.size.height - kPad - 2.0},
             "average rank (lower is better)", kLabelPx, Anchor::middle, "x-label");

  for (std::size_t j = 0; j < plot.methods.size(); ++j) {
    const double py = layout.rows[j];
    scene.text({a.left - 8.0, py + cap_height(kTickPx) / 2.0}, plot.methods[j], kTickPx,
               Anchor::end, "method");
    if (std::isfinite(s.ci_low[j]) && std::isfinite(s.ci_high[j])) {
      const double lo = x.to_pixel(s.ci_low[j]), hi = x.to_pixel(s.ci_high[j]);
      scene.line({lo, py}, {hi, py}, 2.0, kBlack, "interval");
      scene.line({lo, py - 5.0}, {lo, py + 5.0}, 2.0, kBlack, "interval-end");
      scene.line({hi, py - 5.0}, {hi, py + 5.0}, 2.0, kBlack, "interval-end");
    }
    scene.items.push_back(Circle{{x.to_pixel(s.average_ranks[j]), py}, 4.5, kBlack, "rank"});
  }
  return scene;
}

}  // namespace

// -----------------------------------------------------------------------------------------------
// Public functions.

double Axis::to_pixel(double value) const {
  return pixel_low + (value - value_low) * (pixel_high - pixel_low) / (value_high - value_low);
}

double Axis::to_value(double pixel_coordinate) const {
  return value_low +
         (pixel_coordinate - pixel_low) * (value_high - value_low) / (pixel_high - pixel_low);
}

std::vector<double> nice_ticks(double low, double high, int target) {
  return nice_ticks_of(low, high, target, false);
}

std::string tick_label(double value, double step) {
  step = std::abs(step);
  int decimals = 0;
  if (step > 0.0 && std::isfinite(step)) {
    // The fewest decimals that write the step exactly (up to rounding noise).
    while (decimals < 12) {
      const double scaled = step * std::pow(10.0, decimals);
      if (std::abs(scaled - std::round(scaled)) <= 1e-6 * std::max(1.0, scaled)) break;
      ++decimals;
    }
    if (std::abs(value) < 1e-9 * step) value = 0.0;
  }
  std::string s = fixed(value, decimals);
  if (s.find_first_not_of("-0.") == std::string::npos && s.front() == '-') s.erase(0, 1);
  return s;
}

BoxPlotLayout box_plot_layout(const BoxPlot& plot, const FigureSize& size) {
  check_size(size);
  if (plot.groups.empty()) throw std::invalid_argument("box plot '" + plot.title + "': no group");
  BoxPlotLayout layout;
  layout.size = size;
  double low = std::numeric_limits<double>::infinity();
  double high = -low;
  std::vector<std::pair<BoxStats, BoxStats>> stats;
  for (std::size_t g = 0; g < plot.groups.size(); ++g) {
    const BoxGroup& group = plot.groups[g];
    if (group.design.empty() && group.reality.empty()) {
      throw std::invalid_argument("box plot '" + plot.title + "': group " + std::to_string(g) +
                                  " ('" + group.label + "') has no values");
    }
    check_values(group.design, "box plot: group '" + group.label + "' (design)");
    check_values(group.reality, "box plot: group '" + group.label + "' (reality)");
    // The axis holds the notches too: they may reach beyond the extremes.
    for (const auto* values : {&group.design, &group.reality}) {
      if (values->empty()) continue;
      const BoxStats s = box_stats(*values);
      low = std::min({low, s.min, s.notch_low});
      high = std::max({high, s.max, s.notch_high});
    }
  }
  layout.y.ticks = nice_ticks(low, high, 5);
  layout.y.value_low = layout.y.ticks.front();
  layout.y.value_high = layout.y.ticks.back();

  // Margins: title and legend above; y label and tick labels left; group labels below.
  PlotArea& a = layout.area;
  a.top = (plot.title.empty() ? kPad : kPad + kTitlePx + 6.0) + kTickPx + 12.0;
  a.left = kPad + (plot.y_label.empty() ? 0.0 : kLabelPx + 6.0) +
           max_tick_label_width(layout.y.ticks) + 3.0 + kTick;
  a.right = size.width - kPad - 4.0;
  const double slot = (a.right - a.left) / static_cast<double>(plot.groups.size());
  a.bottom = size.height - kPad - kTick - group_labels_height(group_labels(plot, slot));
  if (a.right - a.left < 40.0 || a.bottom - a.top < 40.0) {
    throw std::invalid_argument("box plot '" + plot.title + "': figure too small");
  }
  // A few pixels between the extreme ticks and the frame.
  layout.y.pixel_low = a.bottom - 6.0;
  layout.y.pixel_high = a.top + 6.0;

  const BoxSizes sizes = box_sizes(slot);
  for (std::size_t g = 0; g < plot.groups.size(); ++g) {
    const BoxGroup& group = plot.groups[g];
    const double centre = a.left + (static_cast<double>(g) + 0.5) * slot;
    layout.slots.push_back(centre);
    const bool both = !group.design.empty() && !group.reality.empty();
    double x = both ? centre - (sizes.thin + sizes.gap + sizes.thick) / 2.0 : 0.0;
    if (!group.design.empty()) {
      if (!both) x = centre - sizes.thin / 2.0;
      layout.boxes.push_back({g, false, box_stats(group.design), x, x + sizes.thin});
      x += sizes.thin + sizes.gap;
    }
    if (!group.reality.empty()) {
      if (!both) x = centre - sizes.thick / 2.0;
      layout.boxes.push_back({g, true, box_stats(group.reality), x, x + sizes.thick});
    }
  }
  return layout;
}

RankPlotLayout rank_plot_layout(const RankPlot& plot, const FigureSize& size) {
  check_size(size);
  check_rank_plot(plot);
  const RankSummary& s = plot.summary;
  const std::size_t k = plot.methods.size();
  RankPlotLayout layout;
  layout.size = size;
  // The axis shows every possible rank, 1..k, and every interval.
  double low = 1.0, high = static_cast<double>(k);
  for (std::size_t j = 0; j < k; ++j) {
    low = std::min(low, s.average_ranks[j]);
    high = std::max(high, s.average_ranks[j]);
    if (std::isfinite(s.ci_low[j])) low = std::min(low, s.ci_low[j]);
    if (std::isfinite(s.ci_high[j])) high = std::max(high, s.ci_high[j]);
  }
  layout.x.ticks = nice_ticks_of(low, high, 5, true);
  layout.x.value_low = layout.x.ticks.front();
  layout.x.value_high = layout.x.ticks.back();

  double widest = 0.0;
  for (const auto& m : plot.methods) widest = std::max(widest, text_width(m, kTickPx));
  PlotArea& a = layout.area;
  a.top = rank_heading_height(plot, size);
  a.left = kPad + widest + 8.0;
  a.right = size.width - kPad - 8.0;
  a.bottom = size.height - kPad - kLabelPx - 8.0 - kTick - 4.0 - kTickPx;
  if (a.right - a.left < 40.0 || a.bottom - a.top < 20.0) {
    throw std::invalid_argument("rank plot '" + plot.title + "': figure too small");
  }
  layout.x.pixel_low = a.left + 10.0;
  layout.x.pixel_high = a.right - 10.0;
  const double row = (a.bottom - a.top) / static_cast<double>(k);
  for (std::size_t j = 0; j < k; ++j) {
    layout.rows.push_back(a.top + (static_cast<double>(j) + 0.5) * row);
  }
  return layout;
}

std::string to_svg(const BoxPlot& plot, const FigureSize& size) {
  return render_svg(box_plot_scene(plot, box_plot_layout(plot, size)));
}

std::string to_svg(const RankPlot& plot, const FigureSize& size) {
  return render_svg(rank_plot_scene(plot, rank_plot_layout(plot, size)));
}

cv::Mat to_image(const BoxPlot& plot, const FigureSize& size) {
  return render_image(box_plot_scene(plot, box_plot_layout(plot, size)));
}

cv::Mat to_image(const RankPlot& plot, const FigureSize& size) {
  return render_image(rank_plot_scene(plot, rank_plot_layout(plot, size)));
}

}  // namespace habanero::study
