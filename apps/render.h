#pragma once
// Top-down pictures of a run: the floor (grey patches and magenta trails), the walls with their
// LED colours, the robots with their heading, UV state and current FSM state; a legend panel on
// the right says what the symbols mean, the time and the scale.
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "sim/simulation.h"

namespace habanero::app {

class TopDownRenderer {
 public:
  /// Pixels per metre of the picture (the arena's floor extent fits in the image, the legend
  /// panel is added on its right). `caption`: a line at the top of the legend (the mission).
  TopDownRenderer(const world::ArenaModel& arena, double pixels_per_metre = 400.0,
                  std::string caption = "");
  /// Draws the current state of `sim`; `states` are the controllers' states (may be empty).
  void draw(const automode::SwarmSimulation& sim, const std::vector<int>& states, cv::Mat& out);
  cv::Size size() const { return {width_, height_}; }

 private:
  cv::Point to_pixel(double x, double y) const;
  void draw_legend(const automode::SwarmSimulation& sim, bool any_state, cv::Mat& out) const;
  double scale_;
  double x0_, y1_;
  int arena_width_, arena_height_;  // the arena part; the legend panel follows
  int width_, height_;
  std::string caption_;
  int floor_step_;  // floor sampled every floor_step_ pixels
};

}  // namespace habanero::app
