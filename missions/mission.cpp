#include "missions/mission.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "core/error.h"
#include "core/random.h"
#include "missions/objective.h"

namespace habanero::automode {

const char* to_string(Sense s) { return s == Sense::kMinimise ? "minimise" : "maximise"; }

namespace {

std::vector<std::string> words(const std::string& s) {
  std::istringstream in(s);
  std::vector<std::string> out;
  for (std::string w; in >> w;) out.push_back(w);
  return out;
}

Region read_region(const core::ModelNode& n) {
  constexpr double inf = std::numeric_limits<double>::infinity();
  Region r;
  r.x_min = n.number("x_min", -inf, core::Range::any());
  r.x_max = n.number("x_max", inf, core::Range::any());
  r.y_min = n.number("y_min", -inf, core::Range::any());
  r.y_max = n.number("y_max", inf, core::Range::any());
  r.weight = n.number("weight", 1.0, core::Range::any());
  if (r.x_max < r.x_min) n.attribute_error("x_max", "must be >= x_min");
  if (r.y_max < r.y_min) n.attribute_error("y_max", "must be >= y_min");
  return r;
}

}  // namespace

MissionModel load_mission_model(const core::ModelDocument& document) {
  using core::Range;
  core::ModelReader reader(document);
  auto root = reader.root("mission");
  MissionModel m;
  m.scenario = world::read_scenario(root, document.file());

  if (auto lights = root.optional_child("lights")) {
    for (const auto& g : lights->children("group")) {
      LightGroup lg;
      lg.blocks = words(g.text("blocks"));
      if (g.valid() && lg.blocks.empty()) g.attribute_error("blocks", "must name at least one block");
      lg.colour = world::read_led_colour(g, "colour");
      if (g.has("off_min") || g.has("off_max")) {
        lg.switches_off = true;
        lg.off_min = g.number("off_min", Range::non_negative());
        lg.off_max = g.number("off_max", Range::non_negative());
        if (lg.off_max < lg.off_min) g.attribute_error("off_max", "must be >= off_min");
      }
      m.lights.push_back(std::move(lg));
    }
    if (auto r = lights->optional_child("random")) {
      RandomLight rl;
      rl.candidates = words(r->text("candidates", ""));
      rl.colour = world::read_led_colour(*r, "colour");
      rl.at_min = r->number("at_min", Range::non_negative());
      rl.at_max = r->number("at_max", Range::non_negative());
      if (rl.at_max < rl.at_min) r->attribute_error("at_max", "must be >= at_min");
      m.random_light = rl;
    }
  }

  if (auto o = root.optional_child("objective")) {
    // The kinds of the objective registry (missions/objective.h).
    const std::string kind = o->choice("kind", objective_kinds());
    auto& obj = m.objective;
    for (const auto& r : o->children("region")) obj.regions.push_back(read_region(r));
    if (const ObjectiveType* type = find_objective(kind)) {
      obj.kind = kind;
      obj.sense = type->sense;
      if (type->read) type->read(*o, m, obj);
    }
  }
  reader.finish();
  return m;
}

MissionEvents draw_events(const MissionModel& mission, const world::ArenaModel& arena,
                          std::uint64_t seed) {
  core::RandomStream random(seed, "mission/events");
  MissionEvents e;
  for (const auto& g : mission.lights) {
    const double u = random.uniform();  // drawn for every group so groups do not shift others
    e.lights_off.push_back(g.switches_off ? g.off_min + (g.off_max - g.off_min) * u
                                          : std::numeric_limits<double>::infinity());
  }
  if (mission.random_light) {
    const auto& r = *mission.random_light;
    std::vector<int> candidates;
    for (std::size_t i = 0; i < arena.boxes.size(); ++i) {
      const auto& b = arena.boxes[i];
      const bool named = r.candidates.empty() ||
                         std::find(r.candidates.begin(), r.candidates.end(), b.name) !=
                             r.candidates.end();
      if (named && b.has_leds) candidates.push_back(static_cast<int>(i));
    }
    if (candidates.empty()) throw core::ModelError("mission: no lit block to choose from");
    e.stop_block = candidates[random.below(candidates.size())];
    e.event_time = r.at_min + (r.at_max - r.at_min) * random.uniform();
  }
  return e;
}

world::ArenaModel lit_arena(const MissionModel& mission, const MissionEvents& events,
                            world::ArenaModel arena) {
  auto find = [&](const std::string& name) -> world::BoxSpec& {
    for (auto& b : arena.boxes) {
      if (b.name == name) return b;
    }
    throw core::ModelError("mission '" + mission.scenario.name + "': no block named '" + name +
                           "' in arena '" + arena.name + "'");
  };
  for (std::size_t g = 0; g < mission.lights.size(); ++g) {
    const auto& group = mission.lights[g];
    for (const auto& name : group.blocks) {
      auto& b = find(name);
      b.has_leds = true;
      b.initial_colour = group.colour;
      b.schedule.clear();
      if (std::isfinite(events.lights_off[g])) {
        b.schedule.push_back({events.lights_off[g], world::LedColour::kOff});
      }
    }
  }
  if (events.stop_block >= 0) {
    auto& b = arena.boxes[static_cast<std::size_t>(events.stop_block)];
    b.schedule.push_back({events.event_time, mission.random_light->colour});
  }
  return arena;
}

}  // namespace habanero::automode
