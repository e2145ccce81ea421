#include "automode/fsm_string.h"

#include "core/format.h"

#include <algorithm>
#include <array>
#include <charconv>
#include <climits>
#include <cmath>
#include <map>
#include <optional>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

namespace habanero::automode {
namespace {

// ---------------------------------------------------------------------------------------------
// Tokens and where they came from.

struct Token {
  std::string_view text;
  int index = 0;     // 1-based among all tokens
  int argument = 0;  // 1-based argv index; 0 when parsing a single string
  int column = 0;    // 1-based character within the string or the argument
  bool whole_argument = false;
};

bool is_space(char c) {
  return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\f' || c == '\v';
}

void tokenize(std::string_view text, int argument, std::vector<Token>& out) {
  std::size_t i = 0;
  while (i < text.size()) {
    while (i < text.size() && is_space(text[i])) ++i;
    if (i == text.size()) break;
    const std::size_t start = i;
    while (i < text.size() && !is_space(text[i])) ++i;
    Token t;
    t.text = text.substr(start, i - start);
    t.index = static_cast<int>(out.size()) + 1;
    t.argument = argument;
    t.column = static_cast<int>(start) + 1;
    t.whole_argument = t.text.size() == text.size();
    out.push_back(t);
  }
}

// A key is anything starting with "--": values never do (negative numbers have one dash), so
// "--nstates --s0 0" is a key without a value, not nstates = "--s0".
bool looks_like_key(std::string_view text) { return text.size() >= 2 && text.substr(0, 2) == "--"; }

// ---------------------------------------------------------------------------------------------
// Keys.

enum class Kind {
  kNumStates,       // --nstates
  kBehaviour,       // --s<i>
  kRandomWalk,      // --rwm<i>
  kColour,          // --clr<i>
  kFov,             // --fov<i>
  kVelocity,        // --vel<i>
  kTrail,           // --phe<i>
  kNumTransitions,  // --n<i>
  kDestination,     // --n<i>x<j>
  kCondition,       // --c<i>x<j>
  kProbability,     // --p<i>x<j>
  kTargetColour,    // --l<i>x<j>
  kConditionFov,    // --f<i>x<j>
  // Parameters the original builder reads for modules Habanero does not have (AutoMoDe
  // `HandleState`/`HandleTransition` look for att, rep, cle and w too): accepted, always extra.
  kAttraction,      // --att<i>
  kRepulsion,       // --rep<i>
  kColourEmitter,   // --cle<i>
  kNeighbourWeight, // --w<i>x<j>
};

struct Key {
  Kind kind = Kind::kNumStates;
  int state = 0;
  int transition = 0;
  auto operator<=>(const Key&) const = default;
};

bool is_transition_kind(Kind k) {
  return k == Kind::kDestination || k == Kind::kCondition || k == Kind::kProbability ||
         k == Kind::kTargetColour || k == Kind::kConditionFov || k == Kind::kNeighbourWeight;
}

// Keys no Habanero module reads: always an extra parameter.
bool is_foreign_kind(Kind k) {
  return k == Kind::kAttraction || k == Kind::kRepulsion || k == Kind::kColourEmitter ||
         k == Kind::kNeighbourWeight;
}

bool is_real_kind(Kind k) {
  return k == Kind::kVelocity || k == Kind::kProbability || is_foreign_kind(k);
}

struct KeyName {
  std::string_view prefix;
  Kind kind;
  bool per_transition;
};

// "n" appears twice: --n<i> counts transitions, --n<i>x<j> is a destination.
constexpr std::array<KeyName, 16> kKeyNames{{
    {"s", Kind::kBehaviour, false},
    {"rwm", Kind::kRandomWalk, false},
    {"clr", Kind::kColour, false},
    {"fov", Kind::kFov, false},
    {"vel", Kind::kVelocity, false},
    {"phe", Kind::kTrail, false},
    {"n", Kind::kNumTransitions, false},
    {"n", Kind::kDestination, true},
    {"c", Kind::kCondition, true},
    {"p", Kind::kProbability, true},
    {"l", Kind::kTargetColour, true},
    {"f", Kind::kConditionFov, true},
    {"att", Kind::kAttraction, false},
    {"rep", Kind::kRepulsion, false},
    {"cle", Kind::kColourEmitter, false},
    {"w", Kind::kNeighbourWeight, true},
}};

std::string_view prefix_of(Kind kind) {
  if (kind == Kind::kNumStates) return "nstates";
  for (const KeyName& k : kKeyNames) {
    if (k.kind == kind) return k.prefix;
  }
  return "?";
}

std::string spell(const Key& key) {
  std::string s = "--";
  s += prefix_of(key.kind);
  if (key.kind == Kind::kNumStates) return s;
  s += std::to_string(key.state);
  if (is_transition_kind(key.kind)) s += "x" + std::to_string(key.transition);
  return s;
}

// A decimal index without sign or leading zeros (so that "--s01" cannot alias "--s1"); at most
// 6 digits, far beyond any valid index, so that the value fits an int.
std::optional<int> read_index(std::string_view& rest) {
  std::size_t n = 0;
  while (n < rest.size() && rest[n] >= '0' && rest[n] <= '9') ++n;
  if (n == 0 || n > 6 || (n > 1 && rest[0] == '0')) return std::nullopt;
  int value = 0;
  for (std::size_t i = 0; i < n; ++i) value = value * 10 + (rest[i] - '0');
  rest.remove_prefix(n);
  return value;
}

std::optional<Key> parse_key(std::string_view text) {
  if (!looks_like_key(text)) return std::nullopt;
  std::string_view rest = text.substr(2);
  if (rest == "nstates") return Key{Kind::kNumStates, 0, 0};
  std::size_t letters = 0;
  while (letters < rest.size() && rest[letters] >= 'a' && rest[letters] <= 'z') ++letters;
  const std::string_view prefix = rest.substr(0, letters);
  rest.remove_prefix(letters);
  const std::optional<int> state = read_index(rest);
  if (!state) return std::nullopt;
  std::optional<int> transition;
  if (!rest.empty()) {
    if (rest[0] != 'x') return std::nullopt;
    rest.remove_prefix(1);
    transition = read_index(rest);
    if (!transition || !rest.empty()) return std::nullopt;
  }
  for (const KeyName& k : kKeyNames) {
    if (k.prefix == prefix && k.per_transition == transition.has_value()) {
      return Key{k.kind, *state, transition.value_or(0)};
    }
  }
  return std::nullopt;
}

// ---------------------------------------------------------------------------------------------
// Number formatting: shortest text that reads back to the same double, fixed notation, at
// least one decimal so that reals look like reals ("1.0", as in the reference example).

std::string format_real(double v) { return core::shortest_fixed(v, true); }

// ---------------------------------------------------------------------------------------------
// The parser.

struct Entry {
  Key key;
  int key_token = 0;    // index into tokens_
  int value_token = 0;  // index into tokens_
  int integer = 0;      // integer kinds; saturated at INT_MIN/INT_MAX when too long
  double real = 0.0;    // real kinds
};

class Parser {
 public:
  Parser(std::vector<Token> tokens, bool argv_form, const FsmParseOptions& options,
         std::vector<std::string>* warnings)
      : tokens_(std::move(tokens)), argv_form_(argv_form), options_(options), warnings_(warnings) {}

  FsmSpec parse() {
    read_entries();
    return build();
  }

 private:
  std::string where(int token) const {
    const Token& t = tokens_[token];
    std::string shown(t.text);
    // A runaway token (a whole file pasted as one word) must not drown the message.
    if (shown.size() > 40) shown = shown.substr(0, 37) + "...";
    std::string s = argv_form_ ? "FSM arguments" : "FSM string";
    s += ", token " + std::to_string(t.index) + " ('" + shown + "'";
    if (!argv_form_) {
      s += " at character " + std::to_string(t.column) + ")";
    } else if (t.whole_argument) {
      s += ", argument " + std::to_string(t.argument) + ")";
    } else {
      s += " in argument " + std::to_string(t.argument) + " at character " +
           std::to_string(t.column) + ")";
    }
    return s;
  }

  [[noreturn]] void fail(int token, const std::string& rule) const {
    throw FsmError(where(token) + ": " + rule);
  }

  [[noreturn]] void fail_global(const std::string& rule) const {
    throw FsmError(std::string(argv_form_ ? "FSM arguments" : "FSM string") + ": " + rule);
  }

  // Pass 1, in token order: syntax of keys and values, uniqueness, ranges that do not depend on
  // other keys. Everything that depends on --nstates or --n<i> waits for pass 2, because irace
  // may give them after the keys they govern.
  void read_entries() {
    const int n = static_cast<int>(tokens_.size());
    // Text pasted from a document often carries non-breaking spaces, which do not separate
    // tokens: name them (and any other non-ASCII byte) rather than report an unknown key or a
    // bad number.
    for (int t = 0; t < n; ++t) {
      const std::string_view text = tokens_[t].text;
      if (const auto nbsp = text.find("\xC2\xA0"); nbsp != std::string_view::npos) {
        fail(t, "contains a non-breaking space (U+00A0) at byte " + std::to_string(nbsp + 1) +
                    " of the token: separate keys and values with plain spaces");
      }
      const auto ascii = [](char c) { return static_cast<unsigned char>(c) < 0x80; };
      if (const auto it = std::find_if_not(text.begin(), text.end(), ascii); it != text.end()) {
        fail(t, "contains a non-ASCII character at byte " +
                    std::to_string(it - text.begin() + 1) +
                    " of the token: FSM strings are plain ASCII");
      }
    }
    int i = 0;
    while (i < n) {
      const std::string_view text = tokens_[i].text;
      if (!looks_like_key(text)) {
        fail(i, "value without a key (keys start with --)");
      }
      const std::optional<Key> key = parse_key(text);
      if (!key) {
        fail(i,
             "unknown key (known: --nstates, --s<i>, --rwm<i>, --clr<i>, --fov<i>, --vel<i>, "
             "--phe<i>, --n<i>, --n<i>x<j>, --c<i>x<j>, --p<i>x<j>, --l<i>x<j>, --f<i>x<j>, "
             "and the ignored --att<i>, --rep<i>, --cle<i>, --w<i>x<j>; indices without "
             "leading zeros)");
      }
      if (i + 1 == n) fail(i, "key without a value at the end of the input");
      if (looks_like_key(tokens_[i + 1].text)) {
        fail(i, "key without a value: the next token '" + std::string(tokens_[i + 1].text) +
                    "' is a key");
      }
      if (const auto it = entries_.find(*key); it != entries_.end()) {
        fail(i, "duplicate key: already given as token " +
                    std::to_string(tokens_[it->second.key_token].index));
      }
      Entry e;
      e.key = *key;
      e.key_token = i;
      e.value_token = i + 1;
      read_value(e);
      entries_.emplace(*key, e);
      order_.push_back(*key);
      i += 2;
    }
  }

  void read_value(Entry& e) const {
    const std::string_view text = tokens_[e.value_token].text;
    const std::string shown(text);
    if (is_real_kind(e.key.kind)) {
      double v = 0.0;
      const auto r = std::from_chars(text.data(), text.data() + text.size(), v);
      if (r.ptr != text.data() + text.size() ||
          (r.ec != std::errc{} && r.ec != std::errc::result_out_of_range)) {
        fail(e.key_token, "value '" + shown + "' is not a real number");
      }
      if (r.ec == std::errc::result_out_of_range) {
        fail(e.key_token, "value '" + shown + "' is not representable as a double");
      }
      if (!std::isfinite(v)) {
        fail(e.key_token, "value '" + shown + "' is not a finite real number");
      }
      e.real = v + 0.0;  // turns -0.0 into +0.0, so a spec never holds a negative zero
      if (e.key.kind == Kind::kProbability && !(e.real >= 0.0 && e.real <= 1.0)) {
        fail(e.key_token, "p " + shown + " out of range [0, 1]");
      }
      if (e.key.kind == Kind::kVelocity && !(e.real > 0.0 && e.real <= 1.0)) {
        fail(e.key_token, "vel " + shown + " out of range (0, 1]");
      }
      return;
    }
    int v = 0;
    const auto r = std::from_chars(text.data(), text.data() + text.size(), v);
    if (r.ptr != text.data() + text.size() ||
        (r.ec != std::errc{} && r.ec != std::errc::result_out_of_range)) {
      fail(e.key_token, "value '" + shown + "' is not an integer");
    }
    // Too many digits for an int is still an integer, just out of every range: saturate so
    // that the range checks below and in pass 2 report it with its text.
    if (r.ec == std::errc::result_out_of_range) v = text[0] == '-' ? INT_MIN : INT_MAX;
    e.integer = v;
    const auto check = [&](std::string_view name, int lo, int hi, std::string_view note = "") {
      if (v < lo || v > hi) {
        fail(e.key_token, std::string(name) + " " + shown + " out of range " + std::to_string(lo) +
                              ".." + std::to_string(hi) + std::string(note));
      }
    };
    switch (e.key.kind) {
      case Kind::kNumStates:
        check("nstates", 1, kMaxStates);
        break;
      case Kind::kBehaviour:
        check("behaviour id", 0, 6);
        break;
      case Kind::kRandomWalk:
        check("rwm", 1, 100);
        break;
      case Kind::kColour:
        check("clr", 2, 3, " (2 green, 3 blue)");
        break;
      case Kind::kFov:
        check("fov", 0, 1);
        break;
      case Kind::kTrail:
        check("phe", 0, 2);
        break;
      case Kind::kNumTransitions:
        // 0, like a missing --n<i>, makes an absorbing state (the original reads both).
        check("transition count", 0, kMaxTransitionsPerState);
        break;
      case Kind::kDestination:
        break;  // its range depends on --nstates: pass 2
      case Kind::kCondition:
        check("condition id", 0, 6);
        break;
      case Kind::kTargetColour:
        check("l", 2, 3, " (2 green, 3 blue)");
        break;
      case Kind::kConditionFov:
        check("f", 0, 1);
        break;
      case Kind::kVelocity:
      case Kind::kProbability:
      case Kind::kAttraction:
      case Kind::kRepulsion:
      case Kind::kColourEmitter:
      case Kind::kNeighbourWeight:
        break;  // reals, handled above
    }
  }

  const Entry* find(Kind kind, int state = 0, int transition = 0) const {
    const auto it = entries_.find(Key{kind, state, transition});
    return it == entries_.end() ? nullptr : &it->second;
  }

  // An extra parameter: rejected, or ignored with a warning when the options allow it.
  void extra(const Entry& e, const std::string& rule) {
    if (!options_.allow_extra_parameters) fail(e.key_token, "extra parameter: " + rule);
    if (warnings_ != nullptr) {
      warnings_->push_back(where(e.key_token) + ": ignored extra parameter: " + rule);
    }
  }

  static std::string describe(BehaviourId id) {
    return "behaviour " + std::to_string(static_cast<int>(id)) + " (" +
           std::string(behaviour_name(id)) + ")";
  }

  static std::string describe(ConditionId id) {
    return "condition " + std::to_string(static_cast<int>(id)) + " (" +
           std::string(condition_name(id)) + ")";
  }

  static std::string transition_name(const Key& k) {
    return std::to_string(k.state) + "x" + std::to_string(k.transition);
  }

  // The original builder (AutoMoDe's AutoMoDeFsmBuilder) does not read keys by name over the
  // whole string: state i's keys are looked up only among the tokens from --s<i> up to
  // --s<i+1> (the last state's up to the end), and transition j's condition keys only from
  // --n<i>x<j> up to --n<i>x<j+1> (the last transition's up to the end of its state). A key
  // outside its part is not found there (the original then stops on "Missing Parameter") or is
  // found in another state's part, and parts out of order are undefined behaviour. So such a
  // string has no meaning the original would agree with: it is refused here, naming the key and
  // the part it must be in. --nstates may stand anywhere.
  void check_segments(int n, const std::vector<int>& counts) const {
    const int end = static_cast<int>(tokens_.size());
    std::vector<int> s_token(n), s_end(n);
    for (int i = 0; i < n; ++i) s_token[i] = find(Kind::kBehaviour, i)->key_token;
    for (int i = 1; i < n; ++i) {
      if (s_token[i] < s_token[i - 1]) {
        fail(s_token[i], "--s" + std::to_string(i) + " comes before --s" + std::to_string(i - 1) +
                             " (token " + std::to_string(tokens_[s_token[i - 1]].index) +
                             "): the original AutoMoDe reads the states in ascending order, each "
                             "from its --s<i> up to the next one");
      }
    }
    for (int i = 0; i < n; ++i) s_end[i] = i + 1 < n ? s_token[i + 1] : end;
    const auto part = [&](int from, int to) {
      return "tokens " + std::to_string(tokens_[from].index) + ".." +
             std::to_string(to == end ? tokens_.back().index : tokens_[to].index - 1);
    };
    for (const Key& k : order_) {
      if (k.kind == Kind::kNumStates) continue;
      const int t = entries_.at(k).key_token;
      const int i = k.state;
      if (t < s_token[i] || t >= s_end[i]) {
        const std::string si = std::to_string(i);
        fail(t, "outside state " + si + "'s part of the string (" + part(s_token[i], s_end[i]) +
                    ", from --s" + si + (i + 1 < n ? " up to --s" + std::to_string(i + 1) : " on") +
                    "): the original AutoMoDe reads a state's keys only there");
      }
    }
    for (int i = 0; i < n; ++i) {
      std::vector<int> d_token(counts[i]);
      for (int j = 0; j < counts[i]; ++j) d_token[j] = find(Kind::kDestination, i, j)->key_token;
      const std::string si = std::to_string(i);
      for (int j = 1; j < counts[i]; ++j) {
        if (d_token[j] < d_token[j - 1]) {
          fail(d_token[j], "--n" + si + "x" + std::to_string(j) + " comes before --n" + si + "x" +
                               std::to_string(j - 1) + " (token " +
                               std::to_string(tokens_[d_token[j - 1]].index) +
                               "): the original AutoMoDe reads a state's transitions in "
                               "ascending order, each from its --n<i>x<j> up to the next one");
        }
      }
      for (const Key& k : order_) {
        if (!is_transition_kind(k.kind) || k.kind == Kind::kDestination || k.state != i) continue;
        const int j = k.transition;
        const int from = d_token[j];
        const int to = j + 1 < counts[i] ? d_token[j + 1] : s_end[i];
        const int t = entries_.at(k).key_token;
        if (t < from || t >= to) {
          const std::string sij = si + "x" + std::to_string(j);
          fail(t, "outside transition " + sij + "'s part of the string (" + part(from, to) +
                      ", from --n" + sij + "): the original AutoMoDe reads a transition's "
                      "condition keys only there");
        }
      }
    }
  }

  // Pass 2: rules relating keys to each other, checked in an order where each check may rely on
  // the previous ones (a transition index is checked against an --n<i> known to exist).
  FsmSpec build() {
    const Entry* nstates = find(Kind::kNumStates);
    if (nstates == nullptr) fail_global("missing --nstates");
    const int n = nstates->integer;
    const std::string nstates_text = "--nstates " + std::to_string(n);

    for (const Key& k : order_) {
      if (k.kind != Kind::kNumStates && k.state >= n) {
        fail(entries_.at(k).key_token, "state index " + std::to_string(k.state) +
                                           " out of range: " + nstates_text + " gives states 0.." +
                                           std::to_string(n - 1));
      }
    }
    if (n == 1) {
      for (const Key& k : order_) {
        const Entry& e = entries_.at(k);
        // "--n0 0" says what the machine is anyway; the original accepts it.
        if ((k.kind == Kind::kNumTransitions && e.integer != 0) || is_transition_kind(k.kind)) {
          fail(e.key_token, "a 1-state machine (--nstates 1) has no transitions");
        }
      }
    }

    for (const Key& k : order_) {
      const Entry& e = entries_.at(k);
      if (k.kind == Kind::kDestination && (e.integer < 0 || e.integer > n - 2)) {
        fail(e.key_token, "destination " + std::string(tokens_[e.value_token].text) +
                              " out of range: state " + std::to_string(k.state) + " of " +
                              std::to_string(n) + " can go to 0.." + std::to_string(n - 2));
      }
    }

    FsmSpec spec;
    spec.states.resize(n);
    std::vector<int> counts(n, 0);
    for (int i = 0; i < n; ++i) {
      const std::string si = std::to_string(i);
      const Entry* s = find(Kind::kBehaviour, i);
      if (s == nullptr) {
        fail(nstates->key_token, "missing --s" + si + ": state " + si + " of " + std::to_string(n) +
                                     " has no behaviour");
      }
      spec.states[i].behaviour.id = static_cast<BehaviourId>(s->integer);
      // A state without --n<i> (or with --n<i> 0) has no outgoing transition: once entered, it
      // is never left. The original builder reads it so (two of the original scenario FSMs end
      // in such a state).
      if (const Entry* c = find(Kind::kNumTransitions, i)) counts[i] = c->integer;
    }

    for (const Key& k : order_) {
      if (is_transition_kind(k.kind) && k.transition >= counts[k.state]) {
        const std::string si = std::to_string(k.state);
        const Entry* c = find(Kind::kNumTransitions, k.state);
        if (counts[k.state] == 0) {
          fail(entries_.at(k).key_token,
               "transition key of state " + si + ", which has no transitions (" +
                   (c == nullptr ? "no --n" + si : "--n" + si + " 0") +
                   "): give --n" + si + " the number of transitions");
        }
        fail(entries_.at(k).key_token,
             "transition index " + std::to_string(k.transition) + " out of range: --n" + si + " " +
                 std::to_string(counts[k.state]) + " gives transitions 0.." +
                 std::to_string(counts[k.state] - 1));
      }
    }

    for (int i = 0; i < n; ++i) {
      const std::string si = std::to_string(i);
      spec.states[i].transitions.resize(counts[i]);
      for (int j = 0; j < counts[i]; ++j) {
        const std::string sij = si + "x" + std::to_string(j);
        const Entry* d = find(Kind::kDestination, i, j);
        if (d == nullptr) {
          fail(find(Kind::kNumTransitions, i)->key_token, "missing --n" + sij + ": state " + si +
                                                              " has " + std::to_string(counts[i]) +
                                                              " transitions");
        }
        const Entry* c = find(Kind::kCondition, i, j);
        if (c == nullptr) {
          fail(d->key_token, "missing --c" + sij + ": transition " + sij + " has no condition");
        }
        TransitionSpec& t = spec.states[i].transitions[j];
        // The string indexes the other states in ascending order, skipping state i itself.
        t.destination = d->integer >= i ? d->integer + 1 : d->integer;
        t.condition.id = static_cast<ConditionId>(c->integer);
      }
    }

    check_segments(n, counts);

    // Parameters that the module does not use.
    for (const Key& k : order_) {
      const Entry& e = entries_.at(k);
      const std::string name(prefix_of(k.kind));
      if (is_foreign_kind(k.kind)) {
        extra(e, "no Habanero module reads " + name + " (the original AutoMoDe ignores it too)");
      } else if (k.kind == Kind::kRandomWalk || k.kind == Kind::kColour || k.kind == Kind::kFov ||
          k.kind == Kind::kVelocity) {
        const BehaviourId id = spec.states[k.state].behaviour.id;
        const bool used = k.kind == Kind::kRandomWalk ? behaviour_uses_rwm(id)
                          : k.kind == Kind::kColour   ? behaviour_uses_colour(id)
                                                      : behaviour_uses_fov(id);
        if (!used) {
          extra(e, describe(id) + " of state " + std::to_string(k.state) + " takes no " + name);
        }
      } else if (k.kind == Kind::kTargetColour || k.kind == Kind::kConditionFov) {
        const ConditionId id = spec.states[k.state].transitions[k.transition].condition.id;
        const bool used =
            k.kind == Kind::kTargetColour ? condition_uses_colour(id) : condition_uses_fov(id);
        if (!used) {
          extra(e, describe(id) + " of transition " + transition_name(k) + " takes no " + name);
        }
      }
    }

    // Parameters the module needs.
    for (int i = 0; i < n; ++i) {
      BehaviourSpec& b = spec.states[i].behaviour;
      const int s_token = find(Kind::kBehaviour, i)->key_token;
      const auto need = [&](Kind kind) -> const Entry& {
        const Entry* e = find(kind, i);
        if (e == nullptr) {
          fail(s_token, "missing " + spell(Key{kind, i, 0}) + ": " + describe(b.id) + " of state " +
                            std::to_string(i) + " needs " + std::string(prefix_of(kind)));
        }
        return *e;
      };
      if (behaviour_uses_rwm(b.id)) b.random_walk = need(Kind::kRandomWalk).integer;
      if (behaviour_uses_colour(b.id)) {
        b.colour = static_cast<TargetColour>(need(Kind::kColour).integer);
      }
      if (behaviour_uses_fov(b.id)) {
        b.fov = static_cast<FieldOfView>(need(Kind::kFov).integer);
        // Optional: the original grammar fixes vel to this constant (see fsm_string.h).
        if (const Entry* v = find(Kind::kVelocity, i)) b.velocity = v->real;
      }
      b.trail = static_cast<PheromoneTrail>(need(Kind::kTrail).integer);

      for (int j = 0; j < counts[i]; ++j) {
        ConditionSpec& c = spec.states[i].transitions[j].condition;
        const Key ck{Kind::kCondition, i, j};
        const auto need_c = [&](Kind kind) -> const Entry& {
          const Entry* e = find(kind, i, j);
          if (e == nullptr) {
            fail(entries_.at(ck).key_token,
                 "missing " + spell(Key{kind, i, j}) + ": " + describe(c.id) + " of transition " +
                     transition_name(ck) + " needs " + std::string(prefix_of(kind)));
          }
          return *e;
        };
        c.probability = need_c(Kind::kProbability).real;
        if (condition_uses_colour(c.id)) {
          c.colour = static_cast<TargetColour>(need_c(Kind::kTargetColour).integer);
        }
        if (condition_uses_fov(c.id)) {
          c.fov = static_cast<FieldOfView>(need_c(Kind::kConditionFov).integer);
        }
      }
    }
    return spec;
  }

  std::vector<Token> tokens_;
  bool argv_form_;
  FsmParseOptions options_;
  std::vector<std::string>* warnings_;
  std::map<Key, Entry> entries_;
  std::vector<Key> order_;  // keys in token order, so that errors follow the input
};

}  // namespace

FsmSpec parse_fsm(std::string_view text, const FsmParseOptions& options,
                  std::vector<std::string>* warnings) {
  std::vector<Token> tokens;
  tokenize(text, 0, tokens);
  return Parser(std::move(tokens), false, options, warnings).parse();
}

FsmSpec parse_fsm(const std::vector<std::string>& argv_tokens, const FsmParseOptions& options,
                  std::vector<std::string>* warnings) {
  std::vector<Token> tokens;
  for (std::size_t a = 0; a < argv_tokens.size(); ++a) {
    tokenize(argv_tokens[a], static_cast<int>(a) + 1, tokens);
  }
  return Parser(std::move(tokens), true, options, warnings).parse();
}

std::string to_fsm_string(const FsmSpec& spec) {
  validate(spec);
  const int n = static_cast<int>(spec.states.size());
  std::string out = "--nstates " + std::to_string(n);
  const auto put = [&out](std::string_view key, const std::string& index,
                          const std::string& value) {
    out += " --";
    out += key;
    out += index;
    out += " ";
    out += value;
  };
  const auto num = [](auto enum_value) { return std::to_string(static_cast<int>(enum_value)); };
  for (int i = 0; i < n; ++i) {
    const StateSpec& state = spec.states[i];
    const BehaviourSpec& b = state.behaviour;
    const std::string si = std::to_string(i);
    put("s", si, num(b.id));
    if (behaviour_uses_rwm(b.id)) put("rwm", si, std::to_string(b.random_walk));
    if (behaviour_uses_colour(b.id)) put("clr", si, num(b.colour));
    if (behaviour_uses_fov(b.id)) {
      put("fov", si, num(b.fov));
      put("vel", si, format_real(b.velocity));
    }
    put("phe", si, num(b.trail));
    // An absorbing state (no transitions) is written without --n<i>, as the original scenario
    // files write it.
    if (!state.transitions.empty()) put("n", si, std::to_string(state.transitions.size()));
    for (std::size_t j = 0; j < state.transitions.size(); ++j) {
      const TransitionSpec& t = state.transitions[j];
      const ConditionSpec& c = t.condition;
      const std::string sij = si + "x" + std::to_string(j);
      put("n", sij, std::to_string(t.destination > i ? t.destination - 1 : t.destination));
      put("c", sij, num(c.id));
      put("p", sij, format_real(c.probability));
      if (condition_uses_colour(c.id)) put("l", sij, num(c.colour));
      if (condition_uses_fov(c.id)) put("f", sij, num(c.fov));
    }
  }
  return out;
}

}  // namespace habanero::automode
