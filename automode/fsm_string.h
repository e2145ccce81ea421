#pragma once
// The AutoMoDe FSM command line (docs/fsm.md), read and written.
//
// Reading accepts what the original AutoMoDe builder (AutoMoDeFsmBuilder) accepts, with the same
// meaning, and is strict where the original would misread a string or crash on it (it reads
// with atoi/strtod and reports "Error while parsing." with no position): every rule broken is an
// FsmError whose message names the offending token, where it is and the rule, e.g.
//   FSM string, token 11 ('--n0x0' at character 46): destination 3 out of range: state 0 of 3
//   can go to 0..1
// (the example of docs/fsm.md with "--n0x0 3"). A value error names its key's token.
// Token indices and character positions are 1-based (the first character of the string is
// character 1), like compiler columns. For the argv form the position is the argument
// (1-based index into the vector) and, when that argument holds several tokens because a shell
// quoted them together, the character within it. docs/fsm.md describes the format for users.
//
// What the original reads, and so is read here:
// - A state of a multi-state machine without --n<i>, or with --n<i> 0, has no outgoing
//   transition (absorbing). It is written back without --n<i>. "--n0 0" in a one-state machine
//   is accepted too.
// - Parameters a module does not use (--rwm1 for a Stop state, --l0x0 for condition 6, and
//   --att<i>, --rep<i>, --cle<i>, --w<i>x<j>, which the original builder looks for although no
//   Habanero module reads them) are ignored, each with a warning, as the original ignores them.
//   FsmParseOptions::allow_extra_parameters = false rejects them instead. They must still be
//   well formed, in range, unique and belong to an existing state and transition.
// - The original finds state i's keys only between --s<i> and --s<i+1>, and a transition's
//   condition keys only between its --n<i>x<j> and the next transition's: keys are read in any
//   order within those parts (--nstates anywhere), and a key outside its part, or states and
//   transitions out of ascending order, are refused with the part the key must be in. irace
//   writes the parameters of parameters.txt in order, state by state, which respects this.
//
// Where this reader is stricter than the original, deliberately (the original would read a
// different machine than the writer meant, or crash):
// - Values must be whole tokens of the right type and in range (atoi reads "2abc" as 2, strtod
//   reads "x" as 0; a behaviour id 7..11, TuttiFrutti's modules, is refused: they drive RGB LEDs
//   Habanero's robots do not have). --nstates is 1..4 and --n<i> 0..4, the Habanero grammar.
// - Keys of a state beyond --nstates, or of a transition beyond --n<i>, which the original
//   ignores, are refused; so are duplicated keys (the original takes the first) and unknown
//   keys (it ignores every token it does not look for).
// - --n<i> in a one-state machine with a count above 0 is refused (the original throws).
// - --vel<i> is optional and defaults to 1.0, the constant the original grammar fixes it to (the
//   original requires it), so strings from a grammar that drops constant parameters stay valid;
//   when given it must be in (0, 1]. It is always written.
// - Writing puts reals in the shortest text that reads back to the same double, in fixed
//   notation with at least one decimal ("1.0", "0.05"), so the example of docs/fsm.md is
//   canonical. Reading also accepts exponents ("5e-2") and integers ("1") for reals.
#include <string>
#include <string_view>
#include <vector>

#include "automode/fsm_spec.h"

namespace habanero::automode {

struct FsmParseOptions {
  /// Ignore (with a warning) behaviour and condition parameters the module does not use, as the
  /// original does; false rejects the string instead. Such keys must still be well formed, in
  /// range, unique and belong to an existing state and transition.
  bool allow_extra_parameters = true;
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
/// fov, vel, phe, those it uses), --n<i> (absent for a state without transitions), then per
/// transition --n<i>x<j>, --c<i>x<j>, p, l, f. The original AutoMoDe reads it.
/// Tokens are separated by one space. Throws FsmError if the spec is invalid (see validate).
std::string to_fsm_string(const FsmSpec& spec);

}  // namespace habanero::automode
