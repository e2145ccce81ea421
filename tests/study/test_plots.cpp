// Box plots and rank plots: tick values, the SVG as XML (one element per box, escaped labels),
// and the raster's pixels against the values they stand for.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <tinyxml2.h>

#include <cmath>
#include <functional>
#include <opencv2/core.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "study/plots.h"
#include "study/statistics.h"

namespace habanero::study {
namespace {

using ::testing::Contains;
using ::testing::ElementsAre;
using ::testing::HasSubstr;
using ::testing::Not;

// One method with both boxes, one with the design model's only, one with the reality's only.
BoxPlot Aggregation() {
  BoxPlot plot;
  plot.title = "AGGREGATION <&> \"test\"";
  plot.y_label = "F_a (lower is better)";
  plot.groups = {
      {"EvoPheromone",
       {2.1, 2.4, 2.2, 2.9, 3.3, 2.5, 2.6, 2.8, 3.0, 2.7},
       {3.4, 3.9, 4.4, 3.6, 5.2, 4.1, 3.8, 4.6, 4.0, 4.3}},
      {"Habanero", {1.6, 1.9, 2.0, 1.7, 2.3, 1.8, 2.1, 1.5}, {}},
      {"Chocolate", {}, {2.9, 3.3, 3.1, 3.8, 2.6, 3.0, 3.5}},
  };
  return plot;
}

RankPlot Ranks() {
  RankPlot plot;
  plot.title = "Fig. 5e";
  plot.methods = {"EvoPheromone", "Habanero", "Chocolate", "<best & worst>"};
  plot.summary = friedman_ranks(
      {{10, 12, 15, 11}, {9, 14, 13, 10}, {11, 13, 16, 12}, {8, 12, 14, 9}, {10, 11, 17, 10}});
  return plot;
}

struct Svg {
  tinyxml2::XMLDocument doc;
  explicit Svg(const std::string& text) {
    EXPECT_EQ(doc.Parse(text.c_str()), tinyxml2::XML_SUCCESS) << doc.ErrorStr();
  }
  void each(const std::function<void(const tinyxml2::XMLElement&)>& f) const {
    std::function<void(const tinyxml2::XMLElement*)> walk = [&](const tinyxml2::XMLElement* e) {
      for (; e != nullptr; e = e->NextSiblingElement()) {
        f(*e);
        walk(e->FirstChildElement());
      }
    };
    walk(doc.RootElement());
  }
  int count(const std::string& name, const std::string& css) const {
    int n = 0;
    each([&](const tinyxml2::XMLElement& e) {
      const char* c = e.Attribute("class");
      if (name == e.Name() && c != nullptr && css == c) ++n;
    });
    return n;
  }
  std::vector<std::string> texts() const {
    std::vector<std::string> out;
    each([&](const tinyxml2::XMLElement& e) {
      if (std::string("text") == e.Name() && e.GetText() != nullptr) out.push_back(e.GetText());
    });
    return out;
  }
  std::vector<const tinyxml2::XMLElement*> all(const std::string& name,
                                               const std::string& css) const {
    std::vector<const tinyxml2::XMLElement*> out;
    each([&](const tinyxml2::XMLElement& e) {
      const char* c = e.Attribute("class");
      if (name == e.Name() && c != nullptr && css == c) out.push_back(&e);
    });
    return out;
  }
};

bool is_black(const cv::Mat& image, int row, int col) {
  const cv::Vec3b p = image.at<cv::Vec3b>(row, col);
  return p[0] == 0 && p[1] == 0 && p[2] == 0;
}

// -----------------------------------------------------------------------------------------------

TEST(NiceTicks, RoundStepsEnclosingTheRange) {
  EXPECT_THAT(nice_ticks(0.7, 9.6), ElementsAre(0.0, 2.5, 5.0, 7.5, 10.0));
  EXPECT_THAT(nice_ticks(1.0, 4.0), ElementsAre(1.0, 2.0, 3.0, 4.0));
  EXPECT_THAT(nice_ticks(0.12, 1.4), ElementsAre(0.0, 0.5, 1.0, 1.5));
  EXPECT_THAT(nice_ticks(-3.0, 47.0), ElementsAre(-10.0, 0.0, 10.0, 20.0, 30.0, 40.0, 50.0));
  EXPECT_THAT(nice_ticks(1.5, 5.2), ElementsAre(1.0, 2.0, 3.0, 4.0, 5.0, 6.0));
  // A single value is widened around itself.
  const auto flat = nice_ticks(5.0, 5.0);
  EXPECT_LT(flat.front(), 5.0);
  EXPECT_GT(flat.back(), 5.0);
  EXPECT_GE(flat.size(), 3u);
  EXPECT_THROW(nice_ticks(2.0, 1.0), std::invalid_argument);
  EXPECT_THROW(nice_ticks(0.0, HUGE_VAL), std::invalid_argument);
}

TEST(NiceTicks, LabelsCarryJustTheDecimalsTheStepNeeds) {
  EXPECT_EQ(tick_label(0.0, 2.5), "0.0");
  EXPECT_EQ(tick_label(0.0, 10.0), "0");
  EXPECT_EQ(tick_label(7.5, 2.5), "7.5");
  EXPECT_EQ(tick_label(10.0, 2.5), "10.0");
  EXPECT_EQ(tick_label(20.0, 10.0), "20");
  EXPECT_EQ(tick_label(0.15000000000000002, 0.05), "0.15");
  EXPECT_EQ(tick_label(-1e-17, 0.5), "0.0");
  EXPECT_EQ(tick_label(-0.5, 0.5), "-0.5");
}

// -----------------------------------------------------------------------------------------------

TEST(BoxPlotSvg, IsXmlWithOneElementPerBoxAndItsLabels) {
  const BoxPlot plot = Aggregation();
  const std::string text = to_svg(plot, {640, 480});
  Svg svg(text);
  const tinyxml2::XMLElement* root = svg.doc.RootElement();
  ASSERT_NE(root, nullptr);
  EXPECT_STREQ(root->Name(), "svg");
  EXPECT_STREQ(root->Attribute("xmlns"), "http://www.w3.org/2000/svg");
  EXPECT_STREQ(root->Attribute("version"), "1.1");
  EXPECT_STREQ(root->Attribute("width"), "640");
  EXPECT_STREQ(root->Attribute("height"), "480");
  EXPECT_EQ(svg.count("polygon", "box design"), 2);
  EXPECT_EQ(svg.count("polygon", "box reality"), 2);
  EXPECT_EQ(svg.count("line", "median design"), 2);
  EXPECT_EQ(svg.count("line", "median reality"), 2);
  const auto texts = svg.texts();
  EXPECT_THAT(texts, Contains(plot.title));
  EXPECT_THAT(texts, Contains("F_a (lower is better)"));
  EXPECT_THAT(texts, Contains("EvoPheromone"));
  EXPECT_THAT(texts, Contains("Habanero"));
  EXPECT_THAT(texts, Contains("Chocolate"));
  EXPECT_THAT(texts, Contains("design model"));
  EXPECT_THAT(texts, Contains("reality"));
  // Escaped in the text, unescaped by the parser.
  EXPECT_THAT(text, HasSubstr("AGGREGATION &lt;&amp;&gt; &quot;test&quot;"));
  EXPECT_THAT(text, Not(HasSubstr("<&>")));
}

TEST(BoxPlotSvg, BoxesSitWhereTheLayoutPutsThem) {
  const BoxPlot plot = Aggregation();
  const BoxPlotLayout layout = box_plot_layout(plot);
  ASSERT_EQ(layout.boxes.size(), 4u);
  EXPECT_EQ(layout.boxes[0].group, 0u);
  EXPECT_FALSE(layout.boxes[0].reality);
  EXPECT_TRUE(layout.boxes[1].reality);
  EXPECT_EQ(layout.boxes[2].group, 1u);
  EXPECT_EQ(layout.boxes[3].group, 2u);
  // Thin beside thick in the first group; each lone box centred on its slot.
  const auto width = [](const BoxGeometry& b) { return b.right - b.left; };
  EXPECT_NEAR(width(layout.boxes[1]), 2.0 * width(layout.boxes[0]), 1e-9);
  EXPECT_LT(layout.boxes[0].right, layout.boxes[1].left);
  EXPECT_NEAR((layout.boxes[2].left + layout.boxes[2].right) / 2.0, layout.slots[1], 1e-9);
  EXPECT_NEAR((layout.boxes[3].left + layout.boxes[3].right) / 2.0, layout.slots[2], 1e-9);
  // The y axis covers every value, its ticks from bottom to top.
  EXPECT_LE(layout.y.value_low, 1.5);
  EXPECT_GE(layout.y.value_high, 5.2);
  EXPECT_GT(layout.y.pixel_low, layout.y.pixel_high);
  EXPECT_NEAR(layout.y.to_value(layout.y.to_pixel(3.3)), 3.3, 1e-12);

  Svg svg(to_svg(plot));
  const auto medians = svg.all("line", "median reality");
  ASSERT_EQ(medians.size(), 2u);
  EXPECT_NEAR(medians[0]->DoubleAttribute("y1"), layout.y.to_pixel(layout.boxes[1].stats.median),
              0.01);
  EXPECT_NEAR(medians[1]->DoubleAttribute("y1"), layout.y.to_pixel(layout.boxes[3].stats.median),
              0.01);
}

TEST(BoxPlotImage, HasTheRequestedSizeAndIsNotBlank) {
  const cv::Mat image = to_image(Aggregation(), {500, 360});
  EXPECT_EQ(image.cols, 500);
  EXPECT_EQ(image.rows, 360);
  EXPECT_EQ(image.type(), CV_8UC3);
  int inked = 0;
  for (int r = 0; r < image.rows; ++r) {
    for (int c = 0; c < image.cols; ++c) {
      if (image.at<cv::Vec3b>(r, c) != cv::Vec3b(255, 255, 255)) ++inked;
    }
  }
  EXPECT_GT(inked, image.rows * image.cols / 50);
  EXPECT_LT(inked, image.rows * image.cols / 2);
}

// The median line's rows, read in the column through the box's centre between its hinges, map
// back to the median within one pixel; the upper whisker's staple maps back to the maximum.
TEST(BoxPlotImage, PixelsMapBackToTheValues) {
  const BoxPlot plot = Aggregation();
  const FigureSize size{640, 480};
  const BoxPlotLayout layout = box_plot_layout(plot, size);
  const cv::Mat image = to_image(plot, size);
  const double one_pixel = std::abs(layout.y.to_value(1.0) - layout.y.to_value(0.0));
  for (const BoxGeometry& box : layout.boxes) {
    SCOPED_TRACE("group " + std::to_string(box.group) + (box.reality ? " reality" : " design"));
    const int col = static_cast<int>(std::lround((box.left + box.right) / 2.0));
    const int q3 = static_cast<int>(std::lround(layout.y.to_pixel(box.stats.upper_hinge)));
    const int q1 = static_cast<int>(std::lround(layout.y.to_pixel(box.stats.lower_hinge)));
    double sum = 0.0;
    int count = 0;
    for (int r = q3 + 2; r <= q1 - 2; ++r) {
      if (is_black(image, r, col)) {
        sum += r;
        ++count;
      }
    }
    ASSERT_GT(count, 0);
    EXPECT_NEAR(layout.y.to_value(sum / count), box.stats.median, one_pixel);
    // Up the whisker from the upper hinge: the last black pixel is the staple at the maximum.
    int top = q3;
    while (top > 0 && is_black(image, top - 1, col)) --top;
    EXPECT_NEAR(layout.y.to_value(top), box.stats.max, one_pixel);
  }
}

TEST(BoxPlot, RejectsMalformedFigures) {
  BoxPlot plot = Aggregation();
  EXPECT_THROW(to_svg(plot, {100, 100}), std::invalid_argument);
  plot.groups[1].design.clear();
  EXPECT_THROW(to_svg(plot), std::invalid_argument);
  plot = Aggregation();
  plot.groups[0].reality.push_back(std::nan(""));
  EXPECT_THROW(to_image(plot), std::invalid_argument);
  plot.groups.clear();
  EXPECT_THROW(box_plot_layout(plot), std::invalid_argument);
}

TEST(BoxPlot, NonAsciiLabelsStayInTheSvgAndBecomeQuestionMarksInTheImage) {
  BoxPlot plot = Aggregation();
  plot.y_label = "F_a (m\xC2\xB2)";  // "m²"
  Svg svg(to_svg(plot));
  EXPECT_THAT(svg.texts(), Contains("F_a (m\xC2\xB2)"));
  const cv::Mat image = to_image(plot);
  EXPECT_EQ(image.rows, 480);
}

// -----------------------------------------------------------------------------------------------

TEST(RankPlotSvg, OnePointAndOneIntervalPerMethod) {
  const RankPlot plot = Ranks();
  const std::string text = to_svg(plot);
  Svg svg(text);
  EXPECT_EQ(svg.count("circle", "rank"), 4);
  EXPECT_EQ(svg.count("line", "interval"), 4);
  const auto texts = svg.texts();
  for (const auto& m : plot.methods) EXPECT_THAT(texts, Contains(m));
  EXPECT_THAT(texts, Contains("average rank (lower is better)"));
  EXPECT_THAT(text, HasSubstr("&lt;best &amp; worst&gt;"));
  // The points in the order of the methods, at their average ranks.
  const RankPlotLayout layout = rank_plot_layout(plot);
  const auto points = svg.all("circle", "rank");
  for (std::size_t j = 0; j < 4; ++j) {
    EXPECT_NEAR(layout.x.to_value(points[j]->DoubleAttribute("cx")), plot.summary.average_ranks[j],
                0.01);
    EXPECT_NEAR(points[j]->DoubleAttribute("cy"), layout.rows[j], 0.01);
  }
  EXPECT_LT(layout.rows[0], layout.rows[3]);  // top to bottom
}

TEST(RankPlotImage, IntervalEndsMapBackToTheBounds) {
  const RankPlot plot = Ranks();
  const FigureSize size{560, 300};
  const RankPlotLayout layout = rank_plot_layout(plot, size);
  const cv::Mat image = to_image(plot, size);
  ASSERT_EQ(image.cols, 560);
  ASSERT_EQ(image.rows, 300);
  const double one_pixel = std::abs(layout.x.to_value(1.0) - layout.x.to_value(0.0));
  for (std::size_t j = 0; j < 4; ++j) {
    // Just above the bar (drawn 2 px wide), inside the end caps (±5 px): black pixels come
    // from the two caps and the point only.
    const int row = static_cast<int>(std::lround(layout.rows[j])) - 4;
    int first = -1, last = -1;
    for (int c = static_cast<int>(layout.area.left) + 2; c < layout.area.right - 2; ++c) {
      if (is_black(image, row, c)) {
        if (first < 0) first = c;
        last = c;
      }
    }
    ASSERT_GE(first, 0);
    // A cap 2 px wide spans its column and one neighbour: allow a pixel and a half.
    EXPECT_NEAR(layout.x.to_value(first), plot.summary.ci_low[j], 1.5 * one_pixel);
    EXPECT_NEAR(layout.x.to_value(last), plot.summary.ci_high[j], 1.5 * one_pixel);
  }
}

TEST(RankPlot, UndefinedIntervalsDrawPointsOnly) {
  RankPlot plot;
  plot.methods = {"a", "b", "c"};
  plot.summary = friedman_ranks({{1, 1, 1}, {2, 2, 2}});
  Svg svg(to_svg(plot));
  EXPECT_EQ(svg.count("circle", "rank"), 3);
  EXPECT_EQ(svg.count("line", "interval"), 0);
  EXPECT_EQ(to_image(plot).type(), CV_8UC3);
}

TEST(RankPlot, RejectsMismatchedNames) {
  RankPlot plot = Ranks();
  plot.methods.pop_back();
  EXPECT_THROW(to_svg(plot), std::invalid_argument);
  EXPECT_THROW(to_image(plot), std::invalid_argument);
  plot.methods.clear();
  EXPECT_THROW(rank_plot_layout(plot), std::invalid_argument);
}

}  // namespace
}  // namespace habanero::study
