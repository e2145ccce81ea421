#pragma once
// Small line/scatter plots drawn with OpenCV (axes, ticks, labels with cv::putText), enough to
// look at a fit against its data without another tool. Figures stack panels that share the
// horizontal axis's kind (time) but each has its own range.
#include <filesystem>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace habanero::calibration {

struct PlotSeries {
  enum class Style { kLine, kDots, kCrosses };
  std::vector<double> x, y;  ///< NaN in y breaks a line / skips a dot
  cv::Scalar colour;         ///< BGR
  Style style = Style::kLine;
  std::string label;  ///< legend entry; empty for none
  /// False: the series does not widen the axes, and points outside are drawn on the frame's
  /// edge (outliers on a residual plot, so the inliers keep a readable scale).
  bool sets_range = true;
};

/// A shaded stretch of the horizontal axis (UV on).
struct PlotBand {
  double from, to;
  cv::Scalar colour;
};

struct PlotPanel {
  std::string title;
  std::string x_label;
  std::string y_label;
  std::vector<PlotSeries> series;
  std::vector<PlotBand> bands;
  bool zero_line = false;     ///< draw y = 0 (residual panels)
  bool equal_aspect = false;  ///< same scale on both axes (paths in the plane)
};

/// Renders panels stacked vertically, `width` pixels wide, `panel_height` pixels each.
cv::Mat render_figure(const std::vector<PlotPanel>& panels, int width = 1200,
                      int panel_height = 240);
/// Writes `image` as PNG atomically; throws core::UsageError on failure.
void write_png(const std::filesystem::path& path, const cv::Mat& image);

/// Tick positions for [lo, hi]: multiples of 1, 2 or 5 × 10^k, about `target` of them.
std::vector<double> nice_ticks(double lo, double hi, int target = 6);

}  // namespace habanero::calibration
