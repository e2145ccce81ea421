#include "world/arena.h"

#include <algorithm>

namespace habanero::world {

const char* to_string(LedColour c) {
  switch (c) {
    case LedColour::kOff: return "off";
    case LedColour::kRed: return "red";
    case LedColour::kGreen: return "green";
    case LedColour::kBlue: return "blue";
    case LedColour::kCyan: return "cyan";
    case LedColour::kMagenta: return "magenta";
    case LedColour::kYellow: return "yellow";
    case LedColour::kWhite: return "white";
  }
  return "off";
}

LedColour BoxSpec::colour_at(double t) const {
  LedColour c = initial_colour;
  for (const auto& s : schedule) {
    if (s.time <= t) c = s.colour;
  }
  return c;
}

bool FloorPatch::contains(const Eigen::Vector2d& p) const {
  if (shape == Shape::kDisc) return (p - centre).squaredNorm() <= radius * radius;
  // Even-odd ray crossing test.
  bool inside = false;
  const std::size_t n = vertices.size();
  for (std::size_t i = 0, j = n - 1; i < n; j = i++) {
    const auto& a = vertices[i];
    const auto& b = vertices[j];
    if ((a.y() > p.y()) != (b.y() > p.y()) &&
        p.x() < (b.x() - a.x()) * (p.y() - a.y()) / (b.y() - a.y()) + a.x()) {
      inside = !inside;
    }
  }
  return inside;
}

double ArenaModel::reflectance_at(const Eigen::Vector2d& p) const {
  if (p.x() < floor_x_min || p.x() > floor_x_max || p.y() < floor_y_min || p.y() > floor_y_max) {
    return 0.0;
  }
  for (auto it = patches.rbegin(); it != patches.rend(); ++it) {
    if (it->contains(p)) return it->reflectance;
  }
  return floor_reflectance;
}

double reflectance_of(const std::string& name, bool* ok) {
  // RM 4.1 ground sensor levels: black 0, grey 0.5, white 1 (grey level / 255 of the floor).
  *ok = true;
  if (name == "white") return 1.0;
  if (name == "grey" || name == "gray") return 0.5;
  if (name == "black") return 0.0;
  *ok = false;
  return 1.0;
}

LedColour read_led_colour(const core::ModelNode& node, const char* attribute,
                          std::optional<std::string> fallback) {
  const std::string s = node.choice(
      attribute, {"off", "red", "green", "blue", "cyan", "magenta", "yellow", "white"}, fallback);
  for (LedColour c : {LedColour::kOff, LedColour::kRed, LedColour::kGreen, LedColour::kBlue,
                      LedColour::kCyan, LedColour::kMagenta, LedColour::kYellow,
                      LedColour::kWhite}) {
    if (s == to_string(c)) return c;
  }
  return LedColour::kOff;
}

namespace {

double patch_reflectance(const core::ModelNode& node) {
  if (node.has("reflectance")) {
    if (node.has("colour")) node.error("<patch> takes either 'colour' or 'reflectance', not both");
    return node.number("reflectance", core::Range::between(0, 1));
  }
  const std::string c = node.text("colour");
  bool ok = false;
  const double r = reflectance_of(c, &ok);
  if (!ok && node.has("colour")) node.attribute_error("colour", "must be white, grey or black");
  return r;
}

}  // namespace

// Physical ranges (docs/models.md): a lab arena fits in a room, so positions lie within 100 m
// of the origin and lengths below 100 m (usually within 10 m and 20 m: the shipped open floor
// is 20 x 20 m); times of LED switches within the longest run (10^6 s).
const core::Range kCoordinate = core::Range::between(-100, 100).usual(-10, 10);
const core::Range kLength = core::Range{0.0, 100.0, true, false}.usual(1e-3, 20);
const core::Range kHeight = core::Range::between(0, 100).usual(0, 2);

ArenaModel load_arena_model(const core::ModelDocument& document) {
  using core::Range;
  core::ModelReader reader(document);
  auto root = reader.root("arena");
  ArenaModel a;
  a.name = root.text("name");

  auto floor = root.child("floor");
  a.floor_x_min = floor.number("x_min", kCoordinate);
  a.floor_x_max = floor.number("x_max", kCoordinate);
  a.floor_y_min = floor.number("y_min", kCoordinate);
  a.floor_y_max = floor.number("y_max", kCoordinate);
  if (floor.valid() && a.floor_x_max <= a.floor_x_min) floor.attribute_error("x_max", "must be > x_min");
  if (floor.valid() && a.floor_y_max <= a.floor_y_min) floor.attribute_error("y_max", "must be > y_min");
  a.floor_reflectance = patch_reflectance(floor);
  if (const auto grid = root.optional_child("pheromone_grid")) {
    PheromoneGridSpec g;
    g.x = grid->number("x", kCoordinate);
    g.y = grid->number("y", kCoordinate);
    g.columns = grid->integer("columns", 1, 100000);
    g.rows = grid->integer("rows", 1, 100000);
    a.pheromone_grid = g;
  }

  for (const auto& p : root.children("patch")) {
    FloorPatch patch;
    patch.reflectance = patch_reflectance(p);
    const std::string shape = p.choice("shape", {"disc", "polygon"});
    if (shape == "disc") {
      patch.shape = FloorPatch::Shape::kDisc;
      patch.centre = {p.number("x", kCoordinate), p.number("y", kCoordinate)};
      patch.radius = p.number("radius", kLength);
    } else {
      patch.shape = FloorPatch::Shape::kPolygon;
      for (const auto& v : p.children("vertex")) patch.vertices.emplace_back(v.number("x", kCoordinate), v.number("y", kCoordinate));
      if (patch.vertices.size() < 3) p.error("<patch shape=\"polygon\"> needs at least 3 <vertex>");
    }
    a.patches.push_back(std::move(patch));
  }

  for (const auto& b : root.children("box")) {
    BoxSpec box;
    box.name = b.text("name", "box" + std::to_string(a.boxes.size()));
    box.x = b.number("x", kCoordinate);
    box.y = b.number("y", kCoordinate);
    // Radians; more than a few turns is a unit mistake (degrees).
    box.yaw = b.number("yaw", 0.0, Range::between(-100, 100).usual(-7, 7));
    box.size_x = b.number("size_x", kLength);
    box.size_y = b.number("size_y", kLength);
    box.size_z = b.number("size_z", kLength);
    // Boxes stand on the floor unless lifted.
    box.z = b.number("z", box.size_z / 2, Range::between(-100, 100).usual(-0.1, 2));
    if (auto leds = b.optional_child("leds")) {
      box.has_leds = true;
      box.initial_colour = read_led_colour(*leds, "colour", "off");
      box.led_height = leds->number("height", kHeight);
      double last = -1.0;
      for (const auto& s : leds->children("switch")) {
        ColourSwitch cs;
        cs.time = s.number("t", Range::between(0, 1e6));
        cs.colour = read_led_colour(s, "colour", "off");
        if (cs.time < last) s.attribute_error("t", "switch times must not decrease");
        last = cs.time;
        box.schedule.push_back(cs);
      }
    }
    a.boxes.push_back(std::move(box));
  }

  for (const auto& c : root.children("cylinder")) {
    a.cylinders.push_back({c.number("x", kCoordinate), c.number("y", kCoordinate),
                           c.number("radius", kLength), c.number("height", kLength)});
  }
  reader.finish();
  return a;
}

}  // namespace habanero::world
