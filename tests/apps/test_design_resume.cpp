// `habanero design --resume` as a user meets it: a resumed design replays its journal instead of
// simulating again, a damaged journal is repaired (an incomplete last line) or refused with its
// line, design.json records the resolved models, and a resume that would not continue the same
// design (other flags, changed model files, an edited design.json) is refused.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "tests/apps/run_habanero.h"

namespace {

using ::testing::HasSubstr;
namespace fs = std::filesystem;

using habanero::test::Result;
using habanero::test::run;

fs::path scratch(const std::string& name) {
  const auto path = habanero::test::scratch_file("resume", name);
  fs::remove_all(path);
  return path;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

void spit(const fs::path& p, const std::string& text) {
  std::ofstream(p, std::ios::binary) << text;
}

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

// Complete evaluation rows of a journal ("id,seed,cost\n"): one per simulation that finished.
std::vector<std::string> journal_rows(const fs::path& journal) {
  const std::string text = slurp(journal);
  std::vector<std::string> rows;
  std::size_t at = 0;
  for (std::size_t nl; (nl = text.find('\n', at)) != std::string::npos; at = nl + 1) {
    const std::string l = text.substr(at, nl - at);
    if (!l.empty() && l[0] >= '0' && l[0] <= '9') rows.push_back(l);
  }
  return rows;
}

// "(R evaluations replayed from the journal, S simulated)" of design's summary line.
long simulated(const std::string& out) {
  std::smatch m;
  if (!std::regex_search(out, m, std::regex("replayed from the journal, ([0-9]+) simulated"))) {
    ADD_FAILURE() << "no count of simulated runs in: " << out;
    return -1;
  }
  return std::stol(m[1]);
}

const std::string kDesign =
    " design --mission stop --budget 1008 --seed 5 --profile abstract --duration 5 --quiet ";

// A finished design in a fresh folder.
fs::path finished_design(const std::string& name, const std::string& extra = "") {
  const auto d = scratch(name);
  const auto r = run(kDesign + extra + " -j 2 --out " + d.string());
  EXPECT_EQ(r.code, 0) << r.out;
  return d;
}

TEST(DesignResume, ReplaysEveryJournalRowAndSimulatesOnlyTheRest) {
  const auto whole = finished_design("whole");
  const long total = static_cast<long>(lines_of(slurp(whole / "evaluations.csv")).size()) - 1;
  // The race spends at most its budget; how much of it depends on the results (the model).
  ASSERT_GT(total, 900);
  ASSERT_LE(total, 1008);
  // The same design, killed hard once it has logged some evaluations.
  const auto cut = scratch("cut");
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    std::freopen("/dev/null", "w", stdout);
    std::freopen("/dev/null", "w", stderr);
    execl("/bin/sh", "sh", "-c",
          (std::string("exec ") + HABANERO_BINARY + kDesign + "-j 2 --out " + cut.string())
              .c_str(),
          static_cast<char*>(nullptr));
    _exit(127);
  }
  const auto journal = cut / "journal.csv";
  for (int i = 0; i < 2000; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
    if (fs::exists(journal) && fs::file_size(journal) > 8000) break;
  }
  kill(pid, SIGKILL);
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status)) << "the design finished before it could be killed";
  const long logged = static_cast<long>(journal_rows(journal).size());
  ASSERT_GT(logged, 0);
  ASSERT_LT(logged, total);

  const auto r = run("design --quiet -j 1 --resume " + cut.string());
  ASSERT_EQ(r.code, 0) << r.out;
  // Only the runs the journal lacked were simulated, each once, and each appended once.
  EXPECT_EQ(simulated(r.out), total - logged) << r.out;
  EXPECT_THAT(r.out, HasSubstr("(" + std::to_string(logged) + " evaluations replayed"));
  const auto rows = journal_rows(journal);
  EXPECT_EQ(static_cast<long>(rows.size()), total);
  std::set<std::string> keys;
  for (const auto& row : rows) keys.insert(row.substr(0, row.rfind(',')));
  EXPECT_EQ(static_cast<long>(keys.size()), total) << "an evaluation is in the journal twice";
  // And the design is the uninterrupted one, bit for bit.
  for (const char* f :
       {"evaluations.csv", "best.txt", "iterations.csv", "candidates.csv", "elites.csv"}) {
    EXPECT_EQ(slurp(whole / f), slurp(cut / f)) << f;
  }
}

TEST(DesignResume, ResumingAFinishedDesignSimulatesNothingAndKeepsItsJournal) {
  const auto d = finished_design("finished");
  const auto journal = slurp(d / "journal.csv");
  const auto evaluations = slurp(d / "evaluations.csv");
  const auto best = slurp(d / "best.txt");
  const auto r = run("design --quiet --resume " + d.string());
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_EQ(simulated(r.out), 0);
  const long total = static_cast<long>(lines_of(evaluations).size()) - 1;
  ASSERT_GT(total, 900);
  EXPECT_THAT(r.out, HasSubstr("(" + std::to_string(total) +
                               " evaluations replayed from the journal, 0 simulated)"));
  EXPECT_EQ(slurp(d / "journal.csv"), journal);
  EXPECT_EQ(slurp(d / "evaluations.csv"), evaluations);
  EXPECT_EQ(slurp(d / "best.txt"), best);
}

TEST(DesignResume, AnIncompleteLastLineIsDroppedWithAWarningAndSimulatedAgain) {
  const auto d = finished_design("truncated");
  const auto evaluations = slurp(d / "evaluations.csv");
  const auto journal = slurp(d / "journal.csv");
  const auto lines = lines_of(journal);
  // A crash mid-write: the last row lost its newline and its last digits.
  spit(d / "journal.csv", journal.substr(0, journal.size() - 4));
  const auto r = run("design --quiet --resume " + d.string());
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_THAT(r.out, HasSubstr("journal.csv:" + std::to_string(lines.size()) +
                               ": incomplete last line"));
  EXPECT_EQ(simulated(r.out), 1);
  EXPECT_EQ(slurp(d / "evaluations.csv"), evaluations);
  // The partial line is gone and the run simulated again is appended with the cost it had:
  // the journal is the uninterrupted one.
  EXPECT_EQ(slurp(d / "journal.csv"), journal);
}

// One kind of damage: how the journal is changed and what the refusal must say.
struct Damage {
  std::string name;
  int line;                 // the journal line changed, 0: a line appended at the end
  std::string replacement;  // "{ROW}": the original row at `line`; "{ID}" / "{SEED}" its fields
  std::string message;      // after "journal.csv:LINE: "
};

void PrintTo(const Damage& d, std::ostream* os) { *os << d.name; }

class DamagedJournal : public ::testing::TestWithParam<Damage> {};

std::string expand(std::string text, const std::string& row) {
  const auto c1 = row.find(','), c2 = row.rfind(',');
  const std::pair<const char*, std::string> keys[] = {
      {"{ROW}", row}, {"{ID}", row.substr(0, c1)}, {"{SEED}", row.substr(c1 + 1, c2 - c1 - 1)}};
  for (const auto& [key, value] : keys) {
    for (std::size_t at; (at = text.find(key)) != std::string::npos;) {
      text.replace(at, std::string(key).size(), value);
    }
  }
  return text;
}

TEST_P(DamagedJournal, IsRefusedWithItsLineAndExitCode2) {
  const Damage& damage = GetParam();
  const auto d = finished_design("damaged-" + damage.name);
  auto lines = lines_of(slurp(d / "journal.csv"));
  ASSERT_GT(lines.size(), 20u);
  int line = damage.line;
  std::string row = lines[static_cast<std::size_t>(line > 0 ? line - 1 : 9)];
  const std::string replacement = expand(damage.replacement, row);
  if (line > 0) {
    lines[static_cast<std::size_t>(line - 1)] = replacement;
  } else {
    lines.push_back(replacement);
    line = static_cast<int>(lines.size());
  }
  std::string text;
  for (const auto& l : lines) text += l + "\n";
  spit(d / "journal.csv", text);
  const auto r = run("design --quiet --resume " + d.string());
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_THAT(r.out, HasSubstr("journal.csv:" + std::to_string(line) + ": " +
                               expand(damage.message, row)));
  EXPECT_EQ(slurp(d / "journal.csv"), text) << "a refused journal is left as it was";
}

INSTANTIATE_TEST_SUITE_P(
    Refusals, DamagedJournal,
    ::testing::Values(
        Damage{"garbled", 5, "12,34", "'12,34' has 2 fields (every row is "
                                      "config_id,instance_seed,cost)"},
        Damage{"words", 6, "this is not a journal row",
               "'this is not a journal row' has 1 field (every row"},
        Damage{"nul", 7, std::string("3,\0\0\0,1", 7), "NUL byte at column 3 ("},
        Damage{"cost_abc", 8, "{ID},{SEED},abc",
               "cost 'abc' is not a finite number (a cost is a finite decimal number"},
        Damage{"cost_huge", 9, "{ID},{SEED},-1e308",
               "cost '-1e308' is out of range (|cost| <= 1e15"},
        Damage{"cost_nan", 10, "{ID},{SEED},nan", "cost 'nan' is not a finite number"},
        Damage{"cost_inf", 11, "{ID},{SEED},inf", "cost 'inf' is not a finite number"},
        Damage{"seed_as_double", 12, "{ID},1.4893072281008372e+19,5",
               "instance seed '1.4893072281008372e+19' is not an integer"},
        Damage{"id_zero", 13, "0,{SEED},5", "configuration id '0' is not a positive integer"},
        Damage{"unknown_id", 14, "99999,{SEED},5",
               "unknown configuration id 99999: the design has made configurations 1.."},
        Damage{"unknown_id_appended", 0, "99999,{SEED},5", "unknown configuration id 99999"},
        Damage{"unknown_seed_appended", 0, "{ID},12345,5",
               "configuration {ID} on instance seed 12345 is not a run this design asked for"},
        Damage{"duplicate", 0, "{ROW}", "configuration {ID} on instance seed {SEED} is logged "
                                        "twice (line 10 too) (each evaluation is logged once)"},
        Damage{"empty_line", 15, "", "empty line ("},
        Damage{"header", 2, "config_id,seed,cost", "'config_id,seed,cost' is not the journal's "
                                                  "header"},
        Damage{"old_format", 1, "config_id,instance_seed,cost",
               "'config_id,instance_seed,cost' is not a journal's first line (expected "
               "'# design.json fnv1a64 "}),
    [](const auto& p) { return p.param.name; });

TEST(DesignJson, RecordsTheResolvedModelsAndEveryOption) {
  const auto d = finished_design("recorded", "--robots 4 --set epuck.noise.wheels=0.04");
  const auto j = nlohmann::json::parse(slurp(d / "design.json"));
  EXPECT_EQ(j["method"], "habanero");
  EXPECT_EQ(j["mission"], "stop");
  EXPECT_EQ(j["profile"], "abstract");
  EXPECT_EQ(j["overrides"], nlohmann::json::array({"epuck.noise.wheels=0.04"}));
  EXPECT_EQ(j["budget"], 1008);
  EXPECT_EQ(j["seed"], 5);
  EXPECT_EQ(j["noise"], true);
  EXPECT_EQ(j["robots"], 4);
  EXPECT_EQ(j["duration"], 5.0);
  // The model files the abstract profile uses, each with its path and hash; the whole set's hash
  // is simulate's model_hash for the same models.
  std::vector<std::string> kinds;
  for (const auto& f : j["models"]) {
    kinds.push_back(f["model"]);
    EXPECT_TRUE(fs::path(f["file"].get<std::string>()).is_absolute()) << f;
    EXPECT_TRUE(fs::exists(f["file"].get<std::string>())) << f;
    EXPECT_EQ(f["hash"].get<std::string>().size(), 16u) << f;
  }
  EXPECT_EQ(kinds, (std::vector<std::string>{"physics", "epuck", "profile", "mission", "arena"}));
  const auto s = run("simulate --mission stop --profile abstract --duration 0.1 --json --set "
                     "epuck.noise.wheels=0.04");
  ASSERT_EQ(s.code, 0) << s.out;
  EXPECT_EQ(j["model_hash"], nlohmann::json::parse(s.out)["model_hash"]);
  // Line 1 of the journal binds it to this design.json.
  EXPECT_THAT(slurp(d / "journal.csv"), ::testing::StartsWith("# design.json fnv1a64 "));
}

TEST(DesignResume, RefusesFlagsThatDisagreeWithDesignJson) {
  const auto d = finished_design("flags");
  const auto journal = slurp(d / "journal.csv");
  const std::string resume = "design --quiet --resume " + d.string() + " ";
  struct Case {
    const char* flags;
    const char* message;
  };
  for (const Case& c : {
           Case{"--mission aggregation", "--resume: design.json says mission 'stop', this run "
                                         "'aggregation'"},
           Case{"--budget 99999", "--resume: design.json says budget 1008, this run 99999"},
           Case{"--mission aggregation --budget 99999", "design.json says mission 'stop'"},
           Case{"--seed 6", "design.json says seed 5, this run 6"},
           Case{"--profile physics", "design.json says profile 'abstract', this run 'physics'"},
           Case{"--method evopheromone", "design.json says method 'habanero', this run "
                                         "'evopheromone'"},
           Case{"--noise off", "design.json says noise on, this run off"},
           Case{"--robots 3", "design.json says robots the mission's, this run 3"},
           Case{"--duration 6", "design.json says duration 5, this run 6"},
           Case{"--set epuck.noise.wheels=0.04", "design.json says --set [], this run "
                                                 "['epuck.noise.wheels=0.04']"},
           Case{"--material " HABANERO_MODELS_DIR "/floor/phormica.xml",
                "design.json says --material the default, this run '"},
           Case{"--out /tmp/elsewhere", "name different folders"},
       }) {
    const auto r = run(resume + c.flags);
    EXPECT_EQ(r.code, 2) << c.flags << ": " << r.out;
    EXPECT_THAT(r.out, HasSubstr(c.message)) << c.flags;
  }
  EXPECT_EQ(slurp(d / "journal.csv"), journal);
  // Flags that agree exactly are accepted, and -j may differ.
  const auto ok = run(resume + "--mission stop --budget 1008 --seed 5 --profile abstract "
                               "--duration 5 --noise on -j 1 --out " + d.string());
  EXPECT_EQ(ok.code, 0) << ok.out;
  EXPECT_EQ(simulated(ok.out), 0);
}

TEST(DesignResume, RefusesAModelFileThatChangedOnDisk) {
  const auto robot = scratch("my-epuck.xml");
  fs::copy_file(fs::path(HABANERO_MODELS_DIR) / "epuck.xml", robot);
  const auto d = finished_design("changed-model", "--robot " + robot.string());
  const auto j = nlohmann::json::parse(slurp(d / "design.json"));
  EXPECT_EQ(j["robot"], robot.string());
  // A comment changes no model: the design resumes.
  spit(robot, slurp(robot) + "<!-- a note -->\n");
  const auto same = run("design --quiet --resume " + d.string());
  EXPECT_EQ(same.code, 0) << same.out;
  // A value changes the model: refused, naming the file.
  std::string xml = slurp(robot);
  const auto at = xml.find("<noise wheels=\"0.05\"");
  ASSERT_NE(at, std::string::npos);
  xml.replace(at, 20, "<noise wheels=\"0.06\"");
  spit(robot, xml);
  const auto r = run("design --quiet --resume " + d.string());
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_THAT(r.out, HasSubstr("--resume: model file '" + robot.string() +
                               "' (epuck) has changed since the design started"));
}

TEST(DesignResume, RefusesAnEditedDesignJson) {
  const auto d = finished_design("edited");
  const auto journal = slurp(d / "journal.csv");
  std::string json = slurp(d / "design.json");
  const auto at = json.find("\"seed\": 5");
  ASSERT_NE(at, std::string::npos) << json;
  json.replace(at, 9, "\"seed\": 6");
  spit(d / "design.json", json);
  const auto r = run("design --quiet --resume " + d.string());
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_THAT(r.out, HasSubstr((d / "design.json").string() +
                               " is not the design.json this design started with"));
  EXPECT_EQ(slurp(d / "journal.csv"), journal);
}

TEST(DesignResume, JobsAreCappedAndThreadsTheSystemRefusesAreSurvived) {
  const auto d = scratch("too-many-jobs");
  for (const char* jobs : {"1024", "257", "0"}) {
    const auto r = run(kDesign + "-j " + jobs + " --out " + d.string());
    EXPECT_EQ(r.code, 2) << r.out;
    EXPECT_THAT(r.out, HasSubstr(std::string("-j ") + jobs + ": parallel runs must be 1 .. 256"));
  }
  EXPECT_FALSE(fs::exists(d / "journal.csv"));
#if !defined(__SANITIZE_ADDRESS__)  // the sanitizer reserves more address space than this limit
  // Too little address space for 250 threads' stacks: the threads that start make the design,
  // with a warning, and it is the design of -j 2.
  const auto two = finished_design("jobs-2");
  const auto many = scratch("jobs-250");
  // The limit applies to the shell that runs the program, and so to the program.
  const auto r = run(kDesign + "-j 250 --out " + many.string(), "ulimit -v 1000000 && exec ");
  EXPECT_EQ(r.code, 0) << r.out;
  const std::string& out = r.out;
  EXPECT_THAT(out, HasSubstr("design: warning: -j 250: the system refused to start thread"));
  EXPECT_EQ(slurp(two / "evaluations.csv"), slurp(many / "evaluations.csv"));
#endif
}

}  // namespace
