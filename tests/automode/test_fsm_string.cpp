#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "automode/fsm_spec.h"
#include "automode/fsm_string.h"

namespace habanero::automode {
namespace {

using ::testing::HasSubstr;
using ::testing::StartsWith;

// docs/original.md §3, verbatim (its three lines).
constexpr const char* kReferenceExample =
    "--nstates 3 --s0 0 --rwm0 20 --phe0 0 --n0 2 --n0x0 0 --c0x0 5 --p0x0 0.9 --l0x0 3 --f0x0 1\n"
    "--n0x1 1 --c0x1 6 --p0x1 0.5 --f0x1 0 --s1 2 --clr1 3 --fov1 1 --vel1 1.0 --phe1 2 --n1 1\n"
    "--n1x0 1 --c1x0 0 --p1x0 0.8 --s2 1 --phe2 2 --n2 1 --n2x0 0 --c2x0 4 --p2x0 0.05\n";

// The same on one line, as to_fsm_string writes it.
std::string OneLine(std::string text) {
  std::replace(text.begin(), text.end(), '\n', ' ');
  while (!text.empty() && text.back() == ' ') text.pop_back();
  return text;
}

std::vector<std::string> Split(const std::string& text) {
  std::istringstream in(text);
  std::vector<std::string> tokens;
  for (std::string t; in >> t;) tokens.push_back(t);
  return tokens;
}

std::string Join(const std::vector<std::string>& tokens) {
  std::string s;
  for (const std::string& t : tokens) s += (s.empty() ? "" : " ") + t;
  return s;
}

// Canonical strings: to_fsm_string(parse_fsm(s)) must give s back.
const std::vector<std::string>& Corpus() {
  static const std::vector<std::string> corpus = {
      OneLine(kReferenceExample),
      // One state, every behaviour.
      "--nstates 1 --s0 0 --rwm0 1 --phe0 0",
      "--nstates 1 --s0 0 --rwm0 100 --phe0 2",
      "--nstates 1 --s0 1 --phe0 1",
      "--nstates 1 --s0 2 --clr0 2 --fov0 0 --vel0 1.0 --phe0 0",
      "--nstates 1 --s0 3 --clr0 3 --fov0 1 --vel0 0.5 --phe0 1",
      "--nstates 1 --s0 4 --phe0 2",
      "--nstates 1 --s0 5 --fov0 1 --vel0 1.0 --phe0 2",
      "--nstates 1 --s0 6 --fov0 0 --vel0 0.001 --phe0 0",
      // Two states.
      "--nstates 2 --s0 4 --phe0 1 --n0 1 --n0x0 0 --c0x0 3 --p0x0 0.0 --s1 1 --phe1 0 --n1 2 "
      "--n1x0 0 --c1x0 2 --p1x0 1.0 --n1x1 0 --c1x1 1 --p1x1 0.3333",
      // Four states with four transitions each, every condition, p at both bounds.
      "--nstates 4 --s0 2 --clr0 2 --fov0 0 --vel0 1.0 --phe0 1 --n0 4 --n0x0 0 --c0x0 0 "
      "--p0x0 0.1 --n0x1 1 --c0x1 1 --p0x1 0.25 --n0x2 2 --c0x2 2 --p0x2 1.0 --n0x3 2 --c0x3 3 "
      "--p0x3 0.0 --s1 3 --clr1 3 --fov1 1 --vel1 0.5 --phe1 0 --n1 4 --n1x0 0 --c1x0 4 "
      "--p1x0 0.05 --n1x1 1 --c1x1 5 --p1x1 0.75 --l1x1 2 --f1x1 0 --n1x2 2 --c1x2 6 --p1x2 0.3 "
      "--f1x2 1 --n1x3 0 --c1x3 5 --p1x3 0.123456789 --l1x3 3 --f1x3 1 --s2 4 --phe2 2 --n2 4 "
      "--n2x0 2 --c2x0 6 --p2x0 0.9999 --f2x0 0 --n2x1 1 --c2x1 5 --p2x1 0.5 --l2x1 3 --f2x1 1 "
      "--n2x2 0 --c2x2 0 --p2x2 0.01 --n2x3 2 --c2x3 3 --p2x3 0.2 --s3 6 --fov3 1 --vel3 1.0 "
      "--phe3 2 --n3 4 --n3x0 0 --c3x0 1 --p3x0 0.6 --n3x1 1 --c3x1 2 --p3x1 0.7 --n3x2 2 "
      "--c3x2 4 --p3x2 0.8 --n3x3 0 --c3x3 6 --p3x3 0.95 --f3x3 1",
      "--nstates 4 --s0 0 --rwm0 57 --phe0 0 --n0 4 --n0x0 2 --c0x0 5 --p0x0 0.42 --l0x0 2 "
      "--f0x0 1 --n0x1 2 --c0x1 5 --p0x1 0.43 --l0x1 3 --f0x1 0 --n0x2 1 --c0x2 4 --p0x2 1.0 "
      "--n0x3 0 --c0x3 6 --p0x3 0.0 --f0x3 0 --s1 1 --phe1 1 --n1 4 --n1x0 0 --c1x0 0 --p1x0 0.5 "
      "--n1x1 1 --c1x1 0 --p1x1 0.5 --n1x2 2 --c1x2 0 --p1x2 0.5 --n1x3 2 --c1x3 0 --p1x3 0.5 "
      "--s2 5 --fov2 0 --vel2 1.0 --phe2 2 --n2 4 --n2x0 0 --c2x0 2 --p2x0 0.05 --n2x1 1 "
      "--c2x1 2 --p2x1 0.06 --n2x2 2 --c2x2 2 --p2x2 0.07 --n2x3 0 --c2x3 2 --p2x3 0.08 --s3 0 "
      "--rwm3 100 --phe3 1 --n3 4 --n3x0 0 --c3x0 3 --p3x0 0.001 --n3x1 1 --c3x1 4 --p3x1 0.002 "
      "--n3x2 2 --c3x2 5 --p3x2 0.003 --l3x2 2 --f3x2 0 --n3x3 1 --c3x3 6 --p3x3 0.004 --f3x3 1",
  };
  return corpus;
}

// ---------------------------------------------------------------------------------------------
// Meaning of the reference example.

TEST(FsmString, ReferenceExampleMeansWhatReferenceSays) {
  const FsmSpec spec = parse_fsm(kReferenceExample);
  ASSERT_EQ(spec.states.size(), 3u);

  const StateSpec& s0 = spec.states[0];
  EXPECT_EQ(s0.behaviour.id, BehaviourId::kExploration);
  EXPECT_EQ(s0.behaviour.random_walk, 20);
  EXPECT_EQ(s0.behaviour.trail, PheromoneTrail::kNone);
  ASSERT_EQ(s0.transitions.size(), 2u);
  EXPECT_EQ(s0.transitions[0].destination, 1);  // index 0 among {1, 2}
  EXPECT_EQ(s0.transitions[0].condition.id, ConditionId::kColourDetected);
  EXPECT_EQ(s0.transitions[0].condition.colour, TargetColour::kBlue);
  EXPECT_EQ(s0.transitions[0].condition.fov, FieldOfView::kOmnidirectional);
  EXPECT_EQ(s0.transitions[0].condition.probability, 0.9);
  EXPECT_EQ(s0.transitions[1].destination, 2);  // index 1 among {1, 2}
  EXPECT_EQ(s0.transitions[1].condition.id, ConditionId::kPheromoneDetected);
  EXPECT_EQ(s0.transitions[1].condition.fov, FieldOfView::kFront);
  EXPECT_EQ(s0.transitions[1].condition.probability, 0.5);

  const StateSpec& s1 = spec.states[1];
  EXPECT_EQ(s1.behaviour.id, BehaviourId::kGoToColour);
  EXPECT_EQ(s1.behaviour.colour, TargetColour::kBlue);
  EXPECT_EQ(s1.behaviour.fov, FieldOfView::kOmnidirectional);
  EXPECT_EQ(s1.behaviour.velocity, 1.0);
  EXPECT_EQ(s1.behaviour.trail, PheromoneTrail::kThick);
  ASSERT_EQ(s1.transitions.size(), 1u);
  EXPECT_EQ(s1.transitions[0].destination, 2);  // index 1 among {0, 2}
  EXPECT_EQ(s1.transitions[0].condition.id, ConditionId::kBlackFloor);
  EXPECT_EQ(s1.transitions[0].condition.probability, 0.8);

  const StateSpec& s2 = spec.states[2];
  EXPECT_EQ(s2.behaviour.id, BehaviourId::kStop);
  EXPECT_EQ(s2.behaviour.trail, PheromoneTrail::kThick);
  ASSERT_EQ(s2.transitions.size(), 1u);
  EXPECT_EQ(s2.transitions[0].destination, 0);  // index 0 among {0, 1}
  EXPECT_EQ(s2.transitions[0].condition.id, ConditionId::kFixedProbability);
  EXPECT_EQ(s2.transitions[0].condition.probability, 0.05);
}

TEST(FsmString, ReferenceExampleIsCanonical) {
  EXPECT_EQ(to_fsm_string(parse_fsm(kReferenceExample)), OneLine(kReferenceExample));
}

// ---------------------------------------------------------------------------------------------
// Round trips.

TEST(FsmString, CorpusRoundTripsExactly) {
  for (const std::string& s : Corpus()) {
    SCOPED_TRACE(s);
    const FsmSpec spec = parse_fsm(s);
    EXPECT_EQ(to_fsm_string(spec), s);
    EXPECT_EQ(parse_fsm(to_fsm_string(spec)), spec);
  }
}

TEST(FsmString, DestinationsSkipTheSourceState) {
  // State 2 of 4: string indices 0, 1, 2 are states 0, 1, 3.
  const FsmSpec spec = parse_fsm(
      "--nstates 4 --s0 1 --phe0 0 --n0 1 --n0x0 0 --c0x0 4 --p0x0 1 --s1 1 --phe1 0 --n1 1 "
      "--n1x0 0 --c1x0 4 --p1x0 1 --s2 1 --phe2 0 --n2 3 --n2x0 0 --c2x0 4 --p2x0 1 --n2x1 1 "
      "--c2x1 4 --p2x1 1 --n2x2 2 --c2x2 4 --p2x2 1 --s3 1 --phe3 0 --n3 1 --n3x0 2 --c3x0 4 "
      "--p3x0 1");
  EXPECT_EQ(spec.states[0].transitions[0].destination, 1);
  EXPECT_EQ(spec.states[1].transitions[0].destination, 0);
  EXPECT_EQ(spec.states[2].transitions[0].destination, 0);
  EXPECT_EQ(spec.states[2].transitions[1].destination, 1);
  EXPECT_EQ(spec.states[2].transitions[2].destination, 3);
  EXPECT_EQ(spec.states[3].transitions[0].destination, 2);
}

TEST(FsmString, FixedProbabilityIdsThreeAndFourStayDistinct) {
  const std::string three =
      "--nstates 2 --s0 1 --phe0 0 --n0 1 --n0x0 0 --c0x0 3 --p0x0 0.5 "
      "--s1 1 --phe1 0 --n1 1 --n1x0 0 --c1x0 4 --p1x0 0.5";
  const FsmSpec spec = parse_fsm(three);
  EXPECT_EQ(spec.states[0].transitions[0].condition.id, ConditionId::kFixedProbabilityAlt);
  EXPECT_EQ(spec.states[1].transitions[0].condition.id, ConditionId::kFixedProbability);
  EXPECT_EQ(to_fsm_string(spec), three);
}

TEST(FsmString, RealsAcceptOtherSpellingsAndAreWrittenCanonically) {
  const FsmSpec spec = parse_fsm(
      "--nstates 2 --s0 5 --fov0 1 --vel0 1 --phe0 0 --n0 1 --n0x0 0 --c0x0 4 --p0x0 5e-2 "
      "--s1 1 --phe1 0 --n1 1 --n1x0 0 --c1x0 4 --p1x0 1e-5");
  EXPECT_EQ(spec.states[0].behaviour.velocity, 1.0);
  EXPECT_EQ(spec.states[0].transitions[0].condition.probability, 0.05);
  EXPECT_EQ(spec.states[1].transitions[0].condition.probability, 1e-5);
  EXPECT_EQ(to_fsm_string(spec),
            "--nstates 2 --s0 5 --fov0 1 --vel0 1.0 --phe0 0 --n0 1 --n0x0 0 --c0x0 4 "
            "--p0x0 0.05 --s1 1 --phe1 0 --n1 1 --n1x0 0 --c1x0 4 --p1x0 0.00001");
  EXPECT_EQ(
      parse_fsm("--nstates 1 --s0 5 --fov0 1 --vel0 .25 --phe0 0").states[0].behaviour.velocity,
      0.25);
}

TEST(FsmString, VelocityIsOptionalAndDefaultsToTheGrammarConstant) {
  const FsmSpec spec = parse_fsm("--nstates 1 --s0 6 --fov0 0 --phe0 1");
  EXPECT_EQ(spec.states[0].behaviour.velocity, 1.0);
  EXPECT_EQ(to_fsm_string(spec), "--nstates 1 --s0 6 --fov0 0 --vel0 1.0 --phe0 1");
}

TEST(FsmString, NegativeZeroProbabilityIsStoredAsZero) {
  const FsmSpec spec = parse_fsm(
      "--nstates 2 --s0 1 --phe0 0 --n0 1 --n0x0 0 --c0x0 4 "
      "--p0x0 -0.0 --s1 1 --phe1 0 --n1 1 --n1x0 0 --c1x0 4 --p1x0 1");
  EXPECT_FALSE(std::signbit(spec.states[0].transitions[0].condition.probability));
  EXPECT_THAT(to_fsm_string(spec), HasSubstr("--p0x0 0.0 "));
}

// Random valid specs, with unused fields set to garbage: operator== and the writer must ignore
// them, and every real must come back bit for bit.
class RandomSpecs {
 public:
  explicit RandomSpecs(std::uint64_t seed) : rng_(seed) {}

  FsmSpec next() {
    FsmSpec spec;
    const int n = uniform(1, kMaxStates);
    spec.states.resize(n);
    for (int i = 0; i < n; ++i) {
      StateSpec& s = spec.states[i];
      BehaviourSpec& b = s.behaviour;
      b.id = static_cast<BehaviourId>(uniform(0, 6));
      b.random_walk = behaviour_uses_rwm(b.id) ? uniform(1, 100) : uniform(-5, 500);
      b.colour =
          static_cast<TargetColour>(behaviour_uses_colour(b.id) ? uniform(2, 3) : uniform(-3, 9));
      b.fov = static_cast<FieldOfView>(behaviour_uses_fov(b.id) ? uniform(0, 1) : uniform(-3, 9));
      b.velocity = behaviour_uses_fov(b.id) ? velocity() : -7.5;
      b.trail = static_cast<PheromoneTrail>(uniform(0, 2));
      if (n == 1) continue;
      s.transitions.resize(uniform(1, kMaxTransitionsPerState));
      for (TransitionSpec& t : s.transitions) {
        t.destination = uniform(0, n - 2);
        if (t.destination >= i) ++t.destination;
        ConditionSpec& c = t.condition;
        c.id = static_cast<ConditionId>(uniform(0, 6));
        c.probability = probability();
        c.colour =
            static_cast<TargetColour>(condition_uses_colour(c.id) ? uniform(2, 3) : uniform(-3, 9));
        c.fov = static_cast<FieldOfView>(condition_uses_fov(c.id) ? uniform(0, 1) : uniform(-3, 9));
      }
    }
    return spec;
  }

  std::mt19937_64& rng() { return rng_; }

 private:
  int uniform(int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng_); }

  // 53 random bits in [0, 1).
  double unit() { return static_cast<double>(rng_() >> 11) * 0x1p-53; }

  double probability() {
    switch (uniform(0, 5)) {
      case 0:
        return 0.0;
      case 1:
        return 1.0;
      case 2:
        return uniform(0, 10000) / 10000.0;  // what irace writes (4 digits)
      case 3:
        return unit() * (uniform(0, 1) == 0 ? 1e-300 : 1e-315);  // long, subnormal
      case 4:
        return std::nextafter(1.0, 0.0);
      default:
        return unit();
    }
  }

  double velocity() { return uniform(0, 3) == 0 ? 1.0 : 1.0 - unit(); }  // (0, 1]

  std::mt19937_64 rng_;
};

TEST(FsmString, RandomSpecsRoundTrip) {
  RandomSpecs gen(20240611);
  for (int k = 0; k < 3000; ++k) {
    const FsmSpec spec = gen.next();
    const std::string s = to_fsm_string(spec);
    SCOPED_TRACE(s);
    const FsmSpec back = parse_fsm(s);
    ASSERT_EQ(back, spec);
    ASSERT_EQ(to_fsm_string(back), s);
  }
}

TEST(FsmString, EqualityIgnoresUnusedFieldsButNotUsedOnes) {
  BehaviourSpec stop;
  stop.id = BehaviourId::kStop;
  BehaviourSpec stop_garbage = stop;
  stop_garbage.random_walk = 77;
  stop_garbage.velocity = 0.3;
  EXPECT_EQ(stop, stop_garbage);
  BehaviourSpec explore = stop;
  explore.id = BehaviourId::kExploration;
  BehaviourSpec explore2 = explore;
  explore2.random_walk = 2;
  EXPECT_NE(explore, explore2);

  ConditionSpec floor;
  floor.id = ConditionId::kBlackFloor;
  ConditionSpec floor_garbage = floor;
  floor_garbage.colour = TargetColour::kBlue;
  EXPECT_EQ(floor, floor_garbage);
  ConditionSpec colour = floor;
  colour.id = ConditionId::kColourDetected;
  ConditionSpec colour2 = colour;
  colour2.colour = TargetColour::kBlue;
  EXPECT_NE(colour, colour2);
  ConditionSpec floor_p = floor;
  floor_p.probability = 0.5;
  EXPECT_NE(floor, floor_p);
}

// The original reads state i's keys anywhere between --s<i> and --s<i+1>, and a transition's
// condition keys anywhere between its --n<i>x<j> and the next one; --nstates anywhere. Shuffling
// the keys within those parts keeps the meaning.
TEST(FsmString, KeysShuffledWithinTheirPartsParseToTheSameSpec) {
  RandomSpecs gen(7);
  using Pair = std::pair<std::string, std::string>;
  for (int k = 0; k < 500; ++k) {
    const FsmSpec spec = gen.next();
    const std::vector<std::string> tokens = Split(to_fsm_string(spec));
    // Parts: a state's head (its --s<i> first, then its behaviour keys and --n<i> in any order),
    // then per transition its --n<i>x<j> first and its condition keys in any order.
    std::vector<std::vector<Pair>> parts;
    Pair nstates;
    for (std::size_t i = 0; i + 1 < tokens.size(); i += 2) {
      const Pair p(tokens[i], tokens[i + 1]);
      const bool is_state = p.first.rfind("--s", 0) == 0;
      const bool is_destination =
          p.first.rfind("--n", 0) == 0 && p.first.find('x') != std::string::npos;
      if (p.first == "--nstates") {
        nstates = p;
      } else if (is_state || is_destination) {
        parts.push_back({p});
      } else {
        parts.back().push_back(p);
      }
    }
    std::string shuffled;
    std::uniform_int_distribution<std::size_t> where(0, parts.size() - 1);
    const std::size_t nstates_part = where(gen.rng());
    for (std::size_t q = 0; q < parts.size(); ++q) {
      std::shuffle(parts[q].begin() + 1, parts[q].end(), gen.rng());
      for (const auto& [key, value] : parts[q]) shuffled += key + " " + value + "\t";
      if (q == nstates_part) shuffled += nstates.first + " " + nstates.second + "\t";
    }
    SCOPED_TRACE(shuffled);
    ASSERT_EQ(parse_fsm(shuffled), spec);
  }
}

TEST(FsmString, ArgvFormEqualsSingleStringForm) {
  for (const std::string& s : Corpus()) {
    SCOPED_TRACE(s);
    const FsmSpec expected = parse_fsm(s);
    const std::vector<std::string> tokens = Split(s);
    EXPECT_EQ(parse_fsm(tokens), expected);
    EXPECT_EQ(parse_fsm(std::vector<std::string>{s}), expected);  // shell-quoted as one
    std::vector<std::string> pairs;  // "--s0 0" per argument, and an empty argument
    for (std::size_t i = 0; i + 1 < tokens.size(); i += 2)
      pairs.push_back(tokens[i] + " " + tokens[i + 1]);
    pairs.push_back("  ");
    EXPECT_EQ(parse_fsm(pairs), expected);
  }
}

// Mutated valid strings either parse to a valid spec or throw FsmError: never another exception,
// never a spec that validate() would refuse.
TEST(FsmString, MutatedStringsParseOrThrowFsmError) {
  RandomSpecs gen(99);
  const std::vector<std::string> junk = {"",    "-1",        "5",    "0.5",    "1e999",
                                         "nan", "x",         "--s0", "--n0x9", "99999999999",
                                         "--",  "--nstates", "2.0"};
  int rejected = 0, accepted = 0;
  for (int k = 0; k < 3000; ++k) {
    std::vector<std::string> tokens = Split(to_fsm_string(gen.next()));
    std::uniform_int_distribution<std::size_t> pick(0, tokens.size() - 1);
    const std::size_t a = pick(gen.rng()), b = pick(gen.rng());
    switch (k % 4) {
      case 0:
        tokens.erase(tokens.begin() + static_cast<std::ptrdiff_t>(a));
        break;
      case 1:
        tokens[a] = junk[k / 4 % junk.size()];
        break;
      case 2:
        std::swap(tokens[a], tokens[b]);
        break;
      default:
        tokens.insert(tokens.begin() + static_cast<std::ptrdiff_t>(a), tokens[b]);
        break;
    }
    const std::string s = Join(tokens);
    try {
      const FsmSpec spec = parse_fsm(s);
      ++accepted;
      EXPECT_NO_THROW(validate(spec)) << s;
      EXPECT_EQ(parse_fsm(to_fsm_string(spec)), spec) << s;
    } catch (const FsmError& e) {
      ++rejected;
      EXPECT_THAT(e.what(), HasSubstr("FSM string")) << s;
    } catch (const std::exception& e) {
      ADD_FAILURE() << "unexpected exception '" << e.what() << "' for: " << s;
    }
  }
  // Most mutations break a rule; some (swapping equal tokens) do not.
  EXPECT_GT(rejected, 2000);
  EXPECT_GT(accepted, 0);
}

// ---------------------------------------------------------------------------------------------
// Errors: each rule, its token, its position and its text.

std::string ErrorOf(const std::string& text, const FsmParseOptions& options = {}) {
  try {
    parse_fsm(text, options);
  } catch (const FsmError& e) {
    return e.what();
  }
  ADD_FAILURE() << "accepted: " << text;
  return "";
}

std::string ErrorOfArgv(const std::vector<std::string>& args) {
  try {
    parse_fsm(args);
  } catch (const FsmError& e) {
    return e.what();
  }
  ADD_FAILURE() << "accepted: " << Join(args);
  return "";
}

// The expected location prefix, with the character found independently in the text (the n-th
// occurrence of the token as a whole word).
std::string At(const std::string& text, int token_index, const std::string& token,
               int occurrence = 1) {
  std::size_t pos = std::string::npos, from = 0;
  for (int k = 0; k < occurrence; ++k) {
    for (;;) {
      pos = text.find(token, from);
      if (pos == std::string::npos) ADD_FAILURE() << token << " not in " << text;
      if (pos == std::string::npos) return "";
      from = pos + 1;
      const bool starts = pos == 0 || std::isspace(static_cast<unsigned char>(text[pos - 1]));
      const std::size_t end = pos + token.size();
      const bool ends = end == text.size() || std::isspace(static_cast<unsigned char>(text[end]));
      if (starts && ends) break;
    }
  }
  return "FSM string, token " + std::to_string(token_index) + " ('" + token + "' at character " +
         std::to_string(pos + 1) + "): ";
}

const std::string kOneStop = "--nstates 1 --s0 1 --phe0 0";
// Two states, one transition each, to be extended by tests.
const std::string kTwoStops =
    "--nstates 2 --s0 1 --phe0 0 --n0 1 --n0x0 0 --c0x0 4 --p0x0 0.5 --s1 1 --phe1 0 --n1 1 "
    "--n1x0 0 --c1x0 4 --p1x0 0.5";

TEST(FsmStringError, MessageOfTheBriefIsExact) {
  std::string s = OneLine(kReferenceExample);
  s.replace(s.find("--n0x0 0"), 8, "--n0x0 3");
  EXPECT_EQ(ErrorOf(s),
            "FSM string, token 11 ('--n0x0' at character 46): destination 3 out of range: "
            "state 0 of 3 can go to 0..1");
}

TEST(FsmStringError, UnknownKey) {
  const std::string s = "--nstates 1 --s0 1 --foo0 2 --phe0 0";
  EXPECT_THAT(ErrorOf(s),
              StartsWith("FSM string, token 5 ('--foo0' at character 20): unknown key"));
  // Leading zeros would alias another key; a transition key needs x<j>; a state key takes none.
  for (const std::string bad : {"--s01", "--c0", "--rwm0x0", "--", "--nstates0", "--S0", "-s0x"}) {
    const std::string t = kOneStop + " " + bad + " 1";
    if (bad == "-s0x") {
      EXPECT_THAT(ErrorOf(t), HasSubstr(At(t, 7, bad) + "value without a key"));
    } else {
      EXPECT_THAT(ErrorOf(t), HasSubstr(At(t, 7, bad) + "unknown key")) << bad;
    }
  }
}

TEST(FsmStringError, KeyWithoutValueAtEnd) {
  const std::string s = "--nstates 1 --s0 1 --phe0";
  EXPECT_EQ(ErrorOf(s),
            "FSM string, token 5 ('--phe0' at character 20): key without a value "
            "at the end of the input");
}

TEST(FsmStringError, KeyWithoutValueBeforeAnotherKey) {
  const std::string s = "--nstates --s0 1 --phe0 0";
  EXPECT_EQ(ErrorOf(s),
            "FSM string, token 1 ('--nstates' at character 1): key without a "
            "value: the next token '--s0' is a key");
}

TEST(FsmStringError, ValueNotAnInteger) {
  for (const std::string bad : {"1x", "1.0", "+1", "0x1", "one", "1e0", "nan"}) {
    const std::string s = "--nstates 1 --s0 " + bad + " --phe0 0";
    EXPECT_THAT(ErrorOf(s), HasSubstr(At(s, 3, "--s0") + "value '" + bad + "' is not an integer"));
  }
}

TEST(FsmStringError, ValueNotAReal) {
  std::string s;
  for (const std::string bad : {"0.5abc", "0,5", "0x0.8p0", "half", "1e", "-"}) {
    s = kTwoStops;
    s.replace(s.find("--p0x0 0.5"), 10, "--p0x0 " + bad);
    EXPECT_THAT(ErrorOf(s),
                HasSubstr(At(s, 13, "--p0x0") + "value '" + bad + "' is not a real number"));
  }
  for (const std::string bad : {"nan", "inf", "-inf", "infinity"}) {
    s = kTwoStops;
    s.replace(s.find("--p0x0 0.5"), 10, "--p0x0 " + bad);
    EXPECT_THAT(ErrorOf(s),
                HasSubstr(At(s, 13, "--p0x0") + "value '" + bad + "' is not a finite real number"));
  }
  s = kTwoStops;
  s.replace(s.find("--p0x0 0.5"), 10, "--p0x0 1e999");
  EXPECT_THAT(ErrorOf(s),
              HasSubstr(At(s, 13, "--p0x0") + "value '1e999' is not representable as a double"));
}

struct RangeCase {
  std::string text;
  int token_index;
  std::string key;
  std::string rule;
};

TEST(FsmStringError, ValueOutOfRange) {
  const std::string tail = " --s1 1 --phe1 0 --n1 1 --n1x0 0 --c1x0 4 --p1x0 0.5";
  const std::string head = "--nstates 2 --s0 1 --phe0 0 --n0 1 --n0x0 0 --c0x0 ";
  const std::vector<RangeCase> cases = {
      {"--nstates 0 --s0 1 --phe0 0", 1, "--nstates", "nstates 0 out of range 1..4"},
      {"--nstates 5 --s0 1 --phe0 0", 1, "--nstates", "nstates 5 out of range 1..4"},
      {"--nstates 99999999999 --s0 1", 1, "--nstates", "nstates 99999999999 out of range 1..4"},
      {"--nstates 1 --s0 7 --phe0 0", 3, "--s0", "behaviour id 7 out of range 0..6"},
      {"--nstates 1 --s0 -1 --phe0 0", 3, "--s0", "behaviour id -1 out of range 0..6"},
      {"--nstates 1 --s0 0 --rwm0 0 --phe0 0", 5, "--rwm0", "rwm 0 out of range 1..100"},
      {"--nstates 1 --s0 0 --rwm0 101 --phe0 0", 5, "--rwm0", "rwm 101 out of range 1..100"},
      {"--nstates 1 --s0 1 --phe0 3", 5, "--phe0", "phe 3 out of range 0..2"},
      {"--nstates 1 --s0 2 --clr0 1 --fov0 0 --phe0 0", 5, "--clr0", "clr 1 out of range 2..3"},
      {"--nstates 1 --s0 3 --clr0 4 --fov0 0 --phe0 0", 5, "--clr0", "clr 4 out of range 2..3"},
      {"--nstates 1 --s0 5 --fov0 2 --phe0 0", 5, "--fov0", "fov 2 out of range 0..1"},
      {"--nstates 1 --s0 5 --fov0 0 --vel0 0 --phe0 0", 7, "--vel0", "vel 0 out of range (0, 1]"},
      {"--nstates 1 --s0 5 --fov0 0 --vel0 1.5 --phe0 0", 7, "--vel0",
       "vel 1.5 out of range (0, 1]"},
      {"--nstates 2 --s0 1 --phe0 0 --n0 -1", 7, "--n0", "transition count -1 out of range 0..4"},
      {"--nstates 2 --s0 1 --phe0 0 --n0 5", 7, "--n0", "transition count 5 out of range 0..4"},
      {head + "7 --p0x0 0.5" + tail, 11, "--c0x0", "condition id 7 out of range 0..6"},
      {head + "4 --p0x0 -0.1" + tail, 13, "--p0x0", "p -0.1 out of range [0, 1]"},
      {head + "4 --p0x0 1.0000000000000002" + tail, 13, "--p0x0",
       "p 1.0000000000000002 out of range [0, 1]"},
      {head + "5 --p0x0 0.5 --l0x0 4 --f0x0 0" + tail, 15, "--l0x0", "l 4 out of range 2..3"},
      {head + "5 --p0x0 0.5 --l0x0 2 --f0x0 2" + tail, 17, "--f0x0", "f 2 out of range 0..1"},
      {head + "6 --p0x0 0.5 --f0x0 -1" + tail, 15, "--f0x0", "f -1 out of range 0..1"},
      // The destination range depends on --nstates, even when --nstates comes last.
      {"--s0 1 --phe0 0 --n0 1 --n0x0 1 --c0x0 4 --p0x0 0.5" + tail + " --nstates 2", 7, "--n0x0",
       "destination 1 out of range: state 0 of 2 can go to 0..0"},
      {"--nstates 3 --s0 1 --phe0 0 --n0 1 --n0x0 -1 --c0x0 4 --p0x0 0.5", 9, "--n0x0",
       "destination -1 out of range: state 0 of 3 can go to 0..1"},
  };
  for (const RangeCase& c : cases) {
    EXPECT_THAT(ErrorOf(c.text), HasSubstr(At(c.text, c.token_index, c.key) + c.rule));
  }
}

TEST(FsmStringError, StateIndexBeyondNstates) {
  const std::string s = kTwoStops + " --s3 1";
  EXPECT_THAT(ErrorOf(s), HasSubstr(At(s, 27, "--s3") +
                                    "state index 3 out of range: --nstates 2 gives states 0..1"));
  const std::string t = kOneStop + " --rwm1 5";
  EXPECT_THAT(ErrorOf(t), HasSubstr(At(t, 7, "--rwm1") + "state index 1 out of range"));
}

TEST(FsmStringError, TransitionIndexBeyondItsCount) {
  const std::string s = kTwoStops + " --c0x1 4";
  EXPECT_THAT(ErrorOf(s),
              HasSubstr(At(s, 27, "--c0x1") +
                        "transition index 1 out of range: --n0 1 gives transitions 0..0"));
}

TEST(FsmStringError, DuplicateKey) {
  const std::string s = kOneStop + " --s0 1";
  EXPECT_EQ(ErrorOf(s),
            "FSM string, token 7 ('--s0' at character 29): duplicate key: already "
            "given as token 3");
}

TEST(FsmStringError, BareValue) {
  const std::string s = kOneStop + " 5";
  EXPECT_EQ(ErrorOf(s),
            "FSM string, token 7 ('5' at character 29): value without a key (keys "
            "start with --)");
  const std::string t = "1 " + kOneStop;
  EXPECT_THAT(ErrorOf(t), HasSubstr(At(t, 1, "1") + "value without a key"));
}

TEST(FsmStringError, MissingNstates) {
  EXPECT_EQ(ErrorOf("--s0 1 --phe0 0"), "FSM string: missing --nstates");
  EXPECT_EQ(ErrorOf(""), "FSM string: missing --nstates");
  EXPECT_EQ(ErrorOf(" \n\t "), "FSM string: missing --nstates");
}

TEST(FsmStringError, MissingBehaviourOfAState) {
  const std::string s = "--nstates 2 --s0 1 --phe0 0 --n0 1 --n0x0 0 --c0x0 4 --p0x0 0.5";
  EXPECT_THAT(ErrorOf(s),
              HasSubstr(At(s, 1, "--nstates") + "missing --s1: state 1 of 2 has no behaviour"));
}

TEST(FsmStringError, MissingBehaviourParameter) {
  const std::vector<RangeCase> cases = {
      {"--nstates 1 --s0 0 --phe0 0", 3, "--s0",
       "missing --rwm0: behaviour 0 (Exploration) of state 0 needs rwm"},
      {"--nstates 1 --s0 2 --fov0 0 --phe0 0", 3, "--s0",
       "missing --clr0: behaviour 2 (Go-to-Colour) of state 0 needs clr"},
      {"--nstates 1 --s0 3 --clr0 2 --phe0 0", 3, "--s0",
       "missing --fov0: behaviour 3 (Avoid-Colour) of state 0 needs fov"},
      {"--nstates 1 --s0 4", 3, "--s0",
       "missing --phe0: behaviour 4 (Waggle) of state 0 needs phe"},
  };
  for (const RangeCase& c : cases) {
    EXPECT_THAT(ErrorOf(c.text), HasSubstr(At(c.text, c.token_index, c.key) + c.rule));
  }
}

TEST(FsmString, AStateWithoutTransitionCountIsAbsorbing) {
  // Both states absorbing: the machine stays in state 0 for ever, as in the original.
  const FsmSpec spec = parse_fsm("--nstates 2 --s0 1 --phe0 0 --s1 1 --phe1 0");
  ASSERT_EQ(spec.states.size(), 2u);
  EXPECT_TRUE(spec.states[0].transitions.empty());
  EXPECT_TRUE(spec.states[1].transitions.empty());
  // "--n1 0" means the same and is written without --n1.
  const std::string zero = "--nstates 2 --s0 1 --phe0 0 --n0 1 --n0x0 0 --c0x0 4 --p0x0 0.5 "
                           "--s1 1 --phe1 0 --n1 0";
  const FsmSpec z = parse_fsm(zero);
  EXPECT_TRUE(z.states[1].transitions.empty());
  EXPECT_EQ(to_fsm_string(z), zero.substr(0, zero.size() - std::string(" --n1 0").size()));
  // In a one-state machine, "--n0 0" is accepted too.
  EXPECT_EQ(parse_fsm(kOneStop + " --n0 0"), parse_fsm(kOneStop));
}

TEST(FsmStringError, TransitionKeysOfAStateWithoutTransitions) {
  const std::string s = "--nstates 2 --s0 1 --phe0 0 --n0x0 0 --c0x0 4 --p0x0 0.5 --s1 1 --phe1 0";
  EXPECT_EQ(ErrorOf(s),
            At(s, 7, "--n0x0") + "transition key of state 0, which has no transitions (no "
                                 "--n0): give --n0 the number of transitions");
  const std::string t =
      "--nstates 2 --s0 1 --phe0 0 --n0 0 --n0x0 0 --c0x0 4 --p0x0 0.5 --s1 1 --phe1 0";
  EXPECT_THAT(ErrorOf(t), HasSubstr(At(t, 9, "--n0x0") + "transition key of state 0, which has "
                                                         "no transitions (--n0 0)"));
}

TEST(FsmStringError, MissingTransition) {
  std::string s = kTwoStops;
  s.replace(s.find("--n0 1"), 6, "--n0 2");
  EXPECT_THAT(ErrorOf(s),
              HasSubstr(At(s, 7, "--n0") + "missing --n0x1: state 0 has 2 transitions"));
  const std::string t = kTwoStops + " --n0x1 0 --p0x1 0.5";
  std::string u = t;
  u.replace(u.find("--n0 1"), 6, "--n0 2");
  EXPECT_THAT(ErrorOf(u),
              HasSubstr(At(u, 27, "--n0x1") + "missing --c0x1: transition 0x1 has no condition"));
}

TEST(FsmStringError, MissingConditionParameter) {
  const std::string head = "--nstates 2 --s0 1 --phe0 0 --n0 1 --n0x0 0 --c0x0 ";
  const std::string tail = " --s1 1 --phe1 0 --n1 1 --n1x0 0 --c1x0 4 --p1x0 0.5";
  const std::vector<RangeCase> cases = {
      {head + "5 --p0x0 0.9 --f0x0 1" + tail, 11, "--c0x0",
       "missing --l0x0: condition 5 (Colour-Detected) of transition 0x0 needs l"},
      {head + "5 --p0x0 0.9 --l0x0 3" + tail, 11, "--c0x0",
       "missing --f0x0: condition 5 (Colour-Detected) of transition 0x0 needs f"},
      {head + "6 --p0x0 0.9" + tail, 11, "--c0x0",
       "missing --f0x0: condition 6 (Pheromone-Detected) of transition 0x0 needs f"},
      {head + "0" + tail, 11, "--c0x0",
       "missing --p0x0: condition 0 (Black-Floor) of transition 0x0 needs p"},
  };
  for (const RangeCase& c : cases) {
    EXPECT_THAT(ErrorOf(c.text), HasSubstr(At(c.text, c.token_index, c.key) + c.rule));
  }
}

FsmParseOptions Strict() {
  FsmParseOptions strict;
  strict.allow_extra_parameters = false;
  return strict;
}

TEST(FsmStringError, ExtraBehaviourParameterIsRejectedWhenStrict) {
  const std::string s = "--nstates 1 --s0 1 --rwm0 20 --phe0 0";
  EXPECT_EQ(ErrorOf(s, Strict()),
            "FSM string, token 5 ('--rwm0' at character 20): extra parameter: "
            "behaviour 1 (Stop) of state 0 takes no rwm");
  const std::string t = "--nstates 1 --s0 0 --rwm0 20 --vel0 1.0 --phe0 0";
  EXPECT_THAT(ErrorOf(t, Strict()), HasSubstr(At(t, 7, "--vel0") +
                                    "extra parameter: behaviour 0 (Exploration) of state 0 "
                                    "takes no vel"));
  const std::string u = "--nstates 1 --s0 5 --clr0 2 --fov0 0 --phe0 0";
  EXPECT_THAT(ErrorOf(u, Strict()),
              HasSubstr(At(u, 5, "--clr0") + "extra parameter: behaviour 5 "
                                             "(Go-to-Pheromone) of state 0 takes no clr"));
}

TEST(FsmStringError, ExtraConditionParameterIsRejectedWhenStrict) {
  const std::string s =
      "--nstates 2 --s0 1 --phe0 0 --n0 1 --n0x0 0 --c0x0 6 --p0x0 0.5 --l0x0 3 --f0x0 0 "
      "--s1 1 --phe1 0 --n1 1 --n1x0 0 --c1x0 0 --p1x0 0.5 --f1x0 1";
  EXPECT_THAT(ErrorOf(s, Strict()), HasSubstr(At(s, 15, "--l0x0") +
                                    "extra parameter: condition 6 (Pheromone-Detected) of "
                                    "transition 0x0 takes no l"));
}

TEST(FsmString, ExtraParametersIgnoredWithWarningsByDefault) {
  const std::string s =
      "--nstates 2 --s0 1 --rwm0 20 --phe0 0 --n0 1 --n0x0 0 --c0x0 6 --p0x0 0.5 --l0x0 3 "
      "--f0x0 0 --s1 1 --phe1 0 --n1 1 --n1x0 0 --c1x0 0 --p1x0 0.5 --f1x0 1";
  const FsmParseOptions options;  // the default: as the original, ignore them
  std::vector<std::string> warnings;
  const FsmSpec spec = parse_fsm(s, options, &warnings);
  ASSERT_EQ(warnings.size(), 3u);
  EXPECT_THAT(warnings[0], HasSubstr(At(s, 5, "--rwm0") + "ignored extra parameter: behaviour "
                                                          "1 (Stop) of state 0 takes no rwm"));
  EXPECT_THAT(warnings[1], HasSubstr(At(s, 17, "--l0x0") + "ignored extra parameter"));
  EXPECT_THAT(warnings[2], HasSubstr(At(s, 33, "--f1x0") + "ignored extra parameter: condition "
                                                           "0 (Black-Floor) of transition 1x0"));
  EXPECT_EQ(to_fsm_string(spec),
            "--nstates 2 --s0 1 --phe0 0 --n0 1 --n0x0 0 --c0x0 6 --p0x0 0.5 --f0x0 0 --s1 1 "
            "--phe1 0 --n1 1 --n1x0 0 --c1x0 0 --p1x0 0.5");
  // Without a warnings vector it still parses; extras must still be well formed.
  EXPECT_EQ(parse_fsm(s, options), spec);
  std::string bad = s;
  bad.replace(bad.find("--rwm0 20"), 9, "--rwm0 200");
  EXPECT_THAT(ErrorOf(bad, options), HasSubstr("rwm 200 out of range 1..100"));
}

TEST(FsmStringError, TransitionsInAOneStateMachine) {
  const std::string s = kOneStop + " --n0 1";
  EXPECT_EQ(ErrorOf(s),
            "FSM string, token 7 ('--n0' at character 29): a 1-state machine "
            "(--nstates 1) has no transitions");
  const std::string t = kOneStop + " --c0x0 4";
  EXPECT_THAT(ErrorOf(t), HasSubstr(At(t, 7, "--c0x0") + "a 1-state machine"));
  // Not an "extra": rejected whatever the options.
  EXPECT_THAT(ErrorOf(s, Strict()), HasSubstr("a 1-state machine (--nstates 1) has no transitions"));
}

TEST(FsmStringError, PositionsCountFromTheOriginalStringWithAnyWhitespace) {
  const std::string s = "  --nstates\t1\n\n --s0   1 --phe0 0  --foo 1";
  EXPECT_THAT(ErrorOf(s), HasSubstr("FSM string, token 7 ('--foo' at character 36): unknown key"));
}

TEST(FsmStringError, ArgvPositionsNameTheArgument) {
  EXPECT_THAT(ErrorOfArgv({"--nstates", "1", "--s0", "1", "--foo0", "2"}),
              HasSubstr("FSM arguments, token 5 ('--foo0', argument 5): unknown key"));
  EXPECT_THAT(ErrorOfArgv({"--nstates 1", "--s0 1 --foo0 2"}),
              HasSubstr("FSM arguments, token 5 ('--foo0' in argument 2 at character 8): "
                        "unknown key"));
  EXPECT_EQ(ErrorOfArgv({}), "FSM arguments: missing --nstates");
  EXPECT_THAT(ErrorOfArgv({"--nstates", "1", "--s0", "1", "--phe0"}),
              HasSubstr("FSM arguments, token 5 ('--phe0', argument 5): key without a value"));
}

TEST(FsmStringError, NonBreakingSpacesAndOtherNonAsciiAreNamed) {
  // "--s0\u00A01": pasted from a document, the two look like one token.
  const std::string s = "--nstates 1 --s0\xC2\xA0" "1 --phe0 0";
  EXPECT_THAT(ErrorOf(s), HasSubstr("token 3 ('--s0\xC2\xA0" "1' at character 13): contains a "
                                    "non-breaking space (U+00A0) at byte 5 of the token: "
                                    "separate keys and values with plain spaces"));
  const std::string t = "--nstates 1 --s0 1 --phe0 0\xC3\xA9";
  EXPECT_THAT(ErrorOf(t), HasSubstr("token 6 ('0\xC3\xA9' at character 27): contains a non-ASCII "
                                    "character at byte 2 of the token"));
}

TEST(FsmStringError, LongTokensAreShortenedInMessages) {
  const std::string s = kOneStop + " --" + std::string(500, 'z') + " 1";
  const std::string e = ErrorOf(s);
  EXPECT_THAT(e, HasSubstr("token 7 ('--" + std::string(35, 'z') + "...' at character 29)"));
  EXPECT_LT(e.size(), 400u);
}

// A key outside the part where the original looks for it: the original would not find it
// ("Missing Parameter"), find another, or read parts out of order (undefined behaviour).
TEST(FsmStringError, KeysOutsideTheirPartAreRefusedWithThePart) {
  // --rwm0 after --s1.
  const std::string a =
      "--nstates 2 --s0 0 --phe0 0 --n0 1 --n0x0 0 --c0x0 4 --p0x0 0.5 --s1 1 --phe1 0 --rwm0 5";
  EXPECT_EQ(ErrorOf(a), At(a, 19, "--rwm0") +
                            "outside state 0's part of the string (tokens 3..14, from --s0 up "
                            "to --s1): the original AutoMoDe reads a state's keys only there");
  // --p0x0 before its --n0x0 (inside state 0, outside transition 0x0).
  const std::string b =
      "--nstates 2 --s0 1 --phe0 0 --n0 1 --p0x0 0.5 --n0x0 0 --c0x0 4 --s1 1 --phe1 0";
  EXPECT_EQ(ErrorOf(b), At(b, 9, "--p0x0") +
                            "outside transition 0x0's part of the string (tokens 11..14, from "
                            "--n0x0): the original AutoMoDe reads a transition's condition keys "
                            "only there");
  // A condition key of transition 0x0 after --n0x1.
  const std::string c =
      "--nstates 2 --s0 1 --phe0 0 --n0 2 --n0x0 0 --n0x1 0 --c0x1 4 --p0x1 0.5 --c0x0 4 "
      "--p0x0 0.5 --s1 1 --phe1 0";
  EXPECT_THAT(ErrorOf(c), HasSubstr(At(c, 17, "--c0x0") + "outside transition 0x0's part"));
  // States out of order.
  const std::string d = "--nstates 2 --s1 1 --phe1 0 --s0 1 --phe0 0";
  EXPECT_EQ(ErrorOf(d), At(d, 3, "--s1") + "--s1 comes before --s0 (token 7): the original "
                                           "AutoMoDe reads the states in ascending order, each "
                                           "from its --s<i> up to the next one");
  // Transitions out of order.
  const std::string e =
      "--nstates 2 --s0 1 --phe0 0 --n0 2 --n0x1 0 --c0x1 4 --p0x1 0.5 --n0x0 0 --c0x0 4 "
      "--p0x0 0.5 --s1 1 --phe1 0";
  EXPECT_THAT(ErrorOf(e), HasSubstr(At(e, 9, "--n0x1") + "--n0x1 comes before --n0x0 (token 15)"));
  // A key before the first state.
  const std::string f = "--phe0 0 --nstates 1 --s0 1";
  EXPECT_THAT(ErrorOf(f), HasSubstr(At(f, 1, "--phe0") + "outside state 0's part of the string "
                                                         "(tokens 5..6, from --s0 on)"));
}

// The four FSMs of the original scenario files (experiments-loop-functions, branch habanero,
// scenarios/phormica/hab*.argos), verbatim, whitespace as in the files.
const std::vector<std::string>& ScenarioFsms() {
  static const std::vector<std::string> fsms = {
      // habAggregation.argos
      "--nstates 4 --s0 1 --phe0 0 --n0 3 --n0x0 0 --c0x0 4 --p0x0 0.82 --n0x1 2 --c0x1 3 "
      "--p0x1 0.47 --n0x2 0 --c0x2 0 --p0x2 0.3 --s1 5 --fov1 1 --vel1 1.0 --phe1 0 --n1 1 "
      "--n1x0 1 --c1x0 2 --p1x0 0.8 --s2 5 --fov2 1 --vel2 1.0 --phe2 0 --n2 2 --n2x0 0 --c2x0 6 "
      "--p2x0 0.52 --f2x0 0 --n2x1 1 --c2x1 5 --p2x1 0.42 --f2x1 1 --l2x1 3 --s3 1 --phe3 2 "
      "--n3 4 --n3x0 2 --c3x0 4 --p3x0 0.82 --n3x1 0 --c3x1 3 --p3x1 0.44 --n3x2 0 --c3x2 6 "
      "--p3x2 0.42 --f3x2 1 --n3x3 1 --c3x3 1 --p3x3 0.46",
      // habDecision.argos
      " --nstates 4 --s0 5 --fov0 1 --vel0 1.0 --phe0 0 --n0 1 --n0x0 0 --c0x0 5 --p0x0 0.04 "
      "--f0x0 0 --l0x0 2 --s1 4 --phe1 2 --n1 1 --n1x0 1 --c1x0 5 --p1x0 0.65 --f1x0 0 --l1x0 2 "
      "--s2 3 --fov2 1 --vel2 1.0 --clr2 3 --phe2 1 --n2 1 --n2x0 1 --c2x0 3 --p2x0 0.67 --s3 5 "
      "--fov3 1 --vel3 1.0 --phe3 2 --n3 3 --n3x0 2 --c3x0 6 --p3x0 0.62 --f3x0 0 --n3x1 2 "
      "--c3x1 3 --p3x1 0.45 --n3x2 0 --c3x2 5 --p3x2 0.57 --f3x2 1 --l3x2 2\n    ",
      // habRendezvous.argos (written over several lines there)
      " --nstates 3 \n      --s0 3 --fov0 1 --vel0 1.0 --phe0 2 --clr0 2 --n0 2 --n0x0 0 "
      "--c0x0 5 --p0x0 0.99 --f0x0 1 --l0x0 3 --n0x1 0 --c0x1 6 --p0x1 0.95 --f0x1 1 \n"
      "      --s1 2 --fov1 1 --vel1 1.0 --phe1 2 --clr1 2 --n1 1 --n1x0 1 --c1x0 0 --p1x0 0.97 "
      "\n      --s2 1 --phe2 2\n    ",
      // habStop.argos
      "--nstates 2 \n      --s0 0 --rwm0 10 --phe0 0 --n0 1 --n0x0 0 --c0x0 1 --p0x0 0.9 "
      "\n      --s1 1 --phe1 1",
  };
  return fsms;
}

TEST(FsmString, TheOriginalScenarioFsmsAreReadWithTheirMeaning) {
  std::vector<FsmSpec> specs;
  for (const std::string& s : ScenarioFsms()) {
    SCOPED_TRACE(s);
    std::vector<std::string> warnings;
    specs.push_back(parse_fsm(s, {}, &warnings));
    EXPECT_TRUE(warnings.empty()) << warnings.front();
    // Written back, the string reads to the same machine (and only keys the original reads).
    EXPECT_EQ(parse_fsm(to_fsm_string(specs.back()), Strict()), specs.back());
  }
  // RENDEZVOUS POINT: state 2 (Stop, thick trail) has no --n2: absorbing.
  const FsmSpec& rv = specs[2];
  ASSERT_EQ(rv.states.size(), 3u);
  EXPECT_EQ(rv.states[0].behaviour.id, BehaviourId::kAvoidColour);
  EXPECT_EQ(rv.states[0].behaviour.colour, TargetColour::kGreen);
  ASSERT_EQ(rv.states[0].transitions.size(), 2u);
  EXPECT_EQ(rv.states[0].transitions[0].destination, 1);
  EXPECT_EQ(rv.states[0].transitions[1].destination, 1);
  EXPECT_EQ(rv.states[1].transitions[0].destination, 2);  // index 1 among {0, 2}
  EXPECT_EQ(rv.states[1].transitions[0].condition.id, ConditionId::kBlackFloor);
  EXPECT_EQ(rv.states[2].behaviour.id, BehaviourId::kStop);
  EXPECT_EQ(rv.states[2].behaviour.trail, PheromoneTrail::kThick);
  EXPECT_TRUE(rv.states[2].transitions.empty());
  EXPECT_THAT(to_fsm_string(rv), ::testing::EndsWith("--s2 1 --phe2 2"));
  // STOP: explore until a gray floor (p 0.9), then stop laying a thin trail for ever.
  const FsmSpec& st = specs[3];
  ASSERT_EQ(st.states.size(), 2u);
  EXPECT_EQ(st.states[0].behaviour.random_walk, 10);
  EXPECT_EQ(st.states[0].transitions[0].condition.id, ConditionId::kGrayFloor);
  EXPECT_EQ(st.states[0].transitions[0].condition.probability, 0.9);
  EXPECT_TRUE(st.states[1].transitions.empty());
  EXPECT_EQ(st.states[1].behaviour.trail, PheromoneTrail::kThin);
  EXPECT_EQ(to_fsm_string(st), "--nstates 2 --s0 0 --rwm0 10 --phe0 0 --n0 1 --n0x0 0 --c0x0 1 "
                               "--p0x0 0.9 --s1 1 --phe1 1");
  // AGGREGATION and DECISION MAKING are canonical apart from whitespace and the order of keys
  // within a part (the file writes --f2x1 before --l2x1): the same pairs.
  const auto pairs = [](const std::string& text) {
    const std::vector<std::string> t = Split(text);
    std::vector<std::string> p;
    for (std::size_t i = 0; i + 1 < t.size(); i += 2) p.push_back(t[i] + " " + t[i + 1]);
    std::sort(p.begin(), p.end());
    return p;
  };
  EXPECT_EQ(pairs(to_fsm_string(specs[0])), pairs(ScenarioFsms()[0]));
  EXPECT_EQ(pairs(to_fsm_string(specs[1])), pairs(ScenarioFsms()[1]));
  EXPECT_EQ(specs[1].states[2].behaviour.colour, TargetColour::kBlue);
  EXPECT_EQ(specs[1].states[2].transitions[0].condition.id, ConditionId::kFixedProbabilityAlt);
}

// Keys the original builder looks for although no Habanero module reads them.
TEST(FsmString, KeysOfModulesHabaneroLacksAreIgnoredWithWarnings) {
  const std::string s =
      "--nstates 2 --s0 1 --att0 2.5 --phe0 0 --rep0 1 --cle0 3 --n0 1 --n0x0 0 --c0x0 4 "
      "--p0x0 0.5 --w0x0 3.0 --s1 1 --phe1 0";
  std::vector<std::string> warnings;
  const FsmSpec spec = parse_fsm(s, {}, &warnings);
  ASSERT_EQ(warnings.size(), 4u);
  EXPECT_THAT(warnings[0], HasSubstr(At(s, 5, "--att0") + "ignored extra parameter: no Habanero "
                                                          "module reads att"));
  EXPECT_THAT(warnings[3], HasSubstr(At(s, 21, "--w0x0") + "ignored extra parameter"));
  EXPECT_EQ(to_fsm_string(spec), "--nstates 2 --s0 1 --phe0 0 --n0 1 --n0x0 0 --c0x0 4 --p0x0 0.5 "
                                 "--s1 1 --phe1 0");
  EXPECT_THAT(ErrorOf(s, Strict()), HasSubstr(At(s, 5, "--att0") + "extra parameter"));
  EXPECT_THAT(ErrorOf("--nstates 1 --s0 1 --phe0 0 --att0 x"),
              HasSubstr("value 'x' is not a real number"));
}

// ---------------------------------------------------------------------------------------------
// Writing an invalid spec.

TEST(FsmSpecValidate, NamesTheFieldValueAndRule) {
  const FsmSpec good = parse_fsm(kReferenceExample);
  const auto error_of = [](const FsmSpec& spec) -> std::string {
    try {
      to_fsm_string(spec);
    } catch (const FsmError& e) {
      return e.what();
    }
    ADD_FAILURE() << "accepted";
    return "";
  };
  const auto error_of_none = [](const FsmSpec& spec) -> std::string {
    try {
      return to_fsm_string(spec);
    } catch (const FsmError& e) {
      ADD_FAILURE() << e.what();
    }
    return "";
  };
  FsmSpec s = good;
  s.states[0].transitions[0].destination = 0;
  EXPECT_EQ(error_of(s),
            "FSM spec: states[0].transitions[0].destination = 0 must be another "
            "state of 0..2");
  s = good;
  s.states[1].transitions[0].destination = 3;
  EXPECT_THAT(error_of(s), HasSubstr("states[1].transitions[0].destination = 3"));
  s = good;
  s.states[1].behaviour.velocity = 0.0;
  EXPECT_EQ(error_of(s), "FSM spec: states[1].behaviour.velocity = 0 out of range (0, 1]");
  s = good;
  s.states[0].transitions[1].condition.probability = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THAT(error_of(s),
              HasSubstr("states[0].transitions[1].condition.probability = nan out of range"));
  s = good;
  s.states[0].behaviour.random_walk = 101;
  EXPECT_THAT(error_of(s), HasSubstr("states[0].behaviour.random_walk = 101 out of range 1..100"));
  s = good;
  s.states[2].transitions.resize(5, s.states[2].transitions[0]);
  EXPECT_THAT(error_of(s), HasSubstr("states[2].transitions.size() = 5 out of range 0..4"));
  s = good;
  s.states[2].transitions.clear();  // absorbing: valid, written without --n2
  EXPECT_THAT(error_of_none(s), ::testing::EndsWith("--s2 1 --phe2 2"));
  s = good;
  s.states.resize(1);
  EXPECT_THAT(error_of(s), HasSubstr("must be 0 in a 1-state machine"));
  s.states.clear();
  EXPECT_THAT(error_of(s), HasSubstr("states.size() = 0 out of range 1..4"));
  s = good;
  s.states.resize(5);
  EXPECT_THAT(error_of(s), HasSubstr("states.size() = 5 out of range 1..4"));
  s = good;
  s.states[0].transitions[0].condition.colour = static_cast<TargetColour>(1);
  EXPECT_THAT(error_of(s), HasSubstr("condition.colour = 1 out of range 2..3"));
  s = good;
  s.states[2].behaviour.id = static_cast<BehaviourId>(9);
  EXPECT_THAT(error_of(s), HasSubstr("states[2].behaviour.id = 9 out of range 0..6"));
}

}  // namespace
}  // namespace habanero::automode
