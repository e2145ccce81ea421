#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "automode/fsm_spec.h"
#include "automode/fsm_string.h"
#include "design/param_space.h"
#include "core/error.h"
#include "core/random.h"

namespace habanero::automode {
namespace {

using ::testing::HasSubstr;

constexpr int kSamples = 4000;

// docs/original.md §3 on one line.
constexpr const char* kReferenceExample =
    "--nstates 3 --s0 0 --rwm0 20 --phe0 0 --n0 2 --n0x0 0 --c0x0 5 --p0x0 0.9 --l0x0 3 "
    "--f0x0 1 --n0x1 1 --c0x1 6 --p0x1 0.5 --f0x1 0 --s1 2 --clr1 3 --fov1 1 --vel1 1.0 "
    "--phe1 2 --n1 1 --n1x0 1 --c1x0 0 --p1x0 0.8 --s2 1 --phe2 2 --n2 1 --n2x0 0 --c2x0 4 "
    "--p2x0 0.05";

std::optional<double> Get(const ParamSpace& space, const Configuration& c, const std::string& n) {
  return c.values[space.index(n)];
}

bool In(const std::optional<double>& v, std::initializer_list<double> set) {
  if (!v) return false;
  for (double x : set) {
    if (*v == x) return true;
  }
  return false;
}

// The conditions of docs/original.md §4, written out by name, independently of the space's
// condition structures: whether parameter `name` must be active in `c`.
bool ExpectedActive(const ParamSpace& space, const Configuration& c, const std::string& name) {
  const double n = *Get(space, c, "NumStates");
  if (name == "NumStates") return true;
  for (int i = 0; i < 4; ++i) {
    const std::string si = std::to_string(i);
    const std::optional<double> s = Get(space, c, "S" + si);
    if (name == "S" + si) return n > i;
    if (name == "RWM" + si) return In(s, {0});
    if (name == "FOV" + si || name == "VEL" + si) return In(s, {2, 3, 5, 6});
    if (name == "CLR" + si) return In(s, {2, 3});
    if (name == "PHE" + si) return s.has_value();
    if (name == "NumConnections" + si) return n > std::max(1, i);
    const std::optional<double> k = Get(space, c, "NumConnections" + si);
    for (int j = 0; j < 4; ++j) {
      const std::string ij = si + "x" + std::to_string(j);
      const bool transition = k && *k > j;
      const std::optional<double> cond = Get(space, c, "C" + ij);
      if (name == "N" + ij || name == "C" + ij) return transition;
      if (name == "P" + ij) return cond.has_value();
      if (name == "F" + ij) return In(cond, {5, 6});
      if (name == "L" + ij) return In(cond, {5});
    }
  }
  ADD_FAILURE() << "unknown parameter " << name;
  return false;
}

TEST(HabaneroSpace, Has105TunedParametersAndFourConstantVelocities) {
  const ParamSpace space = habanero_param_space();
  EXPECT_EQ(space.size(), 109);
  EXPECT_EQ(space.variable_count(), 105);
  std::vector<std::string> fixed;
  for (const ParamDef& d : space.params()) {
    if (d.is_fixed()) {
      fixed.push_back(d.name);
      EXPECT_EQ(d.values.front(), 1.0);
    }
  }
  EXPECT_THAT(fixed, ::testing::ElementsAre("VEL0", "VEL1", "VEL2", "VEL3"));
  EXPECT_EQ(space.param(0).name, "NumStates");
  EXPECT_EQ(space.param(0).command_switch, "--nstates ");
  EXPECT_EQ(space.param(space.index("N2x3")).command_switch, "--n2x3 ");
  EXPECT_EQ(space.param(space.index("NumConnections1")).command_switch, "--n1 ");
  EXPECT_THROW(space.index("N4x0"), core::UsageError);
}

TEST(HabaneroSpace, DestinationDomainDependsOnNumStates) {
  const ParamSpace space = habanero_param_space();
  const int n = space.index("N1x2");
  EXPECT_TRUE(space.param(n).is_dependent());
  EXPECT_DOUBLE_EQ(space.nominal_range(n), 2.0);  // widest: NumStates = 4 → [0, 2]
  for (int states = 2; states <= 4; ++states) {
    Configuration c;
    c.values.assign(space.size(), std::nullopt);
    c.values[0] = states;
    const auto [lower, upper] = space.domain(n, c);
    EXPECT_EQ(lower, 0.0);
    EXPECT_EQ(upper, states - 2.0);
  }
}

TEST(HabaneroSpace, SampledConfigurationsAreValidAndRespectConditions) {
  const ParamSpace space = habanero_param_space();
  core::RandomStream random(7, "test/param_space");
  std::map<std::string, std::set<double>> seen;
  for (int s = 0; s < kSamples; ++s) {
    const Configuration c = space.sample_uniform(random);
    ASSERT_NO_THROW(space.validate(c)) << space.describe(c);
    for (int p = 0; p < space.size(); ++p) {
      const ParamDef& def = space.param(p);
      const bool expected = ExpectedActive(space, c, def.name);
      ASSERT_EQ(c.values[p].has_value(), expected) << def.name << " in " << space.describe(c);
      ASSERT_EQ(space.active(p, c), expected) << def.name;
      if (!c.values[p]) continue;
      seen[def.name].insert(*c.values[p]);
      if (def.type == ParamType::kReal) {
        // irace's default digits = 4.
        const double scaled = *c.values[p] * 1e4;
        ASSERT_NEAR(scaled, std::round(scaled), 1e-6) << def.name;
      }
    }
    // The destination index never exceeds NumStates - 2 (the dependent domain).
    const double n = *Get(space, c, "NumStates");
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j < 4; ++j) {
        const auto d = Get(space, c, "N" + std::to_string(i) + "x" + std::to_string(j));
        if (d) {
          ASSERT_LE(*d, n - 2);
        }
      }
    }
  }
  // Every value of every categorical and the ends of the integer domains are reached.
  EXPECT_EQ(seen["NumStates"], (std::set<double>{1, 2, 3, 4}));
  EXPECT_EQ(seen["S3"], (std::set<double>{0, 1, 2, 3, 4, 5, 6}));
  EXPECT_EQ(seen["C3x3"], (std::set<double>{0, 1, 2, 3, 4, 5, 6}));
  EXPECT_EQ(seen["L2x1"], (std::set<double>{2, 3}));
  EXPECT_EQ(seen["N0x0"], (std::set<double>{0, 1, 2}));
  EXPECT_EQ(seen["N3x3"], (std::set<double>{0, 1, 2}));
  EXPECT_EQ(*seen["RWM0"].begin(), 1.0);
  EXPECT_EQ(*seen["RWM0"].rbegin(), 100.0);
  EXPECT_EQ(seen["VEL1"], (std::set<double>{1.0}));
}

TEST(HabaneroSpace, SamplingIsUniformOverNumStates) {
  const ParamSpace space = habanero_param_space();
  core::RandomStream random(11, "test/param_space/uniform");
  std::map<double, int> count;
  for (int s = 0; s < kSamples; ++s) ++count[*space.sample_uniform(random).values[0]];
  // Each share is 0.25 with a standard error of 0.0068; ±0.035 is five of them.
  for (const auto& [states, k] : count) EXPECT_NEAR(k / double(kSamples), 0.25, 0.035) << states;
}

TEST(HabaneroSpace, SamplingIsDeterministicForASeed) {
  const ParamSpace space = habanero_param_space();
  core::RandomStream a(3, "x"), b(3, "x"), c(4, "x");
  bool differs = false;
  for (int s = 0; s < 50; ++s) {
    const Configuration ca = space.sample_uniform(a);
    EXPECT_EQ(ca, space.sample_uniform(b));
    differs = differs || !(ca == space.sample_uniform(c));
  }
  EXPECT_TRUE(differs);
}

TEST(HabaneroSpace, EverySampleRoundTripsThroughTheFsmString) {
  const ParamSpace space = habanero_param_space();
  core::RandomStream random(19, "test/param_space/round_trip");
  for (int s = 0; s < kSamples; ++s) {
    const Configuration c = space.sample_uniform(random);
    const std::string text = to_fsm_string(space, c);
    FsmSpec parsed;
    ASSERT_NO_THROW(parsed = parse_fsm(text)) << text;
    ASSERT_EQ(parsed, to_fsm_spec(space, c)) << text;
    ASSERT_EQ(from_fsm_spec(space, parsed), c) << text;
    // The irace-style command line (parameter order) is accepted too and means the same.
    ASSERT_EQ(parse_fsm(space.command_line(c)), parsed) << space.command_line(c);
  }
}

TEST(HabaneroSpace, ReferenceExampleDecodesAsDocumented) {
  const ParamSpace space = habanero_param_space();
  const Configuration c = from_fsm_spec(space, parse_fsm(kReferenceExample));
  EXPECT_EQ(*Get(space, c, "NumStates"), 3);
  EXPECT_EQ(*Get(space, c, "S1"), 2);
  EXPECT_EQ(*Get(space, c, "N0x0"), 0);  // state 0 → state 1 is index 0 among {1, 2}
  EXPECT_EQ(*Get(space, c, "N1x0"), 1);  // state 1 → state 2 is index 1 among {0, 2}
  EXPECT_EQ(*Get(space, c, "N2x0"), 0);  // state 2 → state 0
  EXPECT_EQ(*Get(space, c, "P2x0"), 0.05);
  EXPECT_EQ(*Get(space, c, "VEL1"), 1.0);
  EXPECT_FALSE(Get(space, c, "L0x1").has_value());  // Pheromone-Detected has no colour
  EXPECT_FALSE(Get(space, c, "NumConnections3").has_value());
  EXPECT_EQ(to_fsm_string(space, c), kReferenceExample);
  EXPECT_THAT(space.command_line(c), HasSubstr("--s1 2 --fov1 1 --vel1 1.0 --clr1 3 --phe1 2"));
}

TEST(HabaneroSpace, OneStateMachineHasNoConnections) {
  const ParamSpace space = habanero_param_space();
  const Configuration c = from_fsm_spec(space, parse_fsm("--nstates 1 --s0 4 --phe0 1"));
  for (int p = 0; p < space.size(); ++p) {
    const std::string& name = space.param(p).name;
    const bool set = name == "NumStates" || name == "S0" || name == "PHE0";
    EXPECT_EQ(c.values[p].has_value(), set) << name;
  }
}

TEST(HabaneroSpace, VelocityOtherThanTheConstantIsRejected) {
  const ParamSpace space = habanero_param_space();
  const FsmSpec spec = parse_fsm("--nstates 1 --s0 5 --fov0 1 --vel0 0.5 --phe0 0");
  try {
    from_fsm_spec(space, spec);
    FAIL() << "expected a UsageError";
  } catch (const core::UsageError& e) {
    EXPECT_THAT(e.what(), HasSubstr("velocity = 0.5"));
    EXPECT_THAT(e.what(), HasSubstr("VEL0"));
  }
}

TEST(HabaneroSpace, ValidateNamesTheOffendingParameter) {
  const ParamSpace space = habanero_param_space();
  const Configuration good = from_fsm_spec(space, parse_fsm(kReferenceExample));
  Configuration c = good;
  c.values[space.index("RWM1")] = 5;  // state 1 is Go-to-Colour
  EXPECT_THAT([&] { space.validate(c); }, ::testing::ThrowsMessage<core::UsageError>(
                                              HasSubstr("RWM1 = 5 is set but inactive")));
  c = good;
  c.values[space.index("N0x1")] = 2;  // 3 states: indices 0..1
  EXPECT_THAT([&] { space.validate(c); }, ::testing::ThrowsMessage<core::UsageError>(
                                              HasSubstr("N0x1 = 2 out of range [0, 1]")));
  c = good;
  c.values[space.index("P0x0")].reset();
  EXPECT_THAT([&] { space.validate(c); }, ::testing::ThrowsMessage<core::UsageError>(
                                              HasSubstr("P0x0 is active but has no value")));
  c = good;
  c.values[space.index("S0")] = 7;
  EXPECT_THROW(space.validate(c), core::UsageError);
  EXPECT_THROW(to_fsm_spec(space, c), core::UsageError);
}

TEST(ParamSpace, RejectsReferencesToLaterParameters) {
  ParamDef a;
  a.name = "a";
  a.values = {0, 1};
  a.condition = ParamCondition::in(1, {0});
  ParamDef b;
  b.name = "b";
  b.values = {0, 1};
  EXPECT_THAT(
      [&] {
        ParamSpace({a, b});
      },
      ::testing::ThrowsMessage<core::UsageError>(HasSubstr("a: its condition refers")));
  ParamDef r;
  r.name = "r";
  r.type = ParamType::kReal;
  r.lower = ParamBound::fixed(1.0);
  r.upper = ParamBound::fixed(0.0);
  EXPECT_THAT([&] { ParamSpace({r}); },
              ::testing::ThrowsMessage<core::UsageError>(HasSubstr("r: empty domain")));
  EXPECT_THROW(ParamSpace({b, b}), core::UsageError);
}

}  // namespace
}  // namespace habanero::automode
