// Design with noise injection (design/evaluate --perturb): a zero-width file gives the
// unperturbed design bit for bit; a real one gives the same design at any thread count and
// when resumed, records every instance's draw, and is refused when it does not fit.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>

#include "tests/apps/run_habanero.h"

namespace {

using ::testing::HasSubstr;
using ::testing::Not;
namespace fs = std::filesystem;
using habanero::test::run;
using habanero::test::slurp;

fs::path scratch(const std::string& name) { return habanero::test::scratch_file("noise", name); }

fs::path write(const std::string& name, const std::string& text) {
  return habanero::test::write_text(scratch(name), text);
}

const std::string kDesign =
    "design --mission stop --budget 1008 --seed 7 --profile abstract --duration 10 --quiet ";

TEST(NoiseInjection, ZeroWidthDesignIsTheUnperturbedOne) {
  const auto zero = write("zero.xml", R"(<perturbations>
  <perturb path="epuck.noise.wheels" distribution="normal" mean="1" sd="0" apply="scale"/>
  <perturb path="epuck.noise.proximity" distribution="lognormal" mu="0" sigma="0" apply="scale" scope="robot"/>
</perturbations>)");
  const auto plain = scratch("plain"), zeroed = scratch("zeroed");
  fs::remove_all(plain);
  fs::remove_all(zeroed);
  ASSERT_EQ(run(kDesign + "--out " + plain.string()).code, 0);
  const auto r = run(kDesign + "--perturb " + zero.string() + " --out " + zeroed.string());
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_EQ(slurp(zeroed / "evaluations.csv"), slurp(plain / "evaluations.csv"));
  EXPECT_EQ(slurp(zeroed / "best.txt"), slurp(plain / "best.txt"));
  EXPECT_TRUE(fs::exists(zeroed / "draws.csv"));
  EXPECT_FALSE(fs::exists(plain / "draws.csv"));
  const auto j = nlohmann::json::parse(slurp(zeroed / "design.json"));
  EXPECT_EQ(j["perturb_hash"].get<std::string>().size(), 16u);
}

TEST(NoiseInjection, SameDesignAtAnyThreadCountAndResumed) {
  const std::string mild = std::string(HABANERO_MODELS_DIR) + "/perturbations/mild.xml";
  const auto one = scratch("mild-j1"), two = scratch("mild-j2"), plain = scratch("mild-plain");
  for (const auto& d : {one, two, plain}) fs::remove_all(d);
  ASSERT_EQ(run(kDesign + "--perturb " + mild + " -j 1 --out " + one.string()).code, 0);
  ASSERT_EQ(run(kDesign + "--perturb " + mild + " -j 2 --out " + two.string()).code, 0);
  ASSERT_EQ(run(kDesign + "--out " + plain.string()).code, 0);
  EXPECT_EQ(slurp(one / "evaluations.csv"), slurp(two / "evaluations.csv"));
  EXPECT_EQ(slurp(one / "draws.csv"), slurp(two / "draws.csv"));
  EXPECT_NE(slurp(one / "evaluations.csv"), slurp(plain / "evaluations.csv"));  // the noise acts
  // Every instance's draw is written: one line per parameter (robot-scope ones per robot).
  const std::string draws = slurp(one / "draws.csv");
  EXPECT_THAT(draws, HasSubstr("instance_seed,path,robot,value\n"));
  EXPECT_THAT(draws, HasSubstr(",epuck.noise.proximity,7,"));
  EXPECT_THAT(draws, HasSubstr(",profile.pheromone.timer,,"));
  // Resumed (nothing left to run): the same files; another perturbation file is refused.
  const auto resumed = run("design --resume " + one.string() + " --quiet");
  ASSERT_EQ(resumed.code, 0) << resumed.out;
  EXPECT_THAT(resumed.out, HasSubstr("0 simulated"));
  EXPECT_EQ(slurp(one / "evaluations.csv"), slurp(two / "evaluations.csv"));
  const auto other = write("other.xml", R"(<perturbations>
  <perturb path="epuck.noise.wheels" distribution="normal" mean="1" sd="0.1" apply="scale"/>
</perturbations>)");
  const auto refused = run("design --resume " + one.string() + " --perturb " + other.string());
  EXPECT_EQ(refused.code, 2);
  EXPECT_THAT(refused.out, HasSubstr("--resume: design.json says --perturb"));
}

TEST(NoiseInjection, EvaluateDrawsPerSeedAndBadFilesAreRefused) {
  const std::string mild = std::string(HABANERO_MODELS_DIR) + "/perturbations/mild.xml";
  const auto controllers = write("c.txt", "walk: random-walk\n");
  const auto r =
      run("evaluate --mission aggregation --profile abstract --controllers " +
          controllers.string() + " --seeds 1..3 --duration 10 --quiet --perturb " + mild);
  ASSERT_EQ(r.code, 0) << r.out;
  // Each seed's model is its own: three model hashes.
  std::istringstream rows(r.out);
  std::string line;
  std::getline(rows, line);
  std::set<std::string> hashes;
  while (std::getline(rows, line)) {
    std::istringstream f(line);
    std::string field;
    for (int k = 0; k < 9; ++k) std::getline(f, field, ',');
    hashes.insert(field);
  }
  EXPECT_EQ(hashes.size(), 3u);
  const auto unknown = write("unknown.xml", R"(<perturbations>
  <perturb path="epuck.wheels.radiuss" distribution="normal" mean="1" sd="0.1" apply="scale"/>
</perturbations>)");
  const auto u = run(kDesign + "--perturb " + unknown.string() + " --out " + scratch("u").string());
  EXPECT_EQ(u.code, 2);
  EXPECT_THAT(u.out, HasSubstr("unknown.xml:2: <perturb path=\"epuck.wheels.radiuss\">: no model "
                               "file of this run has this parameter"));
  EXPECT_FALSE(fs::exists(scratch("u") / "journal.csv"));
  const auto negative = write("negative.xml", R"(<perturbations>
  <perturb path="epuck.body.mass" distribution="uniform" low="-1" high="-0.5" apply="add"/>
</perturbations>)");
  const auto n =
      run(kDesign + "--perturb " + negative.string() + " --out " + scratch("n").string());
  EXPECT_EQ(n.code, 2);
  EXPECT_THAT(n.out, HasSubstr("draws an invalid model"));
  EXPECT_THAT(n.out, HasSubstr("<body> attribute 'mass'"));
}

TEST(NoiseInjection, TargetRunnerDrawsByTheInstanceSeed) {
  const std::string mild = std::string(HABANERO_MODELS_DIR) + "/perturbations/mild.xml";
  const auto zero = write("tr-zero.xml", R"(<perturbations>
  <perturb path="epuck.noise.wheels" distribution="normal" mean="1" sd="0" apply="scale"/>
</perturbations>)");
  const std::string fsm = " -- 1 1 77 aggregation --nstates 1 --s0 0 --rwm0 5 --phe0 0";
  const std::string base = "target-runner --profile abstract --duration 20";
  const auto plain = run(base + fsm), zeroed = run(base + " --perturb " + zero.string() + fsm),
             noisy = run(base + " --perturb " + mild + fsm),
             again = run(base + " --perturb " + mild + fsm),
             other = run(base + " --perturb " + mild + " --perturb-seed 2" + fsm);
  for (const auto* r : {&plain, &zeroed, &noisy, &again, &other}) ASSERT_EQ(r->code, 0) << r->out;
  EXPECT_EQ(zeroed.out, plain.out);
  EXPECT_EQ(noisy.out, again.out);
  EXPECT_NE(noisy.out, plain.out);
  EXPECT_NE(other.out, noisy.out);
}

// Killed by SIGINT part-way and resumed: the same design as an uninterrupted one.
TEST(NoiseInjection, KilledAndResumedGivesTheSameDesign) {
  const std::string mild = std::string(HABANERO_MODELS_DIR) + "/perturbations/mild.xml";
  const auto whole = scratch("kill-whole"), killed = scratch("kill-killed");
  fs::remove_all(whole);
  fs::remove_all(killed);
  const std::string args = kDesign + "--perturb " + mild + " -j 1 --out ";
  // Interrupted at half the uninterrupted run's time, however fast the machine and the
  // simulator are (a fixed delay let a faster build finish first).
  const auto started = std::chrono::steady_clock::now();
  ASSERT_EQ(run(args + whole.string()).code, 0);
  const double half =
      0.5 * std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  const auto k =
      run(args + killed.string(), "timeout --preserve-status -s INT " + std::to_string(half) + " ");
  ASSERT_EQ(k.code, 130) << k.out;
  EXPECT_TRUE(fs::exists(killed / "journal.csv"));
  EXPECT_FALSE(fs::exists(killed / "evaluations.csv"));
  const auto resumed = run("design --resume " + killed.string() + " --quiet");
  ASSERT_EQ(resumed.code, 0) << resumed.out;
  EXPECT_THAT(resumed.out, Not(HasSubstr(" 0 evaluations replayed")));
  EXPECT_EQ(slurp(killed / "evaluations.csv"), slurp(whole / "evaluations.csv"));
  EXPECT_EQ(slurp(killed / "draws.csv"), slurp(whole / "draws.csv"));
  EXPECT_EQ(slurp(killed / "best.txt"), slurp(whole / "best.txt"));
}

}  // namespace
