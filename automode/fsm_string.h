#pragma once
// The AutoMoDe FSM command line (reference.md §3), read and written.
//
// Reading accepts the canonical order and the order-insensitive form irace produces (keys of
// different states interleaved), as long as every key appears once. It is strict where the
// original parser (atoi/strtod, "Error while parsing.") was not: every rule broken is an
// FsmError whose message names the offending token, where it is and the rule, e.g.
//   FSM string, token 11 ('--n0x0' at character 46): destination 3 out of range: state 0 of 3
//   can go to 0..1
// (the example of reference.md §3 with "--n0x0 3"). A value error names its key's token.
// Token indices and character positions are 1-based (the first character of the string is
// character 1), like compiler columns. For the argv form the position is the argument
// (1-based index into the vector) and, when that argument holds several tokens because a shell
// quoted them together, the character within it.
//
// Decisions where the grammar leaves room (pinned by tests/automode/test_fsm_string.cpp):
// - A parameter the state's behaviour or the transition's condition does not use (--rwm1 for a
//   Stop state, --l0x0 for condition 6) is rejected: irace never produces one, so it signals a
//   string written by hand for another behaviour. FsmParseOptions::allow_extra_parameters
//   ignores them instead, as the original AutoMoDe did, and reports each one as a warning.
// - --n<i> (and any transition key) in a 1-state machine is always rejected: the grammar gives
//   such a machine no transitions, and every destination index would be out of range anyway.
// - --vel<i> is optional and defaults to 1.0, the constant the original grammar fixes it to, so
//   strings from a grammar that drops constant parameters stay valid; when given it must be in
//   (0, 1]. It is always written.
// - Writing puts reals in the shortest text that reads back to the same double, in fixed
//   notation with at least one decimal ("1.0", "0.05"), so the example of reference.md §3 is
//   canonical. Reading also accepts exponents ("5e-2") and integers ("1") for reals.
#include <string>
#include <string_view>
#include <vector>

#include "automode/fsm_spec.h"

namespace habanero::automode {

struct FsmParseOptions {
  /// Ignore (with a warning) behaviour and condition parameters the module does not use,
  /// instead of rejecting the string. Such keys must still be well formed, in range, unique and
  /// belong to an existing state and transition.
  bool allow_extra_parameters = false;
};

/// Parses whitespace-separated tokens. Throws FsmError. If `warnings` is given, appends one
/// message per ignored parameter (only with allow_extra_parameters).
FsmSpec parse_fsm(std::string_view text, const FsmParseOptions& options = {},
                  std::vector<std::string>* warnings = nullptr);

/// The same format given as separate argv tokens, as irace passes them; an argument may hold
/// several whitespace-separated tokens (a quoted string). Throws FsmError.
FsmSpec parse_fsm(const std::vector<std::string>& argv_tokens, const FsmParseOptions& options = {},
                  std::vector<std::string>* warnings = nullptr);

/// The canonical string: --nstates, then per state --s<i>, its behaviour parameters (rwm, clr,
/// fov, vel, phe, those it uses), --n<i>, then per transition --n<i>x<j>, --c<i>x<j>, p, l, f.
/// Tokens are separated by one space. Throws FsmError if the spec is invalid (see validate).
std::string to_fsm_string(const FsmSpec& spec);

}  // namespace habanero::automode
