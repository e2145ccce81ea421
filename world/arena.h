#pragma once
// The arena: walls and blocks (boxes), coloured LED blocks with scheduled colour changes,
// cylinder obstacles and floor patches. Loaded from models/arenas/*.xml.
#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "core/model.h"

namespace habanero::world {

/// Colours an LED block can show and the camera can tell apart (RM 4.1: R, G, B, C, Y, M).
enum class LedColour { kOff, kRed, kGreen, kBlue, kCyan, kMagenta, kYellow, kWhite };
const char* to_string(LedColour c);

struct ColourSwitch {
  /// Time of the change, seconds from the start of the run.
  double time = 0.0;
  LedColour colour = LedColour::kOff;
};

/// A box: wall block, lit block or obstacle. Pose of its centre, metres and radians.
struct BoxSpec {
  std::string name;
  double x = 0.0, y = 0.0, z = 0.0, yaw = 0.0;
  double size_x = 0.0, size_y = 0.0, size_z = 0.0;
  /// LEDs of a lit block: colour at t = 0, then the schedule (sorted by time).
  bool has_leds = false;
  LedColour initial_colour = LedColour::kOff;
  /// Height of the LEDs above the floor, metres.
  double led_height = 0.0;
  std::vector<ColourSwitch> schedule;

  LedColour colour_at(double t) const;
};

struct CylinderSpec {
  double x = 0.0, y = 0.0, radius = 0.0, height = 0.0;
};

/// A region of the floor with its own reflectance (0 black .. 1 white), drawn in file order
/// over the base floor: a polygon (counter-clockwise or clockwise vertices) or a disc.
struct FloorPatch {
  enum class Shape { kPolygon, kDisc } shape = Shape::kDisc;
  std::vector<Eigen::Vector2d> vertices;
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  double radius = 0.0;
  double reflectance = 1.0;
  bool contains(const Eigen::Vector2d& p) const;
};

/// The original's virtual floor LEDs (the Phormica floor of its scenario files): `columns` x
/// `rows` cells at the abstract profile's pitch, the first centred at (x, y). The abstract
/// profile's pheromone grid; without it the grid covers the floor's extent.
struct PheromoneGridSpec {
  double x = 0.0, y = 0.0;
  int columns = 0, rows = 0;
};

struct ArenaModel {
  std::string name;
  /// Floor extent (the floor plane is infinite for contacts; this bounds colour and the
  /// photochromic field), metres.
  double floor_x_min = 0.0, floor_x_max = 0.0, floor_y_min = 0.0, floor_y_max = 0.0;
  /// Reflectance of the bare floor (1 = white).
  double floor_reflectance = 1.0;
  std::vector<FloorPatch> patches;
  std::vector<BoxSpec> boxes;
  std::vector<CylinderSpec> cylinders;
  std::optional<PheromoneGridSpec> pheromone_grid;

  /// Reflectance of the floor at p: the last patch containing p, else the bare floor; 0 off the
  /// floor's extent (nothing to reflect the ground sensors' light).
  double reflectance_at(const Eigen::Vector2d& p) const;
};

/// Reads an LED colour attribute (off, red, green, blue, cyan, magenta, yellow, white); a
/// missing attribute is reported unless `fallback` is given.
LedColour read_led_colour(const core::ModelNode& node, const char* attribute,
                          std::optional<std::string> fallback = std::nullopt);

/// Named reflectances of the floor colours RM 4.1 distinguishes.
double reflectance_of(const std::string& colour_name, bool* ok);

ArenaModel load_arena_model(const core::ModelDocument& document);

}  // namespace habanero::world
