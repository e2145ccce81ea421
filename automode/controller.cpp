#include "automode/controller.h"

#include <algorithm>

namespace habanero::automode {

FsmController::FsmController(const FsmSpec& spec, core::RandomStream random,
                             const ModuleOptions& options)
    : spec_(spec), random_(random) {
  validate(spec_);
  for (const auto& s : spec_.states) behaviours_.emplace_back(s.behaviour, options);
}

void FsmController::step(const Rm41Input& in, Rm41Output& out) {
  auto& behaviour = behaviours_[static_cast<std::size_t>(state_)];
  if (entering_) {
    behaviour.reset();
    behaviour.step(in, random_, out);
    entering_ = false;
    return;
  }
  behaviour.step(in, random_, out);
  const auto& transitions = spec_.states[static_cast<std::size_t>(state_)].transitions;
  const int n = static_cast<int>(transitions.size());
  order_.resize(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) order_[static_cast<std::size_t>(i)] = i;
  // Fisher-Yates with the controller's own stream.
  for (int i = n - 1; i > 0; --i) {
    const auto j = static_cast<int>(random_.below(static_cast<std::uint64_t>(i + 1)));
    std::swap(order_[static_cast<std::size_t>(i)], order_[static_cast<std::size_t>(j)]);
  }
  for (int k : order_) {
    const auto& t = transitions[static_cast<std::size_t>(k)];
    if (condition_fires(t.condition, in, random_)) {
      state_ = t.destination;
      entering_ = true;
      return;
    }
  }
}

bool FsmController::reads_blobs() const {
  // The modules with a field of view (fov, f) are those that look at blobs.
  const auto& state = spec_.states[static_cast<std::size_t>(state_)];
  if (behaviour_uses_fov(state.behaviour.id)) return true;
  if (entering_) return false;  // the entry step evaluates no condition
  return std::any_of(state.transitions.begin(), state.transitions.end(),
                     [](const TransitionSpec& t) { return condition_uses_fov(t.condition.id); });
}

namespace {
BehaviourSpec exploration_spec(int rwm) {
  BehaviourSpec b;
  b.id = BehaviourId::kExploration;
  b.random_walk = rwm;
  b.trail = PheromoneTrail::kNone;
  return b;
}
}  // namespace

RandomWalkController::RandomWalkController(core::RandomStream random, int max_turn_steps)
    : random_(random), exploration_(exploration_spec(max_turn_steps), ModuleOptions{}) {}

void RandomWalkController::step(const Rm41Input& in, Rm41Output& out) {
  exploration_.step(in, random_, out);
}

}  // namespace habanero::automode
