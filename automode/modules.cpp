#include "automode/modules.h"

#include <cmath>
#include <numbers>

namespace habanero::automode {

ModuleOptions read_module_options(const core::ModelNode& profile_root) {
  ModuleOptions o;
  const auto m = profile_root.optional_child("modules");
  if (!m) return o;
  const auto original = [&](const char* attribute) {
    return m->choice(attribute, {"revised", "original"}, "revised") == "original";
  };
  o.legacy_waggle = original("waggle");
  o.pheromone_behaviour_colour =
      m->choice("pheromone_behaviours", {"magenta", "cyan"}, "magenta") == "cyan"
          ? BlobColour::kCyan
          : BlobColour::kMagenta;
  o.original_exploration = original("exploration");
  o.original_goto_without_target = original("goto_without_target");
  return o;
}

Eigen::Vector2d proximity_vector(const Rm41Input& in) {
  Eigen::Vector2d v = Eigen::Vector2d::Zero();
  for (int i = 0; i < 8; ++i) {
    v += in.proximity[i] *
         Eigen::Vector2d(std::cos(in.proximity_angle[i]), std::sin(in.proximity_angle[i]));
  }
  const double n = v.norm();
  return n > 1.0 ? Eigen::Vector2d(v / n) : v;
}

void wheels_towards(const Eigen::Vector2d& direction, Rm41Output& out) {
  if (direction.squaredNorm() == 0.0) {
    out.left = out.right = kMaxWheelSpeed;
    return;
  }
  double t = std::atan2(direction.y(), direction.x());
  if (t < 0) t += 2 * std::numbers::pi;
  double left, right;
  if (t > 0 && t < std::numbers::pi) {
    right = 1;
    left = std::cos(t);
  } else {
    left = 1;
    right = std::cos(t);
  }
  out.left = kMaxWheelSpeed * left;
  out.right = kMaxWheelSpeed * right;
}

namespace {
bool in_window(const Rm41Blob& b, FieldOfView fov) {
  return epuck::blob_in_window(b, fov == FieldOfView::kFront);
}
}  // namespace

Eigen::Vector2d attraction(const Rm41Input& in, BlobColour colour, FieldOfView fov) {
  Eigen::Vector2d s = Eigen::Vector2d::Zero();
  for (const auto& b : in.blobs_for({colour, fov == FieldOfView::kFront, false})) {
    if (b.colour != colour || !in_window(b, fov)) continue;
    const double w = 1.0 / (b.distance * 100.0 + 1.0);
    s += w * Eigen::Vector2d(std::cos(b.angle), std::sin(b.angle));
  }
  return s;
}

bool sees(const Rm41Input& in, BlobColour colour, FieldOfView fov) {
  for (const auto& b : in.blobs_for({colour, fov == FieldOfView::kFront, true})) {
    if (b.colour == colour && in_window(b, fov)) return true;
  }
  return false;
}

BlobColour blob_colour(TargetColour c) {
  return c == TargetColour::kGreen ? BlobColour::kGreen : BlobColour::kBlue;
}

void Behaviour::reset() {
  turn_steps_ = 0;
  turn_direction_ = 1;
  turn_pending_ = false;
}

void Behaviour::step(const Rm41Input& in, core::RandomStream& random, Rm41Output& out) {
  out.uv_leds = uv_leds(spec_.trail);
  const Eigen::Vector2d prox = proximity_vector(in);
  switch (spec_.id) {
    case BehaviourId::kExploration: {
      if (options_.original_exploration) {
        explore_as_original(prox, random, out);
        return;
      }
      if (turn_steps_ <= 0) {
        const double a = std::atan2(prox.y(), prox.x());
        if (prox.norm() >= 0.1 && a >= -std::numbers::pi / 2 && a <= std::numbers::pi / 2) {
          // Obstacle ahead: turn away from it, without looking again, for U{0..rwm-1} steps.
          turn_steps_ =
              static_cast<int>(random.below(static_cast<std::uint64_t>(spec_.random_walk)));
          turn_direction_ = a < 0 ? 1 : -1;  // obstacle on the right: turn left
        }
      }
      if (turn_steps_ > 0) {
        --turn_steps_;
        out.left = -turn_direction_ * kMaxWheelSpeed;
        out.right = turn_direction_ * kMaxWheelSpeed;
      } else {
        out.left = out.right = kMaxWheelSpeed;
      }
      return;
    }
    case BehaviourId::kStop:
      out.left = out.right = 0.0;
      return;
    case BehaviourId::kGoToColour:
    case BehaviourId::kGoToPheromone: {
      const BlobColour c = spec_.id == BehaviourId::kGoToColour
                               ? blob_colour(spec_.colour)
                               : options_.pheromone_behaviour_colour;
      const Eigen::Vector2d s = attraction(in, c, spec_.fov);
      const Eigen::Vector2d none = options_.original_goto_without_target
                                       ? Eigen::Vector2d(spec_.velocity, 0.0)
                                       : Eigen::Vector2d::Zero();
      const Eigen::Vector2d goal =
          s.squaredNorm() > 0 ? Eigen::Vector2d(spec_.velocity * s.normalized()) : none;
      wheels_towards(goal - 6.0 * prox, out);
      return;
    }
    case BehaviourId::kAvoidColour:
    case BehaviourId::kAvoidPheromone: {
      const BlobColour c = spec_.id == BehaviourId::kAvoidColour
                               ? blob_colour(spec_.colour)
                               : options_.pheromone_behaviour_colour;
      const Eigen::Vector2d s = attraction(in, c, spec_.fov);
      // With nothing in view both readings steer along (vel, 0) - 5 prox (the original writes
      // vel; this project's reading 1, the same while vel is the grammar's 1.0).
      const Eigen::Vector2d away =
          s.squaredNorm() > 0 ? Eigen::Vector2d(-spec_.velocity * s.normalized())
          : options_.original_goto_without_target ? Eigen::Vector2d(spec_.velocity, 0.0)
                                                  : Eigen::Vector2d(1, 0);
      wheels_towards(away - 5.0 * prox, out);
      return;
    }
    case BehaviourId::kWaggle: {
      if (options_.legacy_waggle) {
        out.left = kMaxWheelSpeed;
        out.right = -kMaxWheelSpeed;
        return;
      }
      if (turn_steps_ <= 0) {
        turn_steps_ = 1 + static_cast<int>(
                              random.below(static_cast<std::uint64_t>(options_.waggle_max_steps)));
        turn_direction_ = random.bernoulli(0.5) ? 1 : -1;
      }
      --turn_steps_;
      out.left = -turn_direction_ * kMaxWheelSpeed;
      out.right = turn_direction_ * kMaxWheelSpeed;
      return;
    }
  }
}

void Behaviour::explore_as_original(const Eigen::Vector2d& prox, core::RandomStream& random,
                                    Rm41Output& out) {
  // The original's two states. OBSTACLE_AVOIDANCE: turn, count down, back to RANDOM_WALK when
  // the count reaches 0 (it is decremented before the test, so a draw of 0 still turns once).
  // RANDOM_WALK: drive forward and, on an obstacle ahead, decide the turn, which starts on the
  // next step; so every turn is preceded by a forward step.
  if (turn_pending_) {
    out.left = -turn_direction_ * kMaxWheelSpeed;
    out.right = turn_direction_ * kMaxWheelSpeed;
    if (--turn_steps_ <= 0) turn_pending_ = false;
    return;
  }
  out.left = out.right = kMaxWheelSpeed;
  const double a = std::atan2(prox.y(), prox.x());
  if (prox.norm() >= 0.1 && a >= -std::numbers::pi / 2 && a <= std::numbers::pi / 2) {
    turn_steps_ = static_cast<int>(random.below(static_cast<std::uint64_t>(spec_.random_walk)));
    turn_direction_ = a < 0 ? 1 : -1;  // obstacle on the right: turn left
    turn_pending_ = true;
  }
}

bool condition_fires(const ConditionSpec& spec, const Rm41Input& in, core::RandomStream& random) {
  // The condition's probability is drawn first, at every evaluation, and the event is looked
  // at only when the draw passes: the same firing probability, p x P(event), as the original
  // code's "event, then draw", but a camera condition with p = 0.3 needs the image in 30 % of
  // the steps (lazy perception, Rm41Input::seen_blobs), and whether a condition draws no
  // longer depends on what the robot sees (whether later conditions are evaluated still does:
  // the first one to fire ends the loop).
  if (!random.bernoulli(spec.probability)) return false;
  bool trigger = false;
  switch (spec.id) {
    case ConditionId::kBlackFloor:
      trigger = in.ground <= 0.1;
      break;
    case ConditionId::kGrayFloor:
      trigger = in.ground > 0.1 && in.ground < 0.95;
      break;
    case ConditionId::kWhiteFloor:
      trigger = in.ground >= 0.95;
      break;
    case ConditionId::kFixedProbabilityAlt:
    case ConditionId::kFixedProbability:
      trigger = true;
      break;
    case ConditionId::kColourDetected:
      trigger = sees(in, blob_colour(spec.colour), spec.fov);
      break;
    // Magenta in the original too (only the behaviours ask for cyan there).
    case ConditionId::kPheromoneDetected:
      trigger = sees(in, BlobColour::kMagenta, spec.fov);
      break;
  }
  return trigger;
}

}  // namespace habanero::automode
