#include "calibration/plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/atomic_file.h"
#include "core/error.h"

namespace habanero::calibration {

namespace {

constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;
constexpr double kFontScale = 0.42;
const cv::Scalar kInk(40, 40, 40);
const cv::Scalar kGrid(225, 225, 225);

std::string tick_label(double v, double step) {
  char buffer[32];
  if (std::abs(v) < step * 1e-6) v = 0.0;
  const double magnitude = std::max(std::abs(v), step);
  if (magnitude >= 1e5 || magnitude < 1e-3) {
    std::snprintf(buffer, sizeof buffer, "%.2g", v);
  } else {
    const int decimals = std::max(0, -static_cast<int>(std::floor(std::log10(step) + 1e-9)));
    std::snprintf(buffer, sizeof buffer, "%.*f", decimals, v);
  }
  return buffer;
}

struct Range {
  double lo = std::numeric_limits<double>::infinity();
  double hi = -std::numeric_limits<double>::infinity();
  void add(double v) {
    if (!std::isfinite(v)) return;
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  void finish() {
    if (!(lo <= hi)) {
      lo = 0.0;
      hi = 1.0;
    }
    if (hi - lo < 1e-12 * std::max(1.0, std::abs(hi))) {
      const double pad = std::max(std::abs(hi) * 0.05, 1e-9);
      lo -= pad;
      hi += pad;
    }
  }
};

void draw_panel(cv::Mat& image, const cv::Rect& area, const PlotPanel& panel) {
  const int left = 78, right = 16, top = 24, bottom = 40;
  cv::Rect plot(area.x + left, area.y + top, area.width - left - right, area.height - top - bottom);
  Range xr, yr;
  for (const auto& s : panel.series) {
    for (std::size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
      if (!std::isfinite(s.y[i])) continue;
      xr.add(s.x[i]);
      if (s.sets_range) yr.add(s.y[i]);
    }
  }
  if (panel.zero_line) yr.add(0.0);
  xr.finish();
  yr.finish();
  const double ypad = 0.05 * (yr.hi - yr.lo);
  yr.lo -= ypad;
  yr.hi += ypad;
  if (panel.equal_aspect) {
    // Widen the narrower range so a metre is as long across as up.
    const double sx = (xr.hi - xr.lo) / plot.width, sy = (yr.hi - yr.lo) / plot.height;
    const double s = std::max(sx, sy);
    const double cx = 0.5 * (xr.lo + xr.hi), cy = 0.5 * (yr.lo + yr.hi);
    xr.lo = cx - 0.5 * s * plot.width;
    xr.hi = cx + 0.5 * s * plot.width;
    yr.lo = cy - 0.5 * s * plot.height;
    yr.hi = cy + 0.5 * s * plot.height;
  }
  auto px = [&](double x) {
    return plot.x + static_cast<int>(std::lround((x - xr.lo) / (xr.hi - xr.lo) * plot.width));
  };
  auto py = [&](double y) {
    return plot.y + plot.height -
           static_cast<int>(std::lround((y - yr.lo) / (yr.hi - yr.lo) * plot.height));
  };

  for (const auto& band : panel.bands) {
    const int a = std::clamp(px(band.from), plot.x, plot.x + plot.width);
    const int b = std::clamp(px(band.to), plot.x, plot.x + plot.width);
    if (b > a)
      cv::rectangle(image, cv::Rect(a, plot.y, std::max(b - a, 1), plot.height), band.colour,
                    cv::FILLED);
  }
  const auto xticks = nice_ticks(xr.lo, xr.hi, 10);
  const auto yticks = nice_ticks(yr.lo, yr.hi, 5);
  const double xstep = xticks.size() > 1 ? xticks[1] - xticks[0] : 1.0;
  const double ystep = yticks.size() > 1 ? yticks[1] - yticks[0] : 1.0;
  for (double t : xticks) {
    const int x = px(t);
    cv::line(image, {x, plot.y}, {x, plot.y + plot.height}, kGrid, 1);
    cv::line(image, {x, plot.y + plot.height}, {x, plot.y + plot.height + 4}, kInk, 1);
    const std::string label = tick_label(t, xstep);
    int base = 0;
    const auto size = cv::getTextSize(label, kFont, kFontScale, 1, &base);
    cv::putText(image, label, {x - size.width / 2, plot.y + plot.height + 18}, kFont, kFontScale,
                kInk, 1, cv::LINE_AA);
  }
  for (double t : yticks) {
    const int y = py(t);
    cv::line(image, {plot.x, y}, {plot.x + plot.width, y}, kGrid, 1);
    cv::line(image, {plot.x - 4, y}, {plot.x, y}, kInk, 1);
    const std::string label = tick_label(t, ystep);
    int base = 0;
    const auto size = cv::getTextSize(label, kFont, kFontScale, 1, &base);
    cv::putText(image, label, {plot.x - 8 - size.width, y + size.height / 2}, kFont, kFontScale,
                kInk, 1, cv::LINE_AA);
  }
  if (panel.zero_line && yr.lo < 0 && yr.hi > 0) {
    cv::line(image, {plot.x, py(0)}, {plot.x + plot.width, py(0)}, cv::Scalar(150, 150, 150), 1);
  }

  // Data are drawn into the frame's sub-image, so nothing spills over the axes.
  cv::Mat clip = image(plot);
  const cv::Point origin(plot.x, plot.y);
  for (const auto& s : panel.series) {
    bool have = false;
    cv::Point last;
    for (std::size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
      if (!std::isfinite(s.y[i]) || !std::isfinite(s.x[i])) {
        have = false;
        continue;
      }
      cv::Point p = cv::Point(px(s.x[i]), py(s.y[i])) - origin;
      if (!s.sets_range) {
        p.x = std::clamp(p.x, 0, plot.width - 1);
        p.y = std::clamp(p.y, 0, plot.height - 1);
      }
      switch (s.style) {
        case PlotSeries::Style::kLine:
          if (have) cv::line(clip, last, p, s.colour, 1, cv::LINE_AA);
          break;
        case PlotSeries::Style::kDots:
          cv::circle(clip, p, 1, s.colour, cv::FILLED, cv::LINE_AA);
          break;
        case PlotSeries::Style::kCrosses:
          cv::drawMarker(clip, p, s.colour, cv::MARKER_CROSS, 7, 1, cv::LINE_AA);
          break;
      }
      last = p;
      have = true;
    }
  }
  cv::rectangle(image, plot, kInk, 1);

  // Titles and legend: the unit at the top of the vertical axis, the title after it.
  int base = 0;
  const auto ysize = cv::getTextSize(panel.y_label, kFont, kFontScale, 1, &base);
  cv::putText(image, panel.y_label, {area.x + 6, area.y + 16}, kFont, kFontScale, kInk, 1,
              cv::LINE_AA);
  cv::putText(image, panel.title,
              {std::max(area.x + left, area.x + 6 + ysize.width + 14), area.y + 16}, kFont, 0.5,
              kInk, 1, cv::LINE_AA);
  const auto xsize = cv::getTextSize(panel.x_label, kFont, kFontScale, 1, &base);
  cv::putText(image, panel.x_label, {plot.x + plot.width - xsize.width, area.y + area.height - 6},
              kFont, kFontScale, kInk, 1, cv::LINE_AA);
  int lx = plot.x + plot.width - 8;
  for (auto it = panel.series.rbegin(); it != panel.series.rend(); ++it) {
    if (it->label.empty()) continue;
    const auto size = cv::getTextSize(it->label, kFont, kFontScale, 1, &base);
    lx -= size.width;
    cv::putText(image, it->label, {lx, area.y + 16}, kFont, kFontScale, kInk, 1, cv::LINE_AA);
    lx -= 22;
    const cv::Point mark(lx + 8, area.y + 12);
    if (it->style == PlotSeries::Style::kLine) {
      cv::line(image, mark - cv::Point(8, 0), mark + cv::Point(8, 0), it->colour, 2);
    } else if (it->style == PlotSeries::Style::kDots) {
      cv::circle(image, mark, 3, it->colour, cv::FILLED);
    } else {
      cv::drawMarker(image, mark, it->colour, cv::MARKER_CROSS, 9, 1);
    }
    lx -= 18;
  }
}

}  // namespace

std::vector<double> nice_ticks(double lo, double hi, int target) {
  std::vector<double> ticks;
  if (!(hi > lo) || !std::isfinite(lo) || !std::isfinite(hi)) return ticks;
  const double raw = (hi - lo) / std::max(target, 1);
  const double magnitude = std::pow(10.0, std::floor(std::log10(raw)));
  double step = magnitude;
  for (double m : {1.0, 2.0, 5.0, 10.0}) {
    step = m * magnitude;
    if (step >= raw) break;
  }
  for (double t = std::ceil(lo / step) * step; t <= hi + 1e-9 * step; t += step) {
    ticks.push_back(t);
  }
  return ticks;
}

cv::Mat render_figure(const std::vector<PlotPanel>& panels, int width, int panel_height) {
  cv::Mat image(panel_height * static_cast<int>(std::max<std::size_t>(panels.size(), 1)), width,
                CV_8UC3, cv::Scalar(255, 255, 255));
  for (std::size_t k = 0; k < panels.size(); ++k) {
    draw_panel(image, cv::Rect(0, static_cast<int>(k) * panel_height, width, panel_height),
               panels[k]);
  }
  return image;
}

void write_png(const std::filesystem::path& path, const cv::Mat& image) {
  std::vector<unsigned char> bytes;
  if (!cv::imencode(".png", image, bytes)) {
    throw core::UsageError("cannot write '" + path.string() + "': PNG encoding failed");
  }
  core::AtomicFile out(path);
  out.stream().write(reinterpret_cast<const char*>(bytes.data()),
                     static_cast<std::streamsize>(bytes.size()));
  out.commit();
}

}  // namespace habanero::calibration
