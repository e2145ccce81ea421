#pragma once
// The figures of a reality-gap study, after the paper's Fig. 5: per mission, a box plot with
// one group per method, each holding a thin box (the design model's values) and a thick box
// (the reality's values) side by side; and the Friedman rank plot of Fig. 5e (one row per
// method: its average rank and its Conover comparison interval, study/statistics.h).
//
// Each figure has two back-ends drawing the same geometry: to_svg() (a standalone SVG 1.1
// document, text escaped for XML, generic sans-serif font) and to_image() (an 8-bit BGR
// cv::Mat drawn with OpenCV's imgproc and its built-in Hershey font, which knows ASCII only:
// any other character is drawn as '?'). The layout functions expose that geometry (pixel
// coordinates, y growing downwards, as in both back-ends) for callers and tests.
//
// Boxes are notched as R's boxplot(notch = TRUE) draws them: the box narrows to half its width
// at the median, the narrowing starting at the notches (median ± notch). Like R, a notch that
// reaches beyond a hinge is drawn there anyway (the box looks folded), since it carries the
// information. Whiskers reach the minimum and maximum (R's range = 0).
//
// Malformed figures (no group, a group without values, a rank summary whose size does not match
// the method names, non-finite values, a size below 160 × 120) throw std::invalid_argument.
#include <opencv2/core/mat.hpp>
#include <string>
#include <vector>

#include "study/statistics.h"

namespace habanero::study {

/// Pixel size of a figure.
struct FigureSize {
  int width = 640;
  int height = 480;
};

/// One method's group of a box plot. An empty vector means the box is absent; at least one of
/// the two must hold values.
struct BoxGroup {
  std::string label;            ///< under the group, on the x axis
  std::vector<double> design;   ///< the design model's (simulation's) values: the thin box
  std::vector<double> reality;  ///< the reality's values: the thick box
};

/// A box plot figure: one per mission.
struct BoxPlot {
  std::string title;
  std::string y_label;  ///< e.g. "F_a (lower is better)"
  std::vector<BoxGroup> groups;
};

/// The Fig. 5e rank plot: methods[j] names column j of the table `summary` was computed from.
struct RankPlot {
  std::string title;
  std::vector<std::string> methods;
  RankSummary summary;
  /// The confidence `summary` was computed at; only written in the caption.
  double confidence = 0.95;
};

/// A linear map between data values and pixel coordinates (along x or y).
struct Axis {
  double value_low = 0.0, value_high = 1.0;  ///< the axis' range: its first and last tick
  double pixel_low = 0.0, pixel_high = 1.0;  ///< the pixel coordinates of those two values
  std::vector<double> ticks;                 ///< increasing, from value_low to value_high
  double to_pixel(double value) const;
  double to_value(double pixel) const;
};

/// About `target` round tick values, multiples of a step of 1, 2, 2.5 or 5 times a power of
/// ten, the first and last enclosing [low, high]: of the candidate steps, the one minimising
/// |tick count − target| + 12 × (share of the axis left empty by the range). A degenerate
/// range (low == high) is widened around its value. (The rank plot's axis uses the same rule
/// with integer steps.) Throws std::invalid_argument if low > high, either is not finite, or
/// target < 2.
std::vector<double> nice_ticks(double low, double high, int target = 5);

/// The text of tick value `value` on an axis whose ticks are `step` apart, with the decimals
/// the step needs, the same for every tick of the axis as R writes them ("0.0", "2.5", "10.0"
/// for steps of 2.5), never "-0".
std::string tick_label(double value, double step);

/// The plot area of a figure, in pixels.
struct PlotArea {
  double left = 0.0, top = 0.0, right = 0.0, bottom = 0.0;
};

struct BoxGeometry {
  std::size_t group = 0;  ///< index into BoxPlot::groups
  bool reality = false;   ///< the thick (reality) box, else the thin (design) one
  BoxStats stats;
  double left = 0.0, right = 0.0;  ///< x extent of the box, pixels
};

struct BoxPlotLayout {
  FigureSize size;
  PlotArea area;
  Axis y;                     ///< values to pixel rows; it encloses every value and every notch
  std::vector<double> slots;  ///< per group: the x pixel of its centre (and its label's)
  std::vector<BoxGeometry> boxes;  ///< per group, its design box (if any) then its reality box
};

/// Where everything of a box plot goes at the given size. Group labels that do not fit under
/// their slots shrink, then alternate between two rows.
BoxPlotLayout box_plot_layout(const BoxPlot& plot, const FigureSize& size = {});

struct RankPlotLayout {
  FigureSize size;
  PlotArea area;
  Axis x;                    ///< average ranks to pixel columns
  std::vector<double> rows;  ///< per method: the y pixel of its row
};

/// Where everything of a rank plot goes at the given size. Methods are drawn top to bottom in
/// the order given.
RankPlotLayout rank_plot_layout(const RankPlot& plot, const FigureSize& size = {});

/// The figure as a standalone SVG 1.1 document. Every box is one <polygon> element of class
/// "box design" or "box reality"; rank points are <circle class="rank">, intervals
/// <line class="interval">.
std::string to_svg(const BoxPlot& plot, const FigureSize& size = {});
std::string to_svg(const RankPlot& plot, const FigureSize& size = {});

/// The figure as an 8-bit, 3-channel BGR image of the given size, white background.
cv::Mat to_image(const BoxPlot& plot, const FigureSize& size = {});
cv::Mat to_image(const RankPlot& plot, const FigureSize& size = {});

}  // namespace habanero::study
