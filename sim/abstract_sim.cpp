#include "sim/abstract_sim.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>
#include <utility>

#include "core/error.h"

namespace habanero::automode {

namespace {

constexpr double kPi = std::numbers::pi;
/// Sweeps stop once no contact needed a correction larger than this, m: rounding level, not a
/// model constant.
constexpr double kConverged = 1e-12;

std::string stream_name(int index, const char* what) {
  return "robot/" + std::to_string(index) + "/" + what;
}

/// Wraps an angle into (-pi, pi].
double wrap(double a) {
  a = std::remainder(a, 2 * kPi);
  return a <= -kPi ? a + 2 * kPi : a;
}

/// RM 4.1 reports the six colours the camera classifies; an unlit or white LED is no blob.
std::optional<BlobColour> blob_colour(world::LedColour c) {
  switch (c) {
    case world::LedColour::kRed:
      return BlobColour::kRed;
    case world::LedColour::kGreen:
      return BlobColour::kGreen;
    case world::LedColour::kBlue:
      return BlobColour::kBlue;
    case world::LedColour::kCyan:
      return BlobColour::kCyan;
    case world::LedColour::kYellow:
      return BlobColour::kYellow;
    case world::LedColour::kMagenta:
      return BlobColour::kMagenta;
    case world::LedColour::kOff:
    case world::LedColour::kWhite:
      return std::nullopt;
  }
  return std::nullopt;
}

/// Clips the parameter interval [t0, t1] of p + t d to the slab |x| <= h of one axis; false if
/// the interval becomes empty.
bool clip_slab(double p, double d, double h, double& t0, double& t1) {
  if (d == 0.0) return std::abs(p) <= h;
  double a = (-h - p) / d, b = (h - p) / d;
  if (a > b) std::swap(a, b);
  t0 = std::max(t0, a);
  t1 = std::min(t1, b);
  return t0 <= t1;
}

/// First parameter t in [0, t_max] at which p + t d enters the circle (c, radius), t = 0 when p
/// is inside; nullopt when it misses. |d| need not be 1: t is in units of d.
std::optional<double> ray_circle(const Eigen::Vector2d& p, const Eigen::Vector2d& d, double t_max,
                                 const Eigen::Vector2d& c, double radius) {
  const Eigen::Vector2d m = p - c;
  const double cc = m.squaredNorm() - radius * radius;
  if (cc <= 0.0) return 0.0;
  const double a = d.squaredNorm();
  const double b = m.dot(d);
  if (b >= 0.0 || a == 0.0) return std::nullopt;  // outside and moving away
  const double disc = b * b - a * cc;
  if (disc < 0.0) return std::nullopt;
  const double t = (-b - std::sqrt(disc)) / a;
  if (t > t_max) return std::nullopt;
  return t;
}

/// Indices i in [0, n) of the grid cells whose centres origin + (i + 1/2) pitch lie within
/// [c - half, c + half]; empty (first > second) when none.

}  // namespace

// ---------------------------------------------------------------------------------------------
// Profile

AbstractProfile load_abstract_profile(const core::ModelDocument& document) {
  using core::Range;
  core::ModelReader reader(document);
  auto root = reader.root("profile");
  root.choice("kind", {"abstract"});
  AbstractProfile p;

  auto body = root.child("robot");
  p.body_radius = body.number("radius", Range::positive());
  p.wheel_separation = body.number("wheel_separation", Range::positive());
  if (const auto dynamics = root.optional_child("dynamics")) {
    const double linear = dynamics->number("linear_acceleration", Range::positive());
    const double angular = dynamics->number("angular_acceleration", Range::positive());
    if (dynamics->flag("enabled", true)) {
      p.linear_acceleration = linear;
      p.angular_acceleration = angular;
    }
  }
  p.body_height = body.number("height", p.body_height, Range::positive());

  p.proximity_ring_radius = p.body_radius;
  if (const auto prox = root.optional_child("proximity")) {
    p.proximity_ring_radius = prox->number("ring_radius", p.body_radius, Range::positive());
    if (prox->has("ring_start")) {
      p.proximity_ring_start = prox->number("ring_start", Range::between(-7.0, 7.0));
    }
  }

  p.control_step = root.child("step").number("control", Range::positive());

  auto collisions = root.child("collisions");
  p.collision_iterations = collisions.integer("iterations", 1, 1000);
  p.contact_margin = collisions.number("margin", Range::non_negative());
  p.overlap_tolerance = collisions.number("tolerance", Range::positive());
  p.blocked_pushing = collisions.choice("pushing", {"shared", "blocked"}, "shared") == "blocked";
  p.wall_friction = collisions.number("wall_friction", 0.0, Range::between(0, 2));

  if (const auto start = root.optional_child("start")) {
    // The original's draw is read (and checked) whichever stream is chosen, so that
    // `--set profile.start.stream=habanero` switches it off without refusing its attributes.
    const bool argos = start->choice("stream", {"habanero", "argos"}, "habanero") == "argos";
    world::ArgosStartSetup a;
    a.robot_radius = p.body_radius;
    a.distribute_half = start->number("distribute_half", 1.0, Range::positive());
    a.distribute_max_trials = start->integer("distribute_max_trials", 100, 1, 1000000);
    a.generators_before = start->integer("generators_before", 0, 0, 1000000);
    a.generators_per_trial = start->integer("generators_per_trial", 0, 0, 1000000);
    a.generators_after = start->integer("generators_after", 0, 0, 1000000);
    if (argos) p.argos_start = a;
  }

  auto pheromone = root.child("pheromone");
  p.pheromone_pitch = pheromone.number("pitch", Range::positive());
  p.pheromone_timer = pheromone.integer("timer", 1, 1000000);
  p.pheromone_stamp_from_step = pheromone.integer("stamp_from_step", 1, 1, 1000000);
  p.thin_stamp_radius = pheromone.number("thin_radius", Range::non_negative());
  p.thick_stamp_radius = pheromone.number("thick_radius", Range::non_negative());
  if (pheromone.valid() && p.thin_stamp_radius > p.thick_stamp_radius) {
    pheromone.attribute_error("thin_radius", "must not exceed thick_radius (" +
                                                 std::to_string(p.thick_stamp_radius) + " m)");
  }

  auto camera = root.child("camera");
  p.camera_range = camera.number("range", Range::positive());
  p.camera_height = camera.number("height", p.camera_height, Range::positive());
  p.height_occlusion = camera.choice("occlusion", {"plane", "heights"}, "plane") == "heights";

  auto leds = root.child("leds");
  p.led_positions.clear();
  if (leds.valid()) {
    for (const auto& led : leds.children("led")) {
      p.led_positions.push_back(led.number("along", Range::between(-0.5, 0.5)));
    }
    if (p.led_positions.empty()) leds.error("<leds> needs at least one <led along=...>");
  }
  p.modules = read_module_options(root);
  reader.finish();
  return p;
}

// ---------------------------------------------------------------------------------------------
// Simulation

AbstractSimulation::Robot::Robot(std::uint64_t seed, int index, int ground_window)
    : wheel_random(seed, stream_name(index, "wheels")),
      proximity_random(seed, stream_name(index, "proximity")),
      ground_random(seed, stream_name(index, "ground")),
      // RM 4.1 pads the ground history with white, so a robot starting on black reads white,
      // then grey, before black.
      ground_filter(ground_window) {}

AbstractSimulation::AbstractSimulation(const AbstractProfile& profile,
                                       const epuck::EpuckModel& robot,
                                       const world::ArenaModel& arena,
                                       const world::StartRegion& start, int robots,
                                       std::uint64_t seed, bool noise,
                                       std::optional<std::vector<world::Pose2>> poses,
                                       const std::vector<epuck::EpuckModel>* robot_models)
    : profile_(profile), arena_(arena), noise_(noise) {
  if (robots < 1) throw core::UsageError("abstract simulation needs at least one robot");
  if (robot_models) {
    if (static_cast<int>(robot_models->size()) < robots) {
      throw core::UsageError("per-robot models for " + std::to_string(robot_models->size()) +
                             " robots, the run has " + std::to_string(robots));
    }
    models_.assign(robot_models->begin(), robot_models->begin() + robots);
  } else {
    models_ = {robot};
  }
  for (const auto& m : models_) {
    if (m.ground_window < 1) throw core::UsageError("e-puck ground filter window must be >= 1");
  }
  if (profile_.led_positions.empty()) throw core::UsageError("abstract profile has no LED layout");
  std::vector<world::Pose2> start_poses;
  if (poses) {
    if (static_cast<int>(poses->size()) != robots) {
      throw core::UsageError("start poses given for " + std::to_string(poses->size()) +
                             " robots, expected " + std::to_string(robots));
    }
    start_poses = std::move(*poses);
  } else {
    core::RandomStream placement(seed, "start/poses");
    start_poses = world::place_robots(start, robots, placement);
  }

  robots_.reserve(start_poses.size());
  for (std::size_t i = 0; i < start_poses.size(); ++i) {
    const std::size_t m = models_.size() == 1 ? 0 : i;
    robots_.emplace_back(seed, static_cast<int>(i), models_[m].ground_window);
    Robot& r = robots_.back();
    r.model = m;
    r.position = {start_poses[i].x, start_poses[i].y};
    r.yaw = wrap(start_poses[i].yaw);
  }

  // Boxes in the form the 2D geometry uses, and the LEDs of every block that has them.
  const Eigen::Vector2d floor_centre(0.5 * (arena_.floor_x_min + arena_.floor_x_max),
                                     0.5 * (arena_.floor_y_min + arena_.floor_y_max));
  for (std::size_t b = 0; b < arena_.boxes.size(); ++b) {
    const auto& spec = arena_.boxes[b];
    Box box;
    box.centre = {spec.x, spec.y};
    box.axis_x = {std::cos(spec.yaw), std::sin(spec.yaw)};
    box.axis_y = {-box.axis_x.y(), box.axis_x.x()};
    box.half_x = 0.5 * spec.size_x;
    box.half_y = 0.5 * spec.size_y;
    box.bound = std::hypot(box.half_x, box.half_y);
    boxes_.push_back(box);
    if (!spec.has_leds) continue;
    // The original's blocks carry their LEDs on the face that looks into the arena; the floor's
    // centre stands for "inward", which holds for the octagon's convex ring of walls.
    const bool long_y = box.half_y >= box.half_x;
    const Eigen::Vector2d along = long_y ? box.axis_y : box.axis_x;
    const Eigen::Vector2d normal = long_y ? box.axis_x : box.axis_y;
    const double half_long = long_y ? box.half_y : box.half_x;
    const double half_short = long_y ? box.half_x : box.half_y;
    const double side = normal.dot(floor_centre - box.centre) >= 0.0 ? 1.0 : -1.0;
    for (double a : profile_.led_positions) {
      leds_.push_back({box.centre + along * (2 * half_long * a) + normal * (side * half_short),
                       static_cast<int>(b)});
    }
  }
  led_colour_.assign(leds_.size(), BlobColour::kRed);
  led_lit_.assign(leds_.size(), 0);

  grid_ = PheromoneGrid::of(arena_, profile_.pheromone_pitch);

  // Capacity for the worst case (every cell of the camera disc magenta, every LED seen), so
  // that the step never allocates.
  const double cells_across = 2 * profile_.camera_range / profile_.pheromone_pitch + 2;
  const auto max_blobs = static_cast<std::size_t>(cells_across * cells_across) + leds_.size();
  for (auto& r : robots_) r.blobs.reserve(max_blobs);
  blobs_stale_.assign(robots_.size(), 1);
  magenta_stale_.assign(robots_.size(), 1);
  near_robots_.reserve(robots_.size());
  contact_pairs_.reserve(robots_.size() * (robots_.size() - 1) / 2);
  contact_statics_.reserve(robots_.size() * (boxes_.size() + arena_.cylinders.size()));
  near_boxes_.reserve(boxes_.size());
  near_cylinders_.reserve(arena_.cylinders.size());

  update_leds();
  for (int i = 0; i < this->robots(); ++i) sense(i);
}

void AbstractSimulation::check_index(int i) const {
  if (i < 0 || i >= robots()) {
    throw core::UsageError("robot index " + std::to_string(i) + " out of range [0, " +
                           std::to_string(robots()) + ")");
  }
}

AbstractSimulation::Robot& AbstractSimulation::robot_at(int i) {
  check_index(i);
  return robots_[static_cast<std::size_t>(i)];
}

const AbstractSimulation::Robot& AbstractSimulation::robot_at(int i) const {
  check_index(i);
  return robots_[static_cast<std::size_t>(i)];
}

void AbstractSimulation::read(int i, Rm41Input& in, bool blobs) {
  // Blobs are made when a module reads them, and only those it looks at (sense_blobs and the
  // scans draw no random numbers and read only what no write() changes, so a late sense gives
  // what sensing at the step's end gave).
  check_index(i);
  const Robot& r = robot_at(i);
  in.proximity = r.proximity;
  in.proximity_angle = model_of(r).proximity_angles;
  in.ground = r.ground;
  in.blobs.clear();
  in.pending = {};
  in.query_source = {};
  if (blobs) {
    in.pending = {&AbstractSimulation::fetch_blobs, this, i, time()};
    in.query_source = {&AbstractSimulation::fetch_query, this, i, time()};
  }
}

void AbstractSimulation::check_read_time(double read_time) const {
  if (read_time != time()) {
    throw std::logic_error(
        "blobs read after the simulation stepped: they would be of another step");
  }
}

void AbstractSimulation::fetch_blobs(void* self, int robot, double read_time,
                                     std::vector<Rm41Blob>& out) {
  auto& sim = *static_cast<AbstractSimulation*>(self);
  sim.check_read_time(read_time);
  const auto k = static_cast<std::size_t>(robot);
  if (sim.blobs_stale_[k]) {
    sim.sense_blobs(robot);
    sim.blobs_stale_[k] = 0;
  }
  const auto& b = sim.robots_[k].blobs;
  out.assign(b.begin(), b.end());
}

void AbstractSimulation::fetch_query(void* self, int robot, double read_time,
                                     const Rm41Input::BlobQuery& query,
                                     std::vector<Rm41Blob>& out) {
  auto& sim = *static_cast<AbstractSimulation*>(self);
  sim.check_read_time(read_time);
  const auto k = static_cast<std::size_t>(robot);
  out.clear();
  if (query.colour != BlobColour::kMagenta) {
    sim.scan_leds(robot, &query.colour, out);
    return;
  }
  if (!sim.magenta_stale_[k]) {
    const auto& m = sim.robots_[k].magenta;
    out.assign(m.begin(), m.end());
    return;
  }
  // A behaviour that follows or flees the trail all around reads every magenta blob: they are
  // kept for the step's other modules. Other queries make only what they need.
  if (!query.front_only && !query.first) {
    auto& m = sim.robots_[k].magenta;
    m.clear();
    sim.scan_magenta(robot, nullptr, m);
    sim.magenta_stale_[k] = 0;
    out.assign(m.begin(), m.end());
    return;
  }
  sim.scan_magenta(robot, &query, out);
}

void AbstractSimulation::write(int i, const Rm41Output& out) {
  Robot& r = robot_at(i);
  if (out.uv_leds != 0 && out.uv_leds != 3 && out.uv_leds != 9) {
    throw core::UsageError("robot " + std::to_string(i) + ": uv_leds = " +
                           std::to_string(out.uv_leds) + ": must be 0, 3 or 9 (RM 4.1)");
  }
  const double lim = model_of(r).command_limit;
  auto command = [&](double v) {
    if (std::isfinite(v)) return std::clamp(v, -lim, lim);
    ++warnings_;  // a controller produced a bad number: stop that wheel, keep the run going
    return 0.0;
  };
  r.left = command(out.left);
  r.right = command(out.right);
  r.uv_leds = out.uv_leds;
}

RobotView AbstractSimulation::view(int i) const {
  const Robot& r = robot_at(i);
  RobotView v;
  v.position = r.position;
  v.yaw = r.yaw;
  v.radius = profile_.body_radius;
  v.uv_leds = r.uv_leds;
  return v;
}

world::Pose2 AbstractSimulation::pose(int i) const {
  const Robot& r = robot_at(i);
  return {r.position.x(), r.position.y(), r.yaw};
}

void AbstractSimulation::step() {
  for (auto& r : robots_) {
    r.start = r.position;
    move(r);
    r.free = r.position;
  }
  resolve_collisions();
  if (profile_.linear_acceleration) {
    // A robot held back by a contact ends the step at the speed it achieved along its heading,
    // not the one it commanded: the original's contacts stop the body, so a robot that turns
    // away from a wall it drove into starts the turn from rest instead of coasting on along it.
    for (auto& r : robots_) {
      if (r.position == r.free) continue;
      const Eigen::Vector2d heading(std::cos(r.yaw), std::sin(r.yaw));
      const double along = (r.position - r.start).dot(heading) / profile_.control_step;
      r.speed = r.speed > 0.0 ? std::clamp(along, 0.0, r.speed) : std::clamp(along, r.speed, 0.0);
    }
  }
  ++steps_;
  stamp_pheromone();
  update_leds();
  for (int i = 0; i < robots(); ++i) sense(i);
}

void AbstractSimulation::update_leds() {
  // LED colours are a property of the arena at this instant: evaluate each block once, not
  // once per robot.
  const double t = time();
  for (std::size_t k = 0; k < leds_.size(); ++k) {
    const auto c = blob_colour(arena_.boxes[static_cast<std::size_t>(leds_[k].box)].colour_at(t));
    led_lit_[k] = c.has_value();
    if (c) led_colour_[k] = *c;
  }
}

namespace {

// `current` moves toward `command` at `rate` (units/s^2) for dt; returns the mean over dt.
double ramp(double& current, double command, double rate, double dt) {
  const double gap = command - current;
  const double t = std::abs(gap) / rate;  // time to reach the command
  double mean = 0.0;
  if (t >= dt) {
    const double end = current + std::copysign(rate * dt, gap);
    mean = 0.5 * (current + end);
    current = end;
  } else {
    mean = (0.5 * (current + command) * t + command * (dt - t)) / dt;
    current = command;
  }
  return mean;
}

}  // namespace

void AbstractSimulation::move(Robot& r) {
  double vl = r.left, vr = r.right;
  if (noise_ && model_of(r).wheel_noise > 0) {
    // RM 4.1: v += v N(0, sigma). Both numbers are drawn every step whatever the command, so
    // the stream does not depend on what the controller does.
    vl += vl * model_of(r).wheel_noise * r.wheel_random.gaussian();
    vr += vr * model_of(r).wheel_noise * r.wheel_random.gaussian();
  }
  // Exact unicycle integration over the step at constant wheel speeds. The arc of turn dtheta
  // and length v dt has the chord v dt sinc(dtheta / 2) along the mean heading; written so, it
  // needs no special case for straight motion and loses no precision on large radii.
  const double dt = profile_.control_step;
  double v = 0.5 * (vl + vr);
  double w = (vr - vl) / profile_.wheel_separation;
  if (profile_.linear_acceleration) {
    // Bounded acceleration: each of speed and turn rate ramps to its command at its rate; the
    // step's arc uses their means over the step.
    v = ramp(r.speed, v, *profile_.linear_acceleration, dt);
    w = ramp(r.turn_rate, w, *profile_.angular_acceleration, dt);
  }
  const double dtheta = w * dt;
  const double h = 0.5 * dtheta;
  const double sinc = std::abs(h) < 1e-4 ? 1.0 - h * h / 6.0 : std::sin(h) / h;
  const double chord = v * dt * sinc;
  r.moved = Eigen::Vector2d(std::cos(r.yaw + h), std::sin(r.yaw + h)) * chord;
  r.position += r.moved;
  r.yaw = wrap(r.yaw + dtheta);
}

void AbstractSimulation::resolve_collisions() {
  const double rad = profile_.body_radius;
  const double margin = profile_.contact_margin;
  const int n = robots();
  const int n_boxes = static_cast<int>(boxes_.size());
  const auto& cylinders = arena_.cylinders;

  // Broad phase, once per step: the contacts the sweeps will visit. Pushes move a robot by
  // less than `margin` within one step except in deep piles; a contact missed that way shows
  // in the final check below as a warning.
  contact_pairs_.clear();
  contact_statics_.clear();
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector2d& p = robots_[static_cast<std::size_t>(i)].position;
    for (int j = i + 1; j < n; ++j) {
      const double s = 2 * rad + margin;
      if ((robots_[static_cast<std::size_t>(j)].position - p).squaredNorm() < s * s) {
        contact_pairs_.emplace_back(i, j);
      }
    }
    for (int b = 0; b < n_boxes; ++b) {
      const Box& box = boxes_[static_cast<std::size_t>(b)];
      const double s = box.bound + rad + margin;
      if ((box.centre - p).squaredNorm() < s * s) contact_statics_.emplace_back(i, b);
    }
    for (std::size_t c = 0; c < cylinders.size(); ++c) {
      const double s = cylinders[c].radius + rad + margin;
      if ((Eigen::Vector2d(cylinders[c].x, cylinders[c].y) - p).squaredNorm() < s * s) {
        contact_statics_.emplace_back(i, n_boxes + static_cast<int>(c));
      }
    }
  }
  if (contact_pairs_.empty() && contact_statics_.empty()) return;

  // Position-based resolution, Gauss-Seidel: each contact is corrected with the positions the
  // previous corrections left. Robot-robot corrections are shared along the line of centres,
  // equally or by motion (blocked_pushing); obstacles do not move. Static contacts
  // come last in a sweep so that a sweep never ends with a robot inside a wall.
  double worst = 0.0;
  for (int sweep = 0; sweep < profile_.collision_iterations; ++sweep) {
    worst = 0.0;
    for (const auto& [i, j] : contact_pairs_) {
      Robot& a = robots_[static_cast<std::size_t>(i)];
      Robot& b = robots_[static_cast<std::size_t>(j)];
      const Eigen::Vector2d d = b.position - a.position;
      const double dist2 = d.squaredNorm();
      if (dist2 >= 4 * rad * rad) continue;
      const double dist = std::sqrt(dist2);
      // Coincident centres have no line of centres: separate along x, lower index to -x.
      const Eigen::Vector2d normal = dist > 0 ? Eigen::Vector2d(d / dist) : Eigen::Vector2d(1, 0);
      const double overlap = 2 * rad - dist;
      double share_a = 0.5;
      // Shares by motion for the first half of the sweeps; a pile that does not come apart so
      // (a robot wedged between others that all drove toward it) is then separated with equal
      // shares, so the sweeps still converge.
      if (profile_.blocked_pushing && 2 * sweep < profile_.collision_iterations) {
        const double ea = std::max(0.0, a.moved.dot(normal));
        const double eb = std::max(0.0, -b.moved.dot(normal));
        if (ea + eb > 0.0) share_a = ea / (ea + eb);
      }
      a.position -= normal * (share_a * overlap);
      b.position += normal * ((1.0 - share_a) * overlap);
      worst = std::max(worst, overlap);
    }
    for (const auto& [i, k] : contact_statics_) {
      Robot& r = robots_[static_cast<std::size_t>(i)];
      const Eigen::Vector2d before = r.position;
      const double overlap =
          k < n_boxes
              ? push_out_of_box(r.position, boxes_[static_cast<std::size_t>(k)])
              : push_out_of_cylinder(r.position, cylinders[static_cast<std::size_t>(k - n_boxes)]);
      if (overlap > 0.0 && profile_.wall_friction > 0.0) {
        // Coulomb friction against the obstacle: the step's motion along its surface is cut
        // by friction x the push that held the robot out of it (position-based impulses).
        const Eigen::Vector2d push = r.position - before;
        const double depth = push.norm();
        if (depth > 0.0) {
          const Eigen::Vector2d normal = push / depth;
          const Eigen::Vector2d along = r.moved - r.moved.dot(normal) * normal;
          const double slide = along.norm();
          if (slide > 0.0) {
            const Eigen::Vector2d cut =
                along * (std::min(slide, profile_.wall_friction * depth) / slide);
            r.position -= cut;
            r.moved -= cut;
          }
        }
      }
      worst = std::max(worst, overlap);
    }
    if (worst < kConverged) return;
  }

  // Sweeps ran out before convergence: measure what is left over every pair, not only the
  // candidates (a deep pile may have pushed a robot into one the broad phase did not list).
  double left = 0.0;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector2d& p = robots_[static_cast<std::size_t>(i)].position;
    for (int j = i + 1; j < n; ++j) {
      left = std::max(left, 2 * rad - (robots_[static_cast<std::size_t>(j)].position - p).norm());
    }
    for (const auto& b : boxes_) left = std::max(left, rad - box_gap(p, b));
    for (const auto& c : cylinders) {
      left = std::max(left, rad + c.radius - (p - Eigen::Vector2d(c.x, c.y)).norm());
    }
  }
  if (left > profile_.overlap_tolerance) ++warnings_;
}

double AbstractSimulation::box_gap(const Eigen::Vector2d& p, const Box& b) {
  const Eigen::Vector2d d = p - b.centre;
  const double px = d.dot(b.axis_x), py = d.dot(b.axis_y);
  const double gx = std::abs(px) - b.half_x, gy = std::abs(py) - b.half_y;
  if (gx <= 0.0 && gy <= 0.0) return std::max(gx, gy);  // inside: minus the depth
  return std::hypot(std::max(gx, 0.0), std::max(gy, 0.0));
}

double AbstractSimulation::push_out_of_box(Eigen::Vector2d& p, const Box& b) const {
  const double rad = profile_.body_radius;
  const Eigen::Vector2d d = p - b.centre;
  const double px = d.dot(b.axis_x), py = d.dot(b.axis_y);
  const double qx = std::clamp(px, -b.half_x, b.half_x);
  const double qy = std::clamp(py, -b.half_y, b.half_y);
  double nx = px, ny = py, overlap = 0.0;
  if (qx != px || qy != py) {
    // Centre outside: push along the line from the nearest point of the outline.
    const double gx = px - qx, gy = py - qy;
    const double dist = std::hypot(gx, gy);
    if (dist >= rad) return 0.0;
    overlap = rad - dist;
    nx = qx + gx / dist * rad;
    ny = qy + gy / dist * rad;
  } else {
    // Centre inside: a robot moves at most 1.2 cm per step, so only a push by other robots
    // gets it there. Leave by the nearest face.
    const double pen_x = b.half_x - std::abs(px), pen_y = b.half_y - std::abs(py);
    if (pen_x <= pen_y) {
      nx = (px >= 0 ? 1.0 : -1.0) * (b.half_x + rad);
      overlap = pen_x + rad;
    } else {
      ny = (py >= 0 ? 1.0 : -1.0) * (b.half_y + rad);
      overlap = pen_y + rad;
    }
  }
  p = b.centre + b.axis_x * nx + b.axis_y * ny;
  return overlap;
}

double AbstractSimulation::push_out_of_cylinder(Eigen::Vector2d& p,
                                                const world::CylinderSpec& c) const {
  const Eigen::Vector2d centre(c.x, c.y);
  const Eigen::Vector2d d = p - centre;
  const double reach = profile_.body_radius + c.radius;
  const double dist2 = d.squaredNorm();
  if (dist2 >= reach * reach) return 0.0;
  const double dist = std::sqrt(dist2);
  const Eigen::Vector2d normal = dist > 0 ? Eigen::Vector2d(d / dist) : Eigen::Vector2d(1, 0);
  p = centre + normal * reach;
  return reach - dist;
}

void AbstractSimulation::stamp_pheromone() {
  if (steps_ < profile_.pheromone_stamp_from_step) return;
  const long expiry = steps_ + profile_.pheromone_timer;
  for (const auto& r : robots_) {
    if (r.uv_leds == 0) continue;
    // The original lit the virtual floor LEDs around the robot centre, not under the rear UV
    // LEDs (docs/original.md §6).
    grid_.stamp(r.position,
                r.uv_leds == 9 ? profile_.thick_stamp_radius : profile_.thin_stamp_radius, expiry);
  }
}

void AbstractSimulation::sense(int i) {
  sense_proximity(i);
  sense_ground(robots_[static_cast<std::size_t>(i)]);
  blobs_stale_[static_cast<std::size_t>(i)] = 1;  // made when asked for
  magenta_stale_[static_cast<std::size_t>(i)] = 1;
}

void AbstractSimulation::sense_proximity(int i) {
  Robot& r = robots_[static_cast<std::size_t>(i)];
  const double rad = profile_.body_radius;
  const double range = model_of(r).proximity_range;
  // Every ray starts on the body edge and ends within rad + range of the centre: only what
  // reaches into that disc can be hit.
  const double reach = std::max(rad, profile_.proximity_ring_radius) + range;
  near_robots_.clear();
  near_boxes_.clear();
  near_cylinders_.clear();
  for (int j = 0; j < robots(); ++j) {
    if (j == i) continue;
    const double s = reach + rad;
    if ((robots_[static_cast<std::size_t>(j)].position - r.position).squaredNorm() < s * s) {
      near_robots_.push_back(j);
    }
  }
  for (std::size_t b = 0; b < boxes_.size(); ++b) {
    const double s = reach + boxes_[b].bound;
    if ((boxes_[b].centre - r.position).squaredNorm() < s * s) {
      near_boxes_.push_back(static_cast<int>(b));
    }
  }
  for (std::size_t c = 0; c < arena_.cylinders.size(); ++c) {
    const auto& cyl = arena_.cylinders[c];
    const double s = reach + cyl.radius;
    if ((Eigen::Vector2d(cyl.x, cyl.y) - r.position).squaredNorm() < s * s) {
      near_cylinders_.push_back(static_cast<int>(c));
    }
  }
  const bool near = !near_robots_.empty() || !near_boxes_.empty() || !near_cylinders_.empty();
  const double ring = profile_.proximity_ring_radius;
  for (int k = 0; k < 8; ++k) {
    double d = range;
    if (near) {
      const double heading = profile_.proximity_ring_start
                                 ? *profile_.proximity_ring_start + k * (kPi / 4)
                                 : model_of(r).proximity_angles[static_cast<std::size_t>(k)];
      const double a = r.yaw + heading;
      const Eigen::Vector2d u(std::cos(a), std::sin(a));
      d = cast_ray(r.position + u * ring, u, range);
    }
    double v = model_of(r).proximity_response(d);
    // Drawn whether or not anything is near, so the stream does not depend on the scene.
    if (noise_ && model_of(r).proximity_noise > 0) {
      v = std::clamp(
          v + r.proximity_random.uniform(-model_of(r).proximity_noise, model_of(r).proximity_noise),
          0.0, 1.0);
    }
    r.proximity[static_cast<std::size_t>(k)] = v;
  }
}

double AbstractSimulation::cast_ray(const Eigen::Vector2d& o, const Eigen::Vector2d& u,
                                    double max) const {
  double best = max;
  for (int j : near_robots_) {
    const auto t =
        ray_circle(o, u, best, robots_[static_cast<std::size_t>(j)].position, profile_.body_radius);
    if (t) best = std::min(best, *t);
  }
  for (int c : near_cylinders_) {
    const auto& cyl = arena_.cylinders[static_cast<std::size_t>(c)];
    const auto t = ray_circle(o, u, best, Eigen::Vector2d(cyl.x, cyl.y), cyl.radius);
    if (t) best = std::min(best, *t);
  }
  for (int bi : near_boxes_) {
    const Box& b = boxes_[static_cast<std::size_t>(bi)];
    const Eigen::Vector2d p = o - b.centre;
    double t0 = 0.0, t1 = best;
    if (clip_slab(p.dot(b.axis_x), u.dot(b.axis_x), b.half_x, t0, t1) &&
        clip_slab(p.dot(b.axis_y), u.dot(b.axis_y), b.half_y, t0, t1)) {
      best = std::min(best, t0);
    }
  }
  return best;
}

void AbstractSimulation::sense_ground(Robot& r) {
  std::array<double, 3> readings{};
  const double c = std::cos(r.yaw), s = std::sin(r.yaw);
  for (int j = 0; j < 3; ++j) {
    const Eigen::Vector2d& g = model_of(r).ground_positions[static_cast<std::size_t>(j)];
    const Eigen::Vector2d p =
        r.position + Eigen::Vector2d(c * g.x() - s * g.y(), s * g.x() + c * g.y());
    // The pheromone is invisible to the ground sensors in this profile, as in the original.
    double v = arena_.reflectance_at(p);
    if (noise_ && model_of(r).ground_noise > 0) {
      v = std::clamp(
          v + r.ground_random.uniform(-model_of(r).ground_noise, model_of(r).ground_noise), 0.0,
          1.0);
    }
    readings[static_cast<std::size_t>(j)] = v;
  }
  const auto& m = model_of(r);
  r.ground = r.ground_filter.add(readings, m.ground_majority, m.ground_black, m.ground_white);
}

namespace {
// A blob at offset (dx, dy) (world frame, m) from a robot of heading (cos, sin) = (c, s), d away:
// its bearing in the robot frame (the offset rotated by -yaw, then one atan2).
Rm41Blob blob_at(BlobColour colour, double c, double s, double dx, double dy, double d) {
  double a = std::atan2(-s * dx + c * dy, c * dx + s * dy);
  if (a <= -kPi) a = kPi;
  return {colour, a, d};
}
}  // namespace

void AbstractSimulation::sense_blobs(int i) {
  // Every blob: the magenta cells (kept for the step's queries), then the lit LEDs.
  Robot& r = robots_[static_cast<std::size_t>(i)];
  const auto k = static_cast<std::size_t>(i);
  if (magenta_stale_[k]) {
    r.magenta.clear();
    scan_magenta(i, nullptr, r.magenta);
    magenta_stale_[k] = 0;
  }
  r.blobs.assign(r.magenta.begin(), r.magenta.end());
  scan_leds(i, nullptr, r.blobs);
}

void AbstractSimulation::scan_magenta(int i, const Rm41Input::BlobQuery* query,
                                      std::vector<Rm41Blob>& out) {
  const Robot& r = robots_[static_cast<std::size_t>(i)];
  const double range = profile_.camera_range;
  const double range2 = range * range;
  const double c = std::cos(r.yaw), s = std::sin(r.yaw);
  gather_sight_obstacles(i);
  // The squared distance within which no box or cylinder of the sight lists lies (1 nm short
  // of it: a segment that stays inside cannot enter one, whatever the rounding of the tests).
  double clear = range + 1.0;
  for (int b : sight_boxes_) {
    const Box& box = boxes_[static_cast<std::size_t>(b)];
    const Eigen::Vector2d p = r.position - box.centre;
    const double ex = std::max(std::abs(p.dot(box.axis_x)) - box.half_x, 0.0);
    const double ey = std::max(std::abs(p.dot(box.axis_y)) - box.half_y, 0.0);
    clear = std::min(clear, std::sqrt(ex * ex + ey * ey));
  }
  for (int ci : sight_cylinders_) {
    const auto& cyl = arena_.cylinders[static_cast<std::size_t>(ci)];
    clear = std::min(
        clear, std::max((Eigen::Vector2d(cyl.x, cyl.y) - r.position).norm() - cyl.radius, 0.0));
  }
  clear = std::max(clear - 1e-9, 0.0);
  const double clear2 = clear * clear;
  // A query's window, widened by a millionth so that a cell left out is outside it whatever
  // the rounding of the blob's own distance and atan2: cells nearer than kBlobMinDistance or
  // farther than kBlobMaxDistance, and with front_only those behind or wider than kFrontFov.
  const double near2 = std::pow(kBlobMinDistance * (1.0 - 1e-6), 2);
  const double far2 = std::pow(kBlobMaxDistance * (1.0 + 1e-6), 2);
  static const double kFrontSlope = std::tan(kFrontFov) * (1.0 + 1e-6);
  const bool front = query != nullptr && query->front_only;
  const bool first = query != nullptr && query->first;

  // Magenta cells: only the rows and columns of the camera's disc, not the whole grid.
  const double pitch = profile_.pheromone_pitch;
  const double x = r.position.x(), y = r.position.y();
  const auto [iy0, iy1] = cells_within(y, range, grid_.y0, pitch, grid_.ny);
  for (int iy = iy0; iy <= iy1; ++iy) {
    const double dy = grid_.y0 + (iy + 0.5) * pitch - y;
    const double half = std::sqrt(std::max(0.0, range2 - dy * dy));
    const auto [ix0, ix1] = cells_within(x, half, grid_.x0, pitch, grid_.nx);
    const long* row =
        grid_.expiry.data() + static_cast<std::size_t>(iy) * static_cast<std::size_t>(grid_.nx);
    for (int ix = ix0; ix <= ix1; ++ix) {
      if (row[ix] <= steps_) continue;
      const double dx = grid_.x0 + (ix + 0.5) * pitch - x;
      const double d2 = dx * dx + dy * dy;
      if (d2 > range2) continue;  // rounding at the disc's edge
      if (query != nullptr) {
        if (d2 < near2 || d2 > far2) continue;
        if (front) {
          const double ahead = c * dx + s * dy, side = -s * dx + c * dy;
          if (!(ahead > 0.0) || std::abs(side) > ahead * kFrontSlope) continue;
        }
      }
      // Floor cells are hidden only by the height test (the plane test never hides them). A
      // cell nearer than every box and cylinder can be hidden by a robot only.
      if (profile_.height_occlusion &&
          line_of_sight_blocked(r.position, r.position + Eigen::Vector2d(dx, dy), 0.0, -1,
                                d2 >= clear2)) {
        continue;
      }
      out.push_back(blob_at(BlobColour::kMagenta, c, s, dx, dy, std::sqrt(d2)));
      if (first && epuck::blob_in_window(out.back(), front)) return;
    }
  }
}

void AbstractSimulation::scan_leds(int i, const BlobColour* colour, std::vector<Rm41Blob>& out) {
  // LEDs of lit blocks, unless a robot or another obstacle stands in the line of sight.
  const Robot& r = robots_[static_cast<std::size_t>(i)];
  const double range2 = profile_.camera_range * profile_.camera_range;
  const double c = std::cos(r.yaw), s = std::sin(r.yaw);
  bool gathered = false;
  for (std::size_t k = 0; k < leds_.size(); ++k) {
    if (!led_lit_[k]) continue;
    if (colour != nullptr && led_colour_[k] != *colour) continue;
    const Eigen::Vector2d d = leds_[k].position - r.position;
    const double d2 = d.squaredNorm();
    if (d2 > range2) continue;
    if (!gathered) {
      gather_sight_obstacles(i);
      gathered = true;
    }
    const bool blocked = line_of_sight_blocked(
        r.position, leds_[k].position,
        arena_.boxes[static_cast<std::size_t>(leds_[k].box)].led_height, leds_[k].box);
    if (blocked) continue;
    out.push_back(blob_at(led_colour_[k], c, s, d.x(), d.y(), std::sqrt(d2)));
  }
}

void AbstractSimulation::gather_sight_obstacles(int i) {
  // A body can cut a line from the camera to a target within the range only if it reaches
  // into the disc of that range: a pure cull, the same answers as testing every body.
  const Eigen::Vector2d& p = robots_[static_cast<std::size_t>(i)].position;
  const double range = profile_.camera_range;
  sight_robots_.clear();
  sight_boxes_.clear();
  sight_cylinders_.clear();
  for (int j = 0; j < robots(); ++j) {
    const double s = range + profile_.body_radius;
    if (j != i && (robots_[static_cast<std::size_t>(j)].position - p).squaredNorm() <= s * s) {
      sight_robots_.push_back(j);
    }
  }
  for (std::size_t b = 0; b < boxes_.size(); ++b) {
    const double s = range + boxes_[b].bound;
    if ((boxes_[b].centre - p).squaredNorm() <= s * s) sight_boxes_.push_back(static_cast<int>(b));
  }
  for (std::size_t c = 0; c < arena_.cylinders.size(); ++c) {
    const auto& cyl = arena_.cylinders[c];
    const double s = range + cyl.radius;
    if ((Eigen::Vector2d(cyl.x, cyl.y) - p).squaredNorm() <= s * s) {
      sight_cylinders_.push_back(static_cast<int>(c));
    }
  }
}

bool AbstractSimulation::line_of_sight_blocked(const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                                               double z_b, int own_box, bool statics) const {
  const Eigen::Vector2d d = b - a;
  // The far end lies on the LED's own face; stop just short of it so that touching a
  // neighbouring block at that point is no occlusion.
  constexpr double kEnd = 1.0 - 1e-9;
  // Whether a body spanning heights [bottom, top] that the segment enters at parameter t hides
  // the target: always with the plane test; with the height test when the line from the camera
  // to the target is within the body's heights there.
  const bool heights = profile_.height_occlusion;
  const double zc = profile_.camera_height;
  const auto hides = [&](double t, double bottom, double top) {
    if (!heights) return true;
    const double z = zc + t * (z_b - zc);
    return z >= bottom && z <= top;
  };
  const double len = std::sqrt(d.squaredNorm());
  for (int j : sight_robots_) {
    const Eigen::Vector2d& c = robots_[static_cast<std::size_t>(j)].position;
    const double reach = len + profile_.body_radius;
    if ((c - a).squaredNorm() > reach * reach) continue;
    if (const auto t = ray_circle(a, d, kEnd, c, profile_.body_radius)) {
      if (hides(*t, 0.0, profile_.body_height)) return true;
    }
  }
  if (!statics) return false;
  for (int ci : sight_cylinders_) {
    const auto& cyl = arena_.cylinders[static_cast<std::size_t>(ci)];
    if (const auto t = ray_circle(a, d, kEnd, Eigen::Vector2d(cyl.x, cyl.y), cyl.radius)) {
      if (hides(*t, 0.0, cyl.height)) return true;
    }
  }
  for (int box_index : sight_boxes_) {
    const auto bi = static_cast<std::size_t>(box_index);
    if (box_index == own_box) continue;
    const Box& box = boxes_[bi];
    // Cheap rejection: the box's circumscribed circle must come within reach of the segment.
    const Eigen::Vector2d m = box.centre - a;
    if (m.squaredNorm() > (len + box.bound) * (len + box.bound)) continue;
    double t0 = 0.0, t1 = kEnd;
    const Eigen::Vector2d p = a - box.centre;
    if (clip_slab(p.dot(box.axis_x), d.dot(box.axis_x), box.half_x, t0, t1) &&
        clip_slab(p.dot(box.axis_y), d.dot(box.axis_y), box.half_y, t0, t1)) {
      const auto& spec = arena_.boxes[bi];
      if (hides(t0, spec.z - spec.size_z / 2, spec.z + spec.size_z / 2)) return true;
    }
  }
  return false;
}

bool AbstractSimulation::magenta_at(const Eigen::Vector2d& p) const {
  const int cell = grid_.cell_of(p);
  return cell >= 0 && grid_.magenta(cell, steps_);
}

Eigen::Vector3d AbstractSimulation::floor_rgb(const Eigen::Vector2d& p) const {
  return grid_.rgb(arena_, p, steps_);
}

double AbstractSimulation::floor_coloured_area() const {
  const long count = std::count_if(grid_.expiry.begin(), grid_.expiry.end(),
                                   [this](long e) { return e > steps_; });
  return static_cast<double>(count) * profile_.pheromone_pitch * profile_.pheromone_pitch;
}

}  // namespace habanero::automode
