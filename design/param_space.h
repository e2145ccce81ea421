#pragma once
// A configuration space in the sense of irace's parameter files: named parameters with a
// command-line switch, a type (integer, real, categorical), a domain and an activation condition,
// held as data so that the same Iterated F-race can tune the Habanero grammar (docs/original.md §4)
// or a small synthetic space in a test.
//
// Conditions and dependent domains are small expression structures over earlier parameters,
// never strings to evaluate: a parameter may only refer to parameters listed before it, so the
// list order is a dependency order and sampling in that order is always possible (irace sorts
// its parameters the same way before sampling).
//
// A configuration holds one optional value per parameter: empty exactly when the parameter is
// inactive (irace's NA). Categorical values are the numbers of the grammar (S0 = 5 means
// behaviour 5), not indices into the domain.
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "automode/fsm_spec.h"
#include "core/random.h"

namespace habanero::automode {

enum class ParamType { kInteger, kReal, kCategorical };

/// One end of a numeric domain: `constant`, or (when `param` >= 0) the value of that earlier
/// integer parameter plus `offset`, e.g. N{i}x{j} ≤ NumStates − 2.
struct ParamBound {
  double constant = 0.0;
  int param = -1;
  double offset = 0.0;

  static ParamBound fixed(double value) { return {value, -1, 0.0}; }
  static ParamBound of(int param_index, double plus) { return {0.0, param_index, plus}; }
};

/// When a parameter is active. A condition on an inactive parameter is false, as irace's R
/// expressions are on NA.
struct ParamCondition {
  enum class Kind {
    kAlways,       ///< unconditional
    kGreaterThan,  ///< value(param) > threshold
    kIn,           ///< value(param) ∈ values
    kActive,       ///< param is active
  };
  Kind kind = Kind::kAlways;
  int param = -1;
  double threshold = 0.0;
  std::vector<double> values;

  static ParamCondition always() { return {}; }
  static ParamCondition greater_than(int p, double t) { return {Kind::kGreaterThan, p, t, {}}; }
  static ParamCondition in(int p, std::vector<double> v) {
    return {Kind::kIn, p, 0.0, std::move(v)};
  }
  static ParamCondition active(int p) { return {Kind::kActive, p, 0.0, {}}; }
};

struct ParamDef {
  std::string name;            ///< irace name, e.g. "N0x1"
  std::string command_switch;  ///< e.g. "--n0x1 "
  ParamType type = ParamType::kCategorical;
  /// Integer and real domains, both ends included (irace's (a, b) means [a, b]).
  ParamBound lower;
  ParamBound upper;
  /// Categorical domain, in the grammar's order. A single value makes the parameter constant
  /// (irace's "fixed" parameters, e.g. VEL{i} c (1.0)): it is set whenever active and is not
  /// counted among the tuned parameters.
  std::vector<double> values;
  /// Reals are sampled with this many decimals (irace's `digits`, default 4).
  int digits = 4;
  /// Categorical values written as reals on the command line ("1.0", not "1"), as the grammar
  /// spells them.
  bool real_labels = false;
  ParamCondition condition;

  bool is_fixed() const { return type == ParamType::kCategorical && values.size() == 1; }
  bool is_numeric() const { return type != ParamType::kCategorical; }
  bool is_dependent() const { return lower.param >= 0 || upper.param >= 0; }
};

struct Configuration {
  /// One per parameter of the space; empty when inactive.
  std::vector<std::optional<double>> values;

  friend bool operator==(const Configuration&, const Configuration&) = default;
};

class ParamSpace {
 public:
  /// Throws core::UsageError naming the parameter and the rule when a definition is unusable:
  /// duplicate name, a condition or bound referring to a later (or non-existent) parameter, a
  /// bound referring to a non-integer or dependent parameter, an empty or inverted domain.
  explicit ParamSpace(std::vector<ParamDef> params);

  const std::vector<ParamDef>& params() const { return params_; }
  const ParamDef& param(int index) const { return params_[index]; }
  int size() const { return static_cast<int>(params_.size()); }
  /// Parameters that are tuned (not fixed): irace's nbVariable, N_param of docs/original.md §7.
  int variable_count() const;
  /// Index of a parameter by name; throws core::UsageError if there is none.
  int index(std::string_view name) const;

  /// Whether `param` is active in `config`: its condition holds on the values of the earlier
  /// parameters, and the parameters its domain depends on are active. Only earlier parameters
  /// are read, so this works on a configuration being filled in order.
  bool active(int param, const Configuration& config) const;
  /// [lower, upper] of a numeric parameter for this configuration (dependent ends evaluated).
  /// Integer ends are truncated towards zero, as irace does for dependent integer domains.
  std::pair<double, double> domain(int param, const Configuration& config) const;
  /// Upper minus lower over every configuration: the constant width, or for a dependent
  /// domain the widest it can be. Used to normalise distances between configurations.
  double nominal_range(int param) const;

  /// Uniform sampling as irace's first iteration does it: parameters in order, inactive ones
  /// left empty, integers uniform over their (possibly dependent) domain, reals uniform and
  /// rounded to `digits` decimals, categoricals uniform over their values.
  Configuration sample_uniform(core::RandomStream& random) const;

  /// Throws core::UsageError naming the first parameter that is set while inactive, missing
  /// while active, out of its domain, not an integer, or not one of its categorical values.
  void validate(const Configuration& config) const;

  /// "NumStates=2 S0=0 RWM0=17 ..." over the active parameters, for messages and reports.
  std::string describe(const Configuration& config) const;
  /// The irace command line of a configuration: switch and value of every active parameter,
  /// in parameter order, e.g. "--nstates 2 --s0 0 --rwm0 17 ...".
  std::string command_line(const Configuration& config) const;

 private:
  bool condition_holds(const ParamCondition& condition, const Configuration& config) const;
  double bound_value(const ParamBound& bound, const Configuration& config) const;

  std::vector<ParamDef> params_;
};

/// The Habanero grammar of docs/original.md §4: NumStates, then per state i = 0..3 S{i}, RWM{i},
/// FOV{i}, VEL{i}, CLR{i}, PHE{i}, NumConnections{i}, and per transition j = 0..3 N{i}x{j},
/// C{i}x{j}, P{i}x{j}, F{i}x{j}, L{i}x{j}: 109 parameters, of which the 4 VEL{i} are constant
/// (1.0) and 105 are tuned. N{i}x{j} has the dependent domain (0, NumStates − 2).
ParamSpace habanero_param_space();

/// The machine a configuration of habanero_param_space() describes. N{i}x{j} = D, an index
/// among the other states, becomes the absolute destination D + 1 if D >= i, else D
/// (docs/original.md §3). Throws core::UsageError if the configuration is not valid in `space` or
/// the space is not the Habanero grammar.
FsmSpec to_fsm_spec(const ParamSpace& space, const Configuration& config);

/// to_fsm_string(to_fsm_spec(...)): the canonical FSM command line (fsm_string.h).
std::string to_fsm_string(const ParamSpace& space, const Configuration& config);

/// The configuration describing `spec` (the inverse of to_fsm_spec). Throws FsmError if the
/// spec is invalid, and core::UsageError if it uses what the grammar cannot express: a
/// velocity other than the constant 1.0.
Configuration from_fsm_spec(const ParamSpace& space, const FsmSpec& spec);

}  // namespace habanero::automode
