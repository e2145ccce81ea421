#pragma once
// Plain data describing an AutoMoDe-Habanero probabilistic finite-state machine: what the FSM
// command line (docs/original.md §3) says, decoded. Ids are those of the original command line so
// that a spec can be printed back to exactly the string it came from (fsm_string.h).
//
// Fields a module does not use (rwm of a Stop state, l of a Pheromone-Detected condition) are
// carried but meaningless: operator== and to_fsm_string() ignore them, so two specs are equal
// exactly when they describe the same machine.
#include <string>
#include <string_view>
#include <vector>

#include "core/error.h"
#include "core/uv_trail.h"

namespace habanero::automode {

/// Limits of the Habanero grammar (docs/original.md §4): i = 0..3, j = 0..3.
inline constexpr int kMaxStates = 4;
inline constexpr int kMaxTransitionsPerState = 4;

/// An FSM string or spec that cannot be used. A UsageError, so `main` exits with code 2; the
/// message names the token (index and character), or the spec field, and the rule broken.
class FsmError : public core::UsageError {
 public:
  using core::UsageError::UsageError;
};

/// Behaviour modules, with their command-line ids (docs/original.md §2).
enum class BehaviourId : int {
  kExploration = 0,
  kStop = 1,
  kGoToColour = 2,
  kAvoidColour = 3,
  kWaggle = 4,
  kGoToPheromone = 5,
  kAvoidPheromone = 6,
};

/// Condition modules, with their command-line ids. Ids 3 and 4 behave identically (the original
/// code lets 3 fall through to 4); both are kept so that a string round-trips exactly.
enum class ConditionId : int {
  kBlackFloor = 0,
  kGrayFloor = 1,
  kWhiteFloor = 2,
  kFixedProbabilityAlt = 3,
  kFixedProbability = 4,
  kColourDetected = 5,
  kPheromoneDetected = 6,
};

/// Colours of the arena LEDs a module can target (`clr`, `l`); ids of the command line.
enum class TargetColour : int { kGreen = 2, kBlue = 3 };

/// Angular window of blob detection (`fov`, `f`): 0 → |angle| ≤ 0.26 rad, 1 → |angle| ≤ π.
enum class FieldOfView : int { kFront = 0, kOmnidirectional = 1 };

/// UV module setting (`phe`): 0 → off, 1 → thin trail (3 LEDs), 2 → thick trail (9 LEDs).
using PheromoneTrail = core::UvTrail;  // core/uv_trail.h

/// Which parameters each module reads (docs/original.md §4 conditions of the irace grammar).
bool behaviour_uses_rwm(BehaviourId id);     ///< rwm: Exploration
bool behaviour_uses_colour(BehaviourId id);  ///< clr: Go-to-/Avoid-Colour
bool behaviour_uses_fov(BehaviourId id);     ///< fov and vel: 2, 3, 5, 6
bool condition_uses_colour(ConditionId id);  ///< l: Colour-Detected
bool condition_uses_fov(ConditionId id);     ///< f: Colour-/Pheromone-Detected

/// "Exploration", "Go-to-Colour", ..., for messages; "unknown" outside the enum.
std::string_view behaviour_name(BehaviourId id);
std::string_view condition_name(ConditionId id);

struct BehaviourSpec {
  BehaviourId id = BehaviourId::kStop;
  /// Exploration: turns last Uniform{0..rwm-1} control steps; 1..100.
  int random_walk = 1;
  /// Go-to-/Avoid-Colour: the colour followed or fled.
  TargetColour colour = TargetColour::kGreen;
  /// Behaviours 2, 3, 5, 6: blobs considered.
  FieldOfView fov = FieldOfView::kFront;
  /// Behaviours 2, 3, 5, 6: weight of the attraction vector, dimensionless, in (0, 1]. The
  /// original grammar fixes it to 1.0; other values in (0, 1] are accepted for experiments, 0 is
  /// not (a go-to that ignores its target is a different behaviour).
  double velocity = 1.0;
  /// Every behaviour: the UV trail laid while it runs.
  PheromoneTrail trail = PheromoneTrail::kNone;

  /// Compares the id and the parameters this behaviour uses.
  friend bool operator==(const BehaviourSpec& a, const BehaviourSpec& b);
};

struct ConditionSpec {
  ConditionId id = ConditionId::kFixedProbability;
  /// Probability that the transition fires on a step where its trigger holds, in [0, 1].
  double probability = 1.0;
  /// Colour-Detected: the colour looked for (`l`).
  TargetColour colour = TargetColour::kGreen;
  /// Colour-/Pheromone-Detected: angular window (`f`).
  FieldOfView fov = FieldOfView::kFront;

  /// Compares the id and the parameters this condition uses.
  friend bool operator==(const ConditionSpec& a, const ConditionSpec& b);
};

struct TransitionSpec {
  /// ABSOLUTE index of the destination state (not the string's index among the other states).
  int destination = 0;
  ConditionSpec condition;

  friend bool operator==(const TransitionSpec&, const TransitionSpec&) = default;
};

struct StateSpec {
  BehaviourSpec behaviour;
  /// 0..4 outgoing transitions; none in a one-state machine. A state of a multi-state machine
  /// with none is absorbing (the original builder reads it; irace's space never samples it).
  /// Their order is the string's order; the controller shuffles them at every step anyway.
  std::vector<TransitionSpec> transitions;

  friend bool operator==(const StateSpec&, const StateSpec&) = default;
};

struct FsmSpec {
  /// 1..4 states; state 0 is the initial state.
  std::vector<StateSpec> states;

  friend bool operator==(const FsmSpec&, const FsmSpec&) = default;
};

/// Throws FsmError naming the first field that breaks a rule of the grammar, e.g.
/// "FSM spec: states[1].behaviour.random_walk = 0 out of range 1..100".
void validate(const FsmSpec& spec);

}  // namespace habanero::automode
