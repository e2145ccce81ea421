// `habanero gap`: controllers run in the design model and in pseudo-realities. A zero-width
// ensemble reproduces the design model; a parameter a controller never reads changes none of
// its scores; the study is the same at any -j, and killed and resumed gives the same CSV.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "apps/gap.h"
#include "tests/apps/run_habanero.h"

namespace {

using ::testing::HasSubstr;
using ::testing::Not;
namespace fs = std::filesystem;
using habanero::test::run;
using habanero::test::slurp;

fs::path scratch(const std::string& name) { return habanero::test::scratch_file("gap", name); }

fs::path write(const std::string& name, const std::string& text) {
  return habanero::test::write_text(scratch(name), text);
}

// gap.csv's scores per (label, seed), for one model.
std::map<std::string, std::string> scores_of(const std::string& csv, const std::string& model) {
  std::map<std::string, std::string> out;
  std::istringstream lines(csv);
  std::string line;
  std::getline(lines, line);
  while (std::getline(lines, line)) {
    std::istringstream f(line);
    std::string label, m, reality, seed, score;
    std::getline(f, label, ',');
    std::getline(f, m, ',');
    std::getline(f, reality, ',');
    std::getline(f, seed, ',');
    std::getline(f, score, ',');
    if (m == model) out[label + "/" + seed] = score;
  }
  return out;
}

const std::string kControllers = std::string(
    "walk: random-walk\n"
    "hand: --nstates 2 --s0 0 --rwm0 20 --phe0 2 --n0 1 --n0x0 0 --c0x0 6 --p0x0 0.3 --f0x0 1 "
    "--s1 5 --fov1 1 --vel1 1.0 --phe1 2 --n1 1 --n1x0 0 --c1x0 4 --p1x0 0.02\n"
    "explore: --nstates 1 --s0 0 --rwm0 5 --phe0 0\n");

TEST(Gap, KendallTauBEqualsR) {
  using habanero::app::kendall_tau_b;
  // R 4.2: cor(c(1,2,3,4,5), c(3,1,2,5,4), method = "kendall") = 0.4;
  // cor(c(1,2,2,4,5), c(3,1,1,5,1), method = "kendall") = -0.1259882; constant x: NA.
  EXPECT_NEAR(kendall_tau_b({1, 2, 3, 4, 5}, {3, 1, 2, 5, 4}), 0.4, 1e-12);
  EXPECT_NEAR(kendall_tau_b({1, 2, 2, 4, 5}, {3, 1, 1, 5, 1}), -0.1259882, 1e-7);
  EXPECT_TRUE(std::isnan(kendall_tau_b({1, 1, 1}, {1, 2, 3})));
  EXPECT_THROW(kendall_tau_b({1}, {1}), std::invalid_argument);
}

TEST(Gap, ZeroWidthRealitiesReproduceTheDesignModel) {
  const auto controllers = write("controllers.txt", kControllers);
  const auto zero = write("zero.xml", R"(<perturbations>
  <perturb path="epuck.wheels.radius" distribution="normal" mean="1" sd="0" apply="scale"/>
  <perturb path="profile.pheromone.timer" distribution="uniform" low="0" high="0" apply="add"/>
</perturbations>)");
  const auto out = scratch("zero-study");
  fs::remove_all(out);
  const auto r = run("gap --mission aggregation --profile abstract --controllers " +
                     controllers.string() + " --perturb " + zero.string() +
                     " --count 2 --seeds 1..4 --duration 30 --quiet --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.out;
  const std::string csv = slurp(out / "gap.csv");
  EXPECT_THAT(csv, HasSubstr("label,model,reality,seed,score,cost,model_hash\n"));
  const auto design = scores_of(csv, "design");
  EXPECT_EQ(design.size(), 12u);
  EXPECT_EQ(scores_of(csv, "reality-001"), design);
  EXPECT_EQ(scores_of(csv, "reality-002"), design);
  const auto report = nlohmann::json::parse(slurp(out / "report.json"));
  for (const auto& c : report["controllers"]) {
    EXPECT_EQ(c["drop"], 0.0) << c["label"];
    EXPECT_TRUE(c["wilcoxon_p"].is_null()) << c["label"];  // every difference is zero
  }
  ASSERT_EQ(report["rankings"].size(), 2u);
  EXPECT_EQ(report["rankings"][0]["kendall_tau"], 1.0);
  EXPECT_TRUE(report["rankings"][0]["swapped_pairs"].empty());
  EXPECT_THAT(slurp(out / "report.md"), HasSubstr("| walk |"));
}

TEST(Gap, AParameterTheControllerNeverReadsChangesNoneOfItsScores) {
  // Random-Walk never looks through the camera: camera noise cannot move its scores.
  const auto controllers = write("walk.txt", "walk: random-walk\n");
  const auto camera = write("camera.xml", R"(<perturbations>
  <perturb path="camera.noise.pixel_sigma" distribution="uniform" low="0.2" high="5" apply="scale"/>
  <perturb path="camera.noise.gain_sigma" distribution="uniform" low="0" high="0.2"/>
</perturbations>)");
  const auto out = scratch("camera-study");
  fs::remove_all(out);
  const auto r = run("gap --mission aggregation --controllers " + controllers.string() +
                     " --perturb " + camera.string() +
                     " --count 2 --seeds 1..2 --robots 4 "
                     "--duration 3 --quiet --out " +
                     out.string());
  ASSERT_EQ(r.code, 0) << r.out;
  const std::string csv = slurp(out / "gap.csv");
  const auto design = scores_of(csv, "design");
  ASSERT_EQ(design.size(), 2u);
  EXPECT_EQ(scores_of(csv, "reality-001"), design);
  EXPECT_EQ(scores_of(csv, "reality-002"), design);
  // ... while the model hashes say the realities are other models.
  EXPECT_NE(slurp(out / "realities/reality-001/optics/camera.xml"),
            slurp(std::string(HABANERO_MODELS_DIR) + "/optics/camera.xml"));
}

TEST(Gap, SameStudyAtAnyThreadCountAndWhenResumed) {
  const auto controllers = write("controllers2.txt", kControllers);
  const std::string mild = std::string(HABANERO_MODELS_DIR) + "/perturbations/mild.xml";
  const std::string args = "gap --mission aggregation --profile abstract --controllers " +
                           controllers.string() + " --perturb " + mild +
                           " --count 3 --seeds 1..3 --duration 30 --quiet --out ";
  const auto one = scratch("j1"), two = scratch("j2");
  fs::remove_all(one);
  fs::remove_all(two);
  ASSERT_EQ(run(args + one.string() + " -j 1").code, 0);
  ASSERT_EQ(run(args + two.string() + " -j 2").code, 0);
  const std::string csv = slurp(one / "gap.csv");
  EXPECT_EQ(slurp(two / "gap.csv"), csv);
  // The realities differ from the design model (mild perturbs the abstract profile's timer
  // and the robot's noise), so some scores move.
  EXPECT_NE(scores_of(csv, "reality-001"), scores_of(csv, "design"));
  // "Killed" after two models: the others' runs and the outputs are gone; --resume runs only
  // what is missing and writes the same CSV.
  fs::remove(two / "runs/reality-002.csv");
  fs::remove(two / "runs/reality-003.csv");
  fs::remove(two / "gap.csv");
  fs::remove(two / "report.json");
  const auto resumed = run(args + two.string() + " -j 2 --resume");
  ASSERT_EQ(resumed.code, 0) << resumed.out;
  EXPECT_THAT(resumed.out, HasSubstr("4 models (2 run now, 2 read back)"));
  EXPECT_EQ(slurp(two / "gap.csv"), csv);
  EXPECT_EQ(slurp(two / "report.json"), slurp(one / "report.json"));
  // A resumed study keeps its options; a new one does not overwrite an old folder.
  const auto other =
      run("gap --mission aggregation --profile abstract --controllers " + controllers.string() +
          " --perturb " + mild + " --count 3 --seeds 1..4 --duration 30 --quiet --resume --out " +
          two.string());
  EXPECT_EQ(other.code, 2);
  EXPECT_THAT(other.out, HasSubstr("seeds differs: the study ran with \"1..3\", now \"1..4\""));
  const auto again = run(args + two.string());
  EXPECT_EQ(again.code, 2);
  EXPECT_THAT(again.out, HasSubstr("exists: continue it with --resume"));
  // A damaged run file is named, with its line.
  std::ofstream(two / "runs/reality-001.csv", std::ios::app) << "walk,0,9,abc\n";
  fs::remove(two / "runs/reality-003.csv");
  const auto damaged = run(args + two.string() + " --resume");
  EXPECT_EQ(damaged.code, 2);
  EXPECT_THAT(damaged.out, HasSubstr("reality-001.csv:11: damaged row 'walk,0,9,abc'"));
}

TEST(Gap, FlagsThatWouldUndoThePerturbationAreRefused) {
  const auto controllers = write("controllers3.txt", kControllers);
  const std::string mild = std::string(HABANERO_MODELS_DIR) + "/perturbations/mild.xml";
  const auto r =
      run("gap --mission aggregation --controllers " + controllers.string() + " --perturb " + mild +
          " --count 2 --set epuck.wheels.radius=0.02 --out " + scratch("refused").string());
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.out, HasSubstr("--set would apply to every reality too"));
  EXPECT_FALSE(fs::exists(scratch("refused")));
  const auto n = run("gap --mission aggregation --controllers " + controllers.string() +
                     " --perturb " + mild + " --out " + scratch("refused").string());
  EXPECT_EQ(n.code, 2);
  EXPECT_THAT(n.out, HasSubstr("--perturb needs --count N"));
}

// Real runs enter as the model "real": here "real" robots are the physics profile, their runs
// written as tracking logs and scored; the design model is the abstract profile.
TEST(Gap, ScoredRealRunsAreTheModelReal) {
  const auto controllers = write(
      "real-controllers.txt", "walk: random-walk\nexplore: --nstates 1 --s0 0 --rwm0 5 --phe0 0\n");
  std::ofstream list(scratch("real.csv"));
  list << "label,seed,tracking,events\n";
  std::map<std::string, double> physics_score;
  for (const std::string label : {"walk", "explore"}) {
    for (int seed : {1, 2}) {
      const std::string name = label + "-" + std::to_string(seed);
      const std::string controller = label == "walk"
                                         ? "--controller random-walk"
                                         : "--fsm '--nstates 1 --s0 0 --rwm0 5 --phe0 0'";
      const auto sim =
          run("simulate --mission aggregation --duration 20 --seed " + std::to_string(seed) + " " +
              controller + " --json --tracking-out " + scratch(name + ".csv").string() +
              " --events-out " + scratch(name + "-events.csv").string());
      ASSERT_EQ(sim.code, 0) << sim.out;
      physics_score[name] = nlohmann::json::parse(sim.out)["score"].get<double>();
      list << label << "," << seed << "," << name << ".csv," << name << "-events.csv\n";
    }
  }
  list.close();
  const auto out = scratch("real-study");
  fs::remove_all(out);
  const auto r = run("gap --mission aggregation --profile abstract --controllers " +
                     controllers.string() + " --real " + scratch("real.csv").string() +
                     " --seeds 1..2 --duration 20 --quiet --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.out;
  const auto real = scores_of(slurp(out / "gap.csv"), "real");
  ASSERT_EQ(real.size(), 4u);
  for (const auto& [key, score] : real) {
    const std::string name = key.substr(0, key.find('/')) + "-" + key.substr(key.find('/') + 1);
    EXPECT_EQ(std::stod(score), physics_score[name]) << key;
  }
  const auto report = nlohmann::json::parse(slurp(out / "report.json"));
  ASSERT_EQ(report["real"].size(), 2u);
  EXPECT_EQ(report["real"][0]["runs"], 2);
  EXPECT_TRUE(report.contains("real_ranking"));
  EXPECT_THAT(slurp(out / "report.md"), HasSubstr("## Real runs"));
  // habanero report takes the real runs as the study's reality.
  const auto rep =
      run("report --gap " + out.string() + " --out " + scratch("real-report").string());
  ASSERT_EQ(rep.code, 0) << rep.out;
  // A bad real-runs file is refused with its lines, before anything is written.
  const auto bad = write("bad-real.csv",
                         "label,seed,tracking\nwalk,1,walk-1.csv\nnobody,1,walk-1.csv\n"
                         "walk,9,walk-1.csv\nwalk,1,walk-1.csv\nexplore,2,missing.csv\n");
  fs::copy_file(scratch("walk-1.csv"), scratch("walk-1-copy.csv"),
                fs::copy_options::overwrite_existing);
  const auto b =
      run("gap --mission aggregation --profile abstract --controllers " + controllers.string() +
          " --real " + bad.string() + " --seeds 1..2 --duration 20 --quiet --out " +
          scratch("bad-real-out").string());
  EXPECT_EQ(b.code, 2);
  EXPECT_THAT(b.out, HasSubstr("bad-real.csv:3: label 'nobody' is not a controller"));
  EXPECT_THAT(b.out, HasSubstr("bad-real.csv:4: seed '9' is not one of the study's seeds 1..2"));
  EXPECT_THAT(
      b.out,
      HasSubstr("bad-real.csv:5: a second real run of 'walk' on seed 1 (the first at line 2)"));
  EXPECT_THAT(b.out, HasSubstr("bad-real.csv:6: no file"));
  EXPECT_FALSE(fs::exists(scratch("bad-real-out")));
}

// Killed for real (SIGINT part-way), then resumed: the same gap.csv as an uninterrupted study.
TEST(Gap, KilledAndResumedGivesTheSameCsv) {
  const auto controllers = write("kill-controllers.txt", kControllers);
  const std::string args =
      "gap --mission aggregation --profile abstract --controllers " + controllers.string() +
      " --perturb " + std::string(HABANERO_MODELS_DIR) +
      "/perturbations/mild.xml --count 4 --seeds 1..10 --duration 60 --quiet -j 1 --out ";
  const auto whole = scratch("kill-whole"), killed = scratch("kill-killed");
  fs::remove_all(whole);
  fs::remove_all(killed);
  // Interrupted at half the uninterrupted run's time, however fast the machine and the
  // simulator are (a fixed delay let a faster build finish first).
  const auto started = std::chrono::steady_clock::now();
  ASSERT_EQ(run(args + whole.string()).code, 0);
  const double half =
      0.5 * std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  const auto k =
      run(args + killed.string(), "timeout --preserve-status -s INT " + std::to_string(half) + " ");
  ASSERT_EQ(k.code, 130) << k.out;  // interrupted, not finished
  EXPECT_THAT(k.out, HasSubstr("continue with the same command and --resume"));
  EXPECT_FALSE(fs::exists(killed / "gap.csv"));
  int kept = 0;
  for (const auto& e : fs::directory_iterator(killed / "runs")) {
    kept += e.path().extension() == ".csv";
    EXPECT_THAT(e.path().filename().string(), Not(HasSubstr(".tmp-")));  // nothing half-written
  }
  EXPECT_LT(kept, 5);
  const auto resumed = run(args + killed.string() + " --resume");
  ASSERT_EQ(resumed.code, 0) << resumed.out;
  EXPECT_EQ(slurp(killed / "gap.csv"), slurp(whole / "gap.csv"));
}

}  // namespace
