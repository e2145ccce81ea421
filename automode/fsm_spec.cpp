#include "core/format.h"
#include "automode/fsm_spec.h"

#include <charconv>
#include <string>

namespace habanero::automode {
namespace {

bool valid_behaviour(BehaviourId id) {
  const int v = static_cast<int>(id);
  return v >= 0 && v <= 6;
}

bool valid_condition(ConditionId id) {
  const int v = static_cast<int>(id);
  return v >= 0 && v <= 6;
}

bool valid_colour(TargetColour c) { return c == TargetColour::kGreen || c == TargetColour::kBlue; }

bool valid_fov(FieldOfView f) {
  return f == FieldOfView::kFront || f == FieldOfView::kOmnidirectional;
}

bool valid_trail(PheromoneTrail t) {
  const int v = static_cast<int>(t);
  return v >= 0 && v <= 2;
}

std::string number(double v) { return core::shortest_number(v); }

[[noreturn]] void fail(const std::string& field, const std::string& value,
                       const std::string& rule) {
  throw FsmError("FSM spec: " + field + " = " + value + " " + rule);
}

void validate_behaviour(const BehaviourSpec& b, const std::string& field) {
  if (!valid_behaviour(b.id)) {
    fail(field + ".id", std::to_string(static_cast<int>(b.id)), "out of range 0..6");
  }
  if (behaviour_uses_rwm(b.id) && (b.random_walk < 1 || b.random_walk > 100)) {
    fail(field + ".random_walk", std::to_string(b.random_walk), "out of range 1..100");
  }
  if (behaviour_uses_colour(b.id) && !valid_colour(b.colour)) {
    fail(field + ".colour", std::to_string(static_cast<int>(b.colour)), "out of range 2..3");
  }
  if (behaviour_uses_fov(b.id)) {
    if (!valid_fov(b.fov)) {
      fail(field + ".fov", std::to_string(static_cast<int>(b.fov)), "out of range 0..1");
    }
    // Written so that NaN fails too.
    if (!(b.velocity > 0.0 && b.velocity <= 1.0)) {
      fail(field + ".velocity", number(b.velocity), "out of range (0, 1]");
    }
  }
  if (!valid_trail(b.trail)) {
    fail(field + ".trail", std::to_string(static_cast<int>(b.trail)), "out of range 0..2");
  }
}

void validate_condition(const ConditionSpec& c, const std::string& field) {
  if (!valid_condition(c.id)) {
    fail(field + ".id", std::to_string(static_cast<int>(c.id)), "out of range 0..6");
  }
  if (!(c.probability >= 0.0 && c.probability <= 1.0)) {
    fail(field + ".probability", number(c.probability), "out of range [0, 1]");
  }
  if (condition_uses_colour(c.id) && !valid_colour(c.colour)) {
    fail(field + ".colour", std::to_string(static_cast<int>(c.colour)), "out of range 2..3");
  }
  if (condition_uses_fov(c.id) && !valid_fov(c.fov)) {
    fail(field + ".fov", std::to_string(static_cast<int>(c.fov)), "out of range 0..1");
  }
}

}  // namespace

bool behaviour_uses_rwm(BehaviourId id) { return id == BehaviourId::kExploration; }

bool behaviour_uses_colour(BehaviourId id) {
  return id == BehaviourId::kGoToColour || id == BehaviourId::kAvoidColour;
}

bool behaviour_uses_fov(BehaviourId id) {
  return id == BehaviourId::kGoToColour || id == BehaviourId::kAvoidColour ||
         id == BehaviourId::kGoToPheromone || id == BehaviourId::kAvoidPheromone;
}

bool condition_uses_colour(ConditionId id) { return id == ConditionId::kColourDetected; }

bool condition_uses_fov(ConditionId id) {
  return id == ConditionId::kColourDetected || id == ConditionId::kPheromoneDetected;
}

std::string_view behaviour_name(BehaviourId id) {
  switch (id) {
    case BehaviourId::kExploration:
      return "Exploration";
    case BehaviourId::kStop:
      return "Stop";
    case BehaviourId::kGoToColour:
      return "Go-to-Colour";
    case BehaviourId::kAvoidColour:
      return "Avoid-Colour";
    case BehaviourId::kWaggle:
      return "Waggle";
    case BehaviourId::kGoToPheromone:
      return "Go-to-Pheromone";
    case BehaviourId::kAvoidPheromone:
      return "Avoid-Pheromone";
  }
  return "unknown";
}

std::string_view condition_name(ConditionId id) {
  switch (id) {
    case ConditionId::kBlackFloor:
      return "Black-Floor";
    case ConditionId::kGrayFloor:
      return "Gray-Floor";
    case ConditionId::kWhiteFloor:
      return "White-Floor";
    case ConditionId::kFixedProbabilityAlt:
      return "Fixed-Probability";
    case ConditionId::kFixedProbability:
      return "Fixed-Probability";
    case ConditionId::kColourDetected:
      return "Colour-Detected";
    case ConditionId::kPheromoneDetected:
      return "Pheromone-Detected";
  }
  return "unknown";
}

bool operator==(const BehaviourSpec& a, const BehaviourSpec& b) {
  if (a.id != b.id || a.trail != b.trail) return false;
  if (behaviour_uses_rwm(a.id) && a.random_walk != b.random_walk) return false;
  if (behaviour_uses_colour(a.id) && a.colour != b.colour) return false;
  if (behaviour_uses_fov(a.id) && (a.fov != b.fov || a.velocity != b.velocity)) return false;
  return true;
}

bool operator==(const ConditionSpec& a, const ConditionSpec& b) {
  if (a.id != b.id || a.probability != b.probability) return false;
  if (condition_uses_colour(a.id) && a.colour != b.colour) return false;
  if (condition_uses_fov(a.id) && a.fov != b.fov) return false;
  return true;
}

void validate(const FsmSpec& spec) {
  const int n = static_cast<int>(spec.states.size());
  if (n < 1 || n > kMaxStates) fail("states.size()", std::to_string(n), "out of range 1..4");
  for (int i = 0; i < n; ++i) {
    const StateSpec& state = spec.states[i];
    const std::string field = "states[" + std::to_string(i) + "]";
    validate_behaviour(state.behaviour, field + ".behaviour");
    const int k = static_cast<int>(state.transitions.size());
    // The irace grammar gives every state of a multi-state machine 1..4 transitions and a
    // one-state machine none (NumConnections{i} is active only when NumStates > 1); the original
    // builder also reads a state with none (absorbing), so a spec may have 0..4.
    if (n == 1 && k != 0) {
      fail(field + ".transitions.size()", std::to_string(k), "must be 0 in a 1-state machine");
    }
    if (k > kMaxTransitionsPerState) {
      fail(field + ".transitions.size()", std::to_string(k), "out of range 0..4");
    }
    for (int j = 0; j < k; ++j) {
      const TransitionSpec& t = state.transitions[j];
      const std::string tfield = field + ".transitions[" + std::to_string(j) + "]";
      if (t.destination < 0 || t.destination >= n || t.destination == i) {
        fail(tfield + ".destination", std::to_string(t.destination),
             "must be another state of 0.." + std::to_string(n - 1));
      }
      validate_condition(t.condition, tfield + ".condition");
    }
  }
}

}  // namespace habanero::automode
