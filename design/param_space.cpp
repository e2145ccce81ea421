#include "design/param_space.h"

#include "core/format.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <string>
#include <utility>

#include "automode/fsm_string.h"
#include "core/error.h"

namespace habanero::automode {
namespace {

using core::UsageError;

std::string number(double v, bool force_decimal) { return core::shortest_fixed(v, force_decimal); }

std::string value_text(const ParamDef& def, double v) {
  switch (def.type) {
    case ParamType::kInteger:
      return number(v, false);
    case ParamType::kReal:
      return number(v, true);
    case ParamType::kCategorical:
      return number(v, def.real_labels);
  }
  return number(v, false);
}

double round_to_digits(double v, int digits) {
  const double scale = std::pow(10.0, digits);
  return std::round(v * scale) / scale;
}

[[noreturn]] void fail_param(const ParamDef& def, const std::string& rule) {
  throw UsageError("parameter space: " + def.name + ": " + rule);
}

}  // namespace

ParamSpace::ParamSpace(std::vector<ParamDef> params) : params_(std::move(params)) {
  for (int i = 0; i < size(); ++i) {
    const ParamDef& def = params_[i];
    if (def.name.empty())
      throw UsageError("parameter space: parameter " + std::to_string(i) + " has no name");
    for (int j = 0; j < i; ++j) {
      if (params_[j].name == def.name) fail_param(def, "defined twice");
    }
    const ParamCondition& c = def.condition;
    if (c.kind != ParamCondition::Kind::kAlways) {
      if (c.param < 0 || c.param >= i) {
        fail_param(def, "its condition refers to parameter " + std::to_string(c.param) +
                            ", which is not an earlier parameter");
      }
      if (c.kind == ParamCondition::Kind::kIn && c.values.empty()) {
        fail_param(def, "its condition lists no values");
      }
    }
    if (def.type == ParamType::kCategorical) {
      if (def.values.empty()) fail_param(def, "categorical without values");
      continue;
    }
    for (const ParamBound* bound : {&def.lower, &def.upper}) {
      if (bound->param < 0) continue;
      if (bound->param >= i) {
        fail_param(def, "its domain depends on parameter " + std::to_string(bound->param) +
                            ", which is not an earlier parameter");
      }
      const ParamDef& on = params_[bound->param];
      // One level of dependency keeps nominal_range() exact and irace's model simple.
      if (on.type != ParamType::kInteger || on.is_dependent()) {
        fail_param(def, "its domain depends on " + on.name +
                            ", which is not an integer with a constant domain");
      }
    }
    if (!def.is_dependent() && def.lower.constant > def.upper.constant) {
      fail_param(def, "empty domain [" + number(def.lower.constant, false) + ", " +
                          number(def.upper.constant, false) + "]");
    }
    if (def.type == ParamType::kReal && (def.digits < 0 || def.digits > 15)) {
      fail_param(def, "digits = " + std::to_string(def.digits) + " out of range 0..15");
    }
  }
}

int ParamSpace::variable_count() const {
  return static_cast<int>(std::count_if(params_.begin(), params_.end(),
                                        [](const ParamDef& d) { return !d.is_fixed(); }));
}

int ParamSpace::index(std::string_view name) const {
  for (int i = 0; i < size(); ++i) {
    if (params_[i].name == name) return i;
  }
  throw UsageError("parameter space: no parameter named '" + std::string(name) + "'");
}

bool ParamSpace::condition_holds(const ParamCondition& condition,
                                 const Configuration& config) const {
  if (condition.kind == ParamCondition::Kind::kAlways) return true;
  const std::optional<double>& v = config.values[condition.param];
  if (!v) return false;
  switch (condition.kind) {
    case ParamCondition::Kind::kAlways:
      return true;
    case ParamCondition::Kind::kGreaterThan:
      return *v > condition.threshold;
    case ParamCondition::Kind::kIn:
      return std::find(condition.values.begin(), condition.values.end(), *v) !=
             condition.values.end();
    case ParamCondition::Kind::kActive:
      return true;
  }
  return false;
}

bool ParamSpace::active(int param, const Configuration& config) const {
  const ParamDef& def = params_[param];
  if (!condition_holds(def.condition, config)) return false;
  // irace: a domain that depends on an inactive parameter disables the parameter.
  for (const ParamBound* bound : {&def.lower, &def.upper}) {
    if (def.is_numeric() && bound->param >= 0 && !config.values[bound->param]) return false;
  }
  return true;
}

double ParamSpace::bound_value(const ParamBound& bound, const Configuration& config) const {
  if (bound.param < 0) return bound.constant;
  return *config.values[bound.param] + bound.offset;
}

std::pair<double, double> ParamSpace::domain(int param, const Configuration& config) const {
  const ParamDef& def = params_[param];
  double lower = bound_value(def.lower, config);
  double upper = bound_value(def.upper, config);
  if (def.type == ParamType::kInteger) {
    lower = std::trunc(lower);
    upper = std::trunc(upper);
  }
  return {lower, upper};
}

double ParamSpace::nominal_range(int param) const {
  const ParamDef& def = params_[param];
  if (!def.is_numeric()) return 0.0;
  const auto widest = [&](const ParamBound& b, bool want_max) {
    if (b.param < 0) return b.constant;
    const ParamDef& on = params_[b.param];
    return (want_max ? on.upper.constant : on.lower.constant) + b.offset;
  };
  return std::max(0.0, widest(def.upper, true) - widest(def.lower, false));
}

Configuration ParamSpace::sample_uniform(core::RandomStream& random) const {
  Configuration config;
  config.values.assign(params_.size(), std::nullopt);
  for (int i = 0; i < size(); ++i) {
    if (!active(i, config)) continue;
    const ParamDef& def = params_[i];
    if (def.is_fixed()) {
      config.values[i] = def.values.front();
      continue;
    }
    switch (def.type) {
      case ParamType::kCategorical:
        config.values[i] = def.values[random.below(def.values.size())];
        break;
      case ParamType::kInteger: {
        const auto [lower, upper] = domain(i, config);
        const auto width = static_cast<std::uint64_t>(upper - lower) + 1;
        config.values[i] = lower + static_cast<double>(random.below(width));
        break;
      }
      case ParamType::kReal: {
        const auto [lower, upper] = domain(i, config);
        const double x = round_to_digits(random.uniform(lower, upper), def.digits);
        config.values[i] = std::clamp(x, lower, upper);
        break;
      }
    }
  }
  return config;
}

void ParamSpace::validate(const Configuration& config) const {
  if (config.values.size() != params_.size()) {
    throw UsageError("configuration has " + std::to_string(config.values.size()) +
                     " values, the parameter space " + std::to_string(params_.size()));
  }
  for (int i = 0; i < size(); ++i) {
    const ParamDef& def = params_[i];
    const std::optional<double>& v = config.values[i];
    const bool is_active = active(i, config);
    if (!is_active) {
      if (v) {
        throw UsageError("configuration: " + def.name + " = " + value_text(def, *v) +
                         " is set but inactive (its condition is false)");
      }
      continue;
    }
    if (!v) throw UsageError("configuration: " + def.name + " is active but has no value");
    if (def.type == ParamType::kCategorical) {
      if (std::find(def.values.begin(), def.values.end(), *v) == def.values.end()) {
        throw UsageError("configuration: " + def.name + " = " + value_text(def, *v) +
                         " is not one of its values");
      }
      continue;
    }
    const auto [lower, upper] = domain(i, config);
    if (!(*v >= lower && *v <= upper)) {
      throw UsageError("configuration: " + def.name + " = " + value_text(def, *v) +
                       " out of range [" + number(lower, false) + ", " + number(upper, false) +
                       "]");
    }
    if (def.type == ParamType::kInteger && *v != std::trunc(*v)) {
      throw UsageError("configuration: " + def.name + " = " + value_text(def, *v) +
                       " is not an integer");
    }
  }
}

std::string ParamSpace::describe(const Configuration& config) const {
  std::string text;
  for (int i = 0; i < size() && i < static_cast<int>(config.values.size()); ++i) {
    if (!config.values[i]) continue;
    if (!text.empty()) text += ' ';
    text += params_[i].name + "=" + value_text(params_[i], *config.values[i]);
  }
  return text;
}

std::string ParamSpace::command_line(const Configuration& config) const {
  std::string text;
  for (int i = 0; i < size() && i < static_cast<int>(config.values.size()); ++i) {
    if (!config.values[i]) continue;
    if (!text.empty()) text += ' ';
    text += params_[i].command_switch + value_text(params_[i], *config.values[i]);
  }
  return text;
}

// -------------------------------------------------------------------------------------------
// The Habanero grammar.

ParamSpace habanero_param_space() {
  std::vector<ParamDef> p;
  const auto add = [&p](ParamDef def) {
    p.push_back(std::move(def));
    return static_cast<int>(p.size()) - 1;
  };
  const auto integer = [](std::string name, std::string sw, ParamBound lo, ParamBound hi,
                          ParamCondition cond) {
    ParamDef d;
    d.name = std::move(name);
    d.command_switch = std::move(sw);
    d.type = ParamType::kInteger;
    d.lower = lo;
    d.upper = hi;
    d.condition = std::move(cond);
    return d;
  };
  const auto categorical = [](std::string name, std::string sw, std::vector<double> values,
                              ParamCondition cond) {
    ParamDef d;
    d.name = std::move(name);
    d.command_switch = std::move(sw);
    d.type = ParamType::kCategorical;
    d.values = std::move(values);
    d.condition = std::move(cond);
    return d;
  };

  const int num_states = add(integer("NumStates", "--nstates ", ParamBound::fixed(1),
                                     ParamBound::fixed(kMaxStates), ParamCondition::always()));
  for (int i = 0; i < kMaxStates; ++i) {
    const std::string si = std::to_string(i);
    const int s = add(categorical("S" + si, "--s" + si + " ", {0, 1, 2, 3, 4, 5, 6},
                                  ParamCondition::greater_than(num_states, i)));
    add(integer("RWM" + si, "--rwm" + si + " ", ParamBound::fixed(1), ParamBound::fixed(100),
                ParamCondition::in(s, {0})));
    add(categorical("FOV" + si, "--fov" + si + " ", {0, 1}, ParamCondition::in(s, {2, 3, 5, 6})));
    ParamDef vel =
        categorical("VEL" + si, "--vel" + si + " ", {1.0}, ParamCondition::in(s, {2, 3, 5, 6}));
    vel.real_labels = true;
    add(std::move(vel));
    add(categorical("CLR" + si, "--clr" + si + " ", {2, 3}, ParamCondition::in(s, {2, 3})));
    add(categorical("PHE" + si, "--phe" + si + " ", {0, 1, 2}, ParamCondition::active(s)));
    // NumStates > max(1, i): a one-state machine has no transitions.
    const int connections =
        add(integer("NumConnections" + si, "--n" + si + " ", ParamBound::fixed(1),
                    ParamBound::fixed(kMaxTransitionsPerState),
                    ParamCondition::greater_than(num_states, std::max(1, i))));
    for (int j = 0; j < kMaxTransitionsPerState; ++j) {
      const std::string ij = si + "x" + std::to_string(j);
      add(integer("N" + ij, "--n" + ij + " ", ParamBound::fixed(0),
                  ParamBound::of(num_states, -2.0), ParamCondition::greater_than(connections, j)));
      const int c = add(categorical("C" + ij, "--c" + ij + " ", {0, 1, 2, 3, 4, 5, 6},
                                    ParamCondition::greater_than(connections, j)));
      ParamDef prob;
      prob.name = "P" + ij;
      prob.command_switch = "--p" + ij + " ";
      prob.type = ParamType::kReal;
      prob.lower = ParamBound::fixed(0.0);
      prob.upper = ParamBound::fixed(1.0);
      prob.condition = ParamCondition::active(c);
      add(std::move(prob));
      add(categorical("F" + ij, "--f" + ij + " ", {0, 1}, ParamCondition::in(c, {5, 6})));
      add(categorical("L" + ij, "--l" + ij + " ", {2, 3}, ParamCondition::in(c, {5})));
    }
  }
  return ParamSpace(std::move(p));
}

namespace {

// Indices of the Habanero parameters in a space, found by name so that a space that is not the
// grammar is rejected with the missing name rather than misread.
struct HabaneroIndices {
  struct Transition {
    int destination, condition, probability, fov, colour;
  };
  struct State {
    int behaviour, random_walk, fov, velocity, colour, trail, connections;
    Transition transitions[kMaxTransitionsPerState];
  };
  int num_states;
  State states[kMaxStates];

  explicit HabaneroIndices(const ParamSpace& space) {
    num_states = space.index("NumStates");
    for (int i = 0; i < kMaxStates; ++i) {
      const std::string si = std::to_string(i);
      State& s = states[i];
      s.behaviour = space.index("S" + si);
      s.random_walk = space.index("RWM" + si);
      s.fov = space.index("FOV" + si);
      s.velocity = space.index("VEL" + si);
      s.colour = space.index("CLR" + si);
      s.trail = space.index("PHE" + si);
      s.connections = space.index("NumConnections" + si);
      for (int j = 0; j < kMaxTransitionsPerState; ++j) {
        const std::string ij = si + "x" + std::to_string(j);
        Transition& t = s.transitions[j];
        t.destination = space.index("N" + ij);
        t.condition = space.index("C" + ij);
        t.probability = space.index("P" + ij);
        t.fov = space.index("F" + ij);
        t.colour = space.index("L" + ij);
      }
    }
  }
};

int as_int(const std::optional<double>& v) { return static_cast<int>(*v); }

}  // namespace

FsmSpec to_fsm_spec(const ParamSpace& space, const Configuration& config) {
  const HabaneroIndices ix(space);
  space.validate(config);
  FsmSpec spec;
  const int n = as_int(config.values[ix.num_states]);
  spec.states.resize(n);
  for (int i = 0; i < n; ++i) {
    const HabaneroIndices::State& s = ix.states[i];
    BehaviourSpec& b = spec.states[i].behaviour;
    b.id = static_cast<BehaviourId>(as_int(config.values[s.behaviour]));
    if (config.values[s.random_walk]) b.random_walk = as_int(config.values[s.random_walk]);
    if (config.values[s.colour]) {
      b.colour = static_cast<TargetColour>(as_int(config.values[s.colour]));
    }
    if (config.values[s.fov]) b.fov = static_cast<FieldOfView>(as_int(config.values[s.fov]));
    if (config.values[s.velocity]) b.velocity = *config.values[s.velocity];
    b.trail = static_cast<PheromoneTrail>(as_int(config.values[s.trail]));
    if (!config.values[s.connections]) continue;
    const int k = as_int(config.values[s.connections]);
    for (int j = 0; j < k; ++j) {
      const HabaneroIndices::Transition& t = s.transitions[j];
      TransitionSpec transition;
      const int d = as_int(config.values[t.destination]);
      transition.destination = d >= i ? d + 1 : d;
      ConditionSpec& c = transition.condition;
      c.id = static_cast<ConditionId>(as_int(config.values[t.condition]));
      c.probability = *config.values[t.probability];
      if (config.values[t.colour])
        c.colour = static_cast<TargetColour>(as_int(config.values[t.colour]));
      if (config.values[t.fov]) c.fov = static_cast<FieldOfView>(as_int(config.values[t.fov]));
      spec.states[i].transitions.push_back(transition);
    }
  }
  validate(spec);
  return spec;
}

std::string to_fsm_string(const ParamSpace& space, const Configuration& config) {
  return to_fsm_string(to_fsm_spec(space, config));
}

Configuration from_fsm_spec(const ParamSpace& space, const FsmSpec& spec) {
  validate(spec);
  const HabaneroIndices ix(space);
  Configuration config;
  config.values.assign(space.params().size(), std::nullopt);
  const int n = static_cast<int>(spec.states.size());
  config.values[ix.num_states] = n;
  for (int i = 0; i < n; ++i) {
    const HabaneroIndices::State& s = ix.states[i];
    const BehaviourSpec& b = spec.states[i].behaviour;
    config.values[s.behaviour] = static_cast<int>(b.id);
    if (behaviour_uses_rwm(b.id)) config.values[s.random_walk] = b.random_walk;
    if (behaviour_uses_colour(b.id)) config.values[s.colour] = static_cast<int>(b.colour);
    if (behaviour_uses_fov(b.id)) {
      config.values[s.fov] = static_cast<int>(b.fov);
      const ParamDef& vel = space.param(s.velocity);
      if (std::find(vel.values.begin(), vel.values.end(), b.velocity) == vel.values.end()) {
        throw UsageError("FSM spec: states[" + std::to_string(i) +
                         "].behaviour.velocity = " + number(b.velocity, true) +
                         " cannot be expressed in the parameter " + "space, which fixes " +
                         vel.name + " to " + number(vel.values.front(), true));
      }
      config.values[s.velocity] = b.velocity;
    }
    config.values[s.trail] = static_cast<int>(b.trail);
    const std::vector<TransitionSpec>& transitions = spec.states[i].transitions;
    if (n > 1) config.values[s.connections] = static_cast<int>(transitions.size());
    for (std::size_t j = 0; j < transitions.size(); ++j) {
      const HabaneroIndices::Transition& t = s.transitions[j];
      const TransitionSpec& transition = transitions[j];
      const int dest = transition.destination;
      config.values[t.destination] = dest > i ? dest - 1 : dest;
      const ConditionSpec& c = transition.condition;
      config.values[t.condition] = static_cast<int>(c.id);
      config.values[t.probability] = c.probability;
      if (condition_uses_colour(c.id)) config.values[t.colour] = static_cast<int>(c.colour);
      if (condition_uses_fov(c.id)) config.values[t.fov] = static_cast<int>(c.fov);
    }
  }
  space.validate(config);
  return config;
}

}  // namespace habanero::automode
