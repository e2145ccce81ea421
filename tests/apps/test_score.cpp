// `habanero score`: a mission's objective from a recorded run. A simulated run written as a
// tracking log (simulate --tracking-out, --events-out) and scored gives the simulator's own
// score in all four missions; bad logs and events files are refused with file and line.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "tests/apps/run_habanero.h"

namespace {

using ::testing::HasSubstr;
namespace fs = std::filesystem;
using habanero::test::run;
using habanero::test::slurp;

fs::path scratch(const std::string& name) { return habanero::test::scratch_file("score", name); }

std::string controller_of(const std::string& mission) {
  std::ifstream in(std::string(HABANERO_MODELS_DIR) + "/designs/" + mission + ".txt");
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("--nstates", 0) == 0) return line;
  }
  return "";
}

struct Case {
  std::string mission, profile;
};

class ScoreOfASimulatedRun : public ::testing::TestWithParam<Case> {};

TEST_P(ScoreOfASimulatedRun, EqualsTheSimulatorsScore) {
  const auto& c = GetParam();
  const auto log = scratch(c.mission + "-" + c.profile + ".csv");
  const auto events = scratch(c.mission + "-" + c.profile + "-events.csv");
  const std::string fsm = controller_of(c.mission);
  ASSERT_FALSE(fsm.empty());
  const auto sim = run("simulate --mission " + c.mission + " --profile " + c.profile +
                       " --fsm '" + fsm + "' --seed 3 --json --tracking-out " + log.string() +
                       " --events-out " + events.string());
  ASSERT_EQ(sim.code, 0) << sim.out;
  const auto simulated = nlohmann::json::parse(sim.out);
  const auto scored = run("score --mission " + c.mission + " --tracking " + log.string() +
                          " --events " + events.string() + " --json");
  ASSERT_EQ(scored.code, 0) << scored.out;
  const auto j = nlohmann::json::parse(scored.out);
  EXPECT_EQ(j["score"].get<double>(), simulated["score"].get<double>()) << c.mission;
  EXPECT_EQ(j["steps"], simulated["steps"]);
  EXPECT_EQ(j["robots"], simulated["robots"]);
  EXPECT_EQ(j["sense"], simulated["sense"]);
  EXPECT_EQ(j["warnings"], 0) << j["warning_messages"].dump();
}

INSTANTIATE_TEST_SUITE_P(
    AllMissions, ScoreOfASimulatedRun,
    ::testing::Values(Case{"aggregation", "abstract"}, Case{"decision-making", "abstract"},
                      Case{"rendezvous-point", "abstract"}, Case{"stop", "abstract"},
                      Case{"stop", "physics"}, Case{"decision-making", "physics"}),
    [](const auto& param_info) {
      std::string n = param_info.param.mission + "_" + param_info.param.profile;
      for (char& ch : n) if (ch == '-') ch = '_';
      return n;
    });

// A tracker that samples every 0.3 s instead of every control step: the positions between
// are interpolated, the score stays close to the simulator's.
TEST(Score, ACoarserLogIsInterpolated) {
  const auto log = scratch("coarse-full.csv");
  const auto sim = run("simulate --mission aggregation --profile abstract --controller "
                       "random-walk --seed 5 --json --tracking-out " + log.string());
  ASSERT_EQ(sim.code, 0) << sim.out;
  const double simulated = nlohmann::json::parse(sim.out)["score"].get<double>();
  std::ifstream in(log);
  const auto coarse = scratch("coarse.csv");
  std::ofstream out(coarse);
  int n = 0;
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#' || line.rfind("time_s", 0) == 0) {
      out << line << "\n";
      continue;
    }
    // 8 robots a step: keep every third step's rows, and the last step's.
    const int step = n++ / 8;
    if (step % 3 == 0 || step == 1800) out << line << "\n";
  }
  out.close();
  const auto r = run("score --mission aggregation --tracking " + coarse.string() + " --json");
  ASSERT_EQ(r.code, 0) << r.out;
  const double scored = nlohmann::json::parse(r.out)["score"].get<double>();
  EXPECT_NE(scored, simulated);
  EXPECT_NEAR(scored, simulated, 0.01 * simulated);
}

TEST(Score, RefusalsNameTheFileAndLine) {
  const auto log = scratch("short.csv");
  std::ofstream(log) << "time_s,robot,x_m,y_m\n0,a,0,0\n0,b,0.1,0\n10,a,0,0\n10,b,0.2,0\n";
  // The mission lasts 180 s; the log covers 10.
  auto r = run("score --mission aggregation --tracking " + log.string());
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.out, HasSubstr("short.csv:4: robot 'a' is last seen at 10 s, before the run's "
                               "end (180 s"));
  r = run("score --mission aggregation --tracking " + log.string() + " --duration 10 --json");
  ASSERT_EQ(r.code, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["steps"], 100);
  // Two robots 0.1 m apart at the start and 0.2 m at 10 s: the mean over the steps of the
  // pair distance, 0.1 + 0.1 t / 10, summed over steps k = 1..100 (t = k / 10).
  double expected = 0;
  for (int k = 1; k <= 100; ++k) expected += 0.1 + 0.1 * (k / 10.0) / 10.0;
  EXPECT_NEAR(j["score"].get<double>(), expected, 1e-9);
  EXPECT_THAT(j["warning_messages"].dump(), HasSubstr("no pose between 0 s and 10 s"));
  EXPECT_THAT(j["warning_messages"].dump(), HasSubstr("the log tracks 2 robots"));
  // A robot seen only after the start.
  const auto late = scratch("late.csv");
  std::ofstream(late) << "time_s,robot,x_m,y_m\n0,a,0,0\n1,b,0,0\n10,a,0,0\n10,b,0,0\n";
  r = run("score --mission aggregation --tracking " + late.string() + " --duration 5");
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.out, HasSubstr("late.csv:3: robot 'b' is first seen at 1 s"));
  // STOP needs its event; a bad events file is located.
  r = run("score --mission stop --tracking " + log.string() + " --duration 10");
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.out, HasSubstr("give --events FILE with a row 'stop,<time_s>'"));
  const auto events = scratch("events.csv");
  std::ofstream(events) << "event,time_s\nstop,5\nstart,1\nstop,6\n";
  r = run("score --mission stop --tracking " + log.string() + " --duration 10 --events " +
          events.string());
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.out, HasSubstr("events.csv:3: unknown event 'start'"));
  EXPECT_THAT(r.out, HasSubstr("events.csv:4: a second 'stop' event (the first at line 2)"));
  // A damaged log: its line and rule.
  const auto bad = scratch("bad.csv");
  std::ofstream(bad) << "time_s,robot,x_m,y_m\n0,a,0,0\n1,a,nan,0\n2,a,0,0\n1.5,a,0,0\n";
  r = run("score --mission aggregation --tracking " + bad.string());
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.out, HasSubstr("bad.csv:3:"));
  EXPECT_THAT(r.out, HasSubstr("bad.csv:5: time 1.5 s of robot 'a' is not after"));
}

}  // namespace
