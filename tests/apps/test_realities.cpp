// `habanero realities` and perturbation files through the command line: folders every command
// loads, zero-width realities that reproduce the design model bit for bit, draws that make an
// invalid model refused before anything is written, and outputs never half-written.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "tests/apps/run_habanero.h"

namespace {

using ::testing::HasSubstr;
using ::testing::Not;
namespace fs = std::filesystem;
using habanero::test::run;
using habanero::test::slurp;

fs::path scratch(const std::string& name) { return habanero::test::scratch_file("realities", name); }


fs::path write(const std::string& name, const std::string& text) {
  return habanero::test::write_text(scratch(name), text);
}

// The CSV's score column (4th), for every row.
std::vector<std::string> scores(const std::string& csv) {
  std::vector<std::string> out;
  std::istringstream lines(csv);
  std::string line;
  std::getline(lines, line);  // header
  while (std::getline(lines, line)) {
    std::istringstream fields(line);
    std::string f;
    for (int k = 0; k < 4; ++k) std::getline(fields, f, ',');
    out.push_back(f);
  }
  return out;
}

std::string column(const std::string& csv, int index) {
  std::istringstream lines(csv);
  std::string line;
  std::getline(lines, line);
  std::getline(lines, line);
  std::istringstream fields(line);
  std::string f;
  for (int k = 0; k <= index; ++k) std::getline(fields, f, ',');
  return f;
}

TEST(Realities, ShippedPerturbationFileIsValid) {
  const auto r = run("validate " + std::string(HABANERO_MODELS_DIR) + "/perturbations/mild.xml");
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_THAT(r.out, HasSubstr("mild.xml: ok"));
}

TEST(Realities, ValidateNamesAnEntryNoModelHas) {
  const auto p = write("unknown.xml", R"(<perturbations>
  <perturb path="epuck.wheels.radius" distribution="normal" mean="1" sd="0" apply="scale"/>
  <perturb path="epuck.wheels.radiuss" distribution="normal" mean="1" sd="0" apply="scale"/>
  <perturb path="epuck.wheel.radius" distribution="normal" mean="1" sd="0" apply="scale"/>
</perturbations>)");
  const auto r = run("validate " + p.string());
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_THAT(r.out, HasSubstr("unknown.xml:3: <perturb path=\"epuck.wheels.radiuss\">: no model "
                               "file in"));
  EXPECT_THAT(r.out, HasSubstr("has no attribute 'radiuss' there"));
  EXPECT_THAT(r.out, HasSubstr("unknown.xml:4: <perturb path=\"epuck.wheel.radius\">"));
  EXPECT_THAT(r.out, HasSubstr("has no element 'wheel' (it has: body, wheels"));
  EXPECT_THAT(r.out, Not(HasSubstr("unknown.xml:2:")));
  // realities refuses it before writing anything.
  const auto out = scratch("unknown-out");
  const auto w = run("realities --perturb " + p.string() + " --count 2 --out " + out.string());
  EXPECT_EQ(w.code, 2) << w.out;
  EXPECT_THAT(w.out, HasSubstr("radiuss"));
  EXPECT_FALSE(fs::exists(out));
}

TEST(Realities, WritesFoldersEveryCommandLoadsWithTheirDrawsAndHashes) {
  const auto out = scratch("mild");
  fs::remove_all(out);
  const std::string mild = std::string(HABANERO_MODELS_DIR) + "/perturbations/mild.xml";
  const auto r = run("realities --perturb " + mild + " --count 3 --seed 5 --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.out;
  for (const char* f : {"realities.json", "draws.csv", "reality-001/reality.json",
                        "reality-003/epuck.xml", "reality-003/missions/aggregation.xml",
                        "reality-002/profiles/abstract.xml"}) {
    EXPECT_TRUE(fs::exists(out / f)) << f;
  }
  const auto index = nlohmann::json::parse(slurp(out / "realities.json"));
  EXPECT_EQ(index["count"], 3);
  EXPECT_EQ(index["seed"], "5");
  ASSERT_EQ(index["realities"].size(), 3u);
  // Every reality differs from the others, and its friction is the one draws.csv says.
  const std::string draws = slurp(out / "draws.csv");
  EXPECT_THAT(draws, HasSubstr("reality,entry,line,path,scope,robot,draw,file,nominal,value"));
  const auto info = nlohmann::json::parse(slurp(out / "reality-002/reality.json"));
  std::string friction;
  for (const auto& d : info["draws"]) {
    if (d["path"] == "epuck.wheels.friction") friction = d["value"];
  }
  ASSERT_FALSE(friction.empty());
  EXPECT_NE(friction, "0.7");
  EXPECT_THAT(slurp(out / "reality-002/epuck.xml"), HasSubstr("friction=\"" + friction + "\""));
  EXPECT_THAT(slurp(out / "reality-002/epuck.xml"), HasSubstr("Pseudo-reality 2 of"));
  // mild.xml varies the sensors' noise per robot: each of the 8 robots has its own file.
  EXPECT_TRUE(fs::exists(out / "reality-002/robots/epuck-007.xml"));
  EXPECT_THAT(draws, HasSubstr("epuck.noise.proximity,robot,7,"));
  // A command run in the folder reports the hash realities computed for it.
  const auto sim = run("simulate --mission aggregation --models " + (out / "reality-002").string() +
                       " --controller random-walk --duration 1 --json");
  ASSERT_EQ(sim.code, 0) << sim.out;
  const auto j = nlohmann::json::parse(sim.out);
  EXPECT_EQ(j["model_hash"], info["model_hash"]["aggregation"]["physics"]);
  EXPECT_NE(index["realities"][0]["model_hash"]["aggregation"]["physics"],
            index["realities"][1]["model_hash"]["aggregation"]["physics"]);
  // Same file, seed and models: the same realities, byte for byte.
  const auto again = scratch("mild-again");
  fs::remove_all(again);
  ASSERT_EQ(run("realities --perturb " + mild + " --count 3 --seed 5 --out " + again.string()).code, 0);
  EXPECT_EQ(slurp(again / "reality-003/epuck.xml"), slurp(out / "reality-003/epuck.xml"));
  std::string d2 = slurp(again / "draws.csv"), d1 = draws;
  EXPECT_EQ(d2.substr(d2.find('\n')), d1.substr(d1.find('\n')));  // the first line names the folder
  // An existing output is refused without --force, and --force replaces only realities' own.
  const auto refused = run("realities --perturb " + mild + " --count 1 --out " + out.string());
  EXPECT_EQ(refused.code, 2);
  EXPECT_THAT(refused.out, HasSubstr("exists: give --force"));
  EXPECT_TRUE(fs::exists(out / "reality-003"));
  const auto other = scratch("not-realities");
  fs::create_directories(other);
  std::ofstream(other / "keep.txt") << "mine";
  const auto kept = run("realities --perturb " + mild + " --count 1 --force --out " + other.string());
  EXPECT_EQ(kept.code, 2);
  EXPECT_THAT(kept.out, HasSubstr("this is not one"));
  EXPECT_TRUE(fs::exists(other / "keep.txt"));
  ASSERT_EQ(run("realities --perturb " + mild + " --count 1 --force --out " + out.string()).code, 0);
  EXPECT_FALSE(fs::exists(out / "reality-003"));
  EXPECT_TRUE(fs::exists(out / "reality-001"));
}

TEST(Realities, ZeroWidthRealityReproducesTheDesignModelBitForBit) {
  const auto p = write("zero.xml", R"(<perturbations>
  <perturb path="epuck.wheels.radius" distribution="normal" mean="1" sd="0" apply="scale"/>
  <perturb path="epuck.wheels.friction" distribution="uniform" low="0" high="0" apply="add"/>
  <perturb path="material.fading.fast_rate" distribution="lognormal" mu="0" sigma="0" apply="scale"/>
  <perturb path="profile.pheromone.timer" distribution="choice" values="400"/>
</perturbations>)");
  const auto out = scratch("zero");
  fs::remove_all(out);
  ASSERT_EQ(run("realities --perturb " + p.string() + " --count 1 --out " + out.string()).code, 0);
  const std::string args = "evaluate --mission aggregation --controllers " +
                           std::string(HABANERO_MODELS_DIR) + "/designs/aggregation.txt "
                           "--seeds 1..2 --duration 20 --quiet";
  for (const char* profile : {"physics", "abstract"}) {
    const auto nominal = run(args + " --profile " + profile);
    const auto reality = run(args + " --profile " + profile + " --models " + (out / "reality-001").string());
    ASSERT_EQ(nominal.code, 0) << nominal.out;
    ASSERT_EQ(reality.code, 0) << reality.out;
    EXPECT_EQ(scores(nominal.out), scores(reality.out)) << profile;
    EXPECT_FALSE(scores(nominal.out).empty());
    EXPECT_EQ(column(nominal.out, 8), column(reality.out, 8)) << profile << ": model_hash";
  }
}

TEST(Realities, ADrawThatMakesAnInvalidModelIsRefusedNamingIt) {
  const auto p = write("negative.xml", R"(<perturbations>
  <perturb path="epuck.body.mass" distribution="uniform" low="-0.5" high="-0.3" apply="add"/>
</perturbations>)");
  const auto out = scratch("negative");
  fs::remove_all(out);
  const auto r = run("realities --perturb " + p.string() + " --count 4 --out " + out.string());
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_THAT(r.out, HasSubstr("reality 1 (seed 1) makes an invalid model"));
  EXPECT_THAT(r.out, HasSubstr("negative.xml:2: epuck.body.mass 0.20 -> -0."));
  EXPECT_THAT(r.out, HasSubstr("negative/reality-001/epuck.xml:15: <body> attribute 'mass' = '-0."));
  EXPECT_FALSE(fs::exists(out));
  // Nothing staged is left beside it.
  for (const auto& e : fs::directory_iterator(out.parent_path())) {
    EXPECT_THAT(e.path().filename().string(), Not(HasSubstr("negative.tmp-")));
  }
}

TEST(Realities, BadPerturbationFilesAreLocated) {
  const auto p = write("bad.xml", R"(<perturbations>
  <perturb path="epuck.body.mass" distribution="normal" mean="1" sd="-2" apply="times"/>
</perturbations>)");
  const auto r = run("realities --perturb " + p.string() + " --count 1 --out " + scratch("bad-out").string());
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_THAT(r.out, HasSubstr("bad.xml:2: <perturb> attribute 'apply' = 'times'"));
  EXPECT_THAT(r.out, HasSubstr("bad.xml:2: <perturb> attribute 'sd' = '-2': must be >= 0"));
  const auto broken = write("broken.xml", "<perturbations><perturb path=\"epuck.body.mass\"");
  const auto b = run("validate " + broken.string());
  EXPECT_EQ(b.code, 2);
  EXPECT_THAT(b.out, HasSubstr("broken.xml:1: broken XML"));
}

TEST(Realities, RobotScopeGivesEachRobotItsOwnModel) {
  const auto p = write("robot.xml", R"(<perturbations>
  <perturb path="epuck.wheels.command_limit" distribution="uniform" low="0.05" high="0.1" scope="robot"/>
  <perturb path="epuck.noise.wheels" distribution="lognormal" mu="0" sigma="0.3" apply="scale"/>
</perturbations>)");
  const auto out = scratch("robot");
  fs::remove_all(out);
  const auto r = run("realities --perturb " + p.string() + " --count 2 --robots 3 --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.out;
  for (int k = 0; k < 3; ++k) {
    EXPECT_TRUE(fs::exists(out / ("reality-001/robots/epuck-00" + std::to_string(k) + ".xml")));
  }
  EXPECT_FALSE(fs::exists(out / "reality-001/robots/epuck-003.xml"));
  // Each robot's file holds the run's draw (the noise) and its own (the speed limit).
  const auto info = nlohmann::json::parse(slurp(out / "reality-001/reality.json"));
  std::map<int, std::string> limit;
  std::string noise;
  for (const auto& d : info["draws"]) {
    if (d["path"] == "epuck.wheels.command_limit") limit[d["robot"].get<int>()] = d["value"];
    if (d["path"] == "epuck.noise.wheels") noise = d["value"];
  }
  ASSERT_EQ(limit.size(), 3u);
  EXPECT_NE(limit[0], limit[1]);
  const std::string robot1 = slurp(out / "reality-001/robots/epuck-001.xml");
  EXPECT_THAT(robot1, HasSubstr("command_limit=\"" + limit[1] + "\""));
  EXPECT_THAT(robot1, HasSubstr("wheels=\"" + noise + "\""));
  EXPECT_THAT(slurp(out / "draws.csv"), HasSubstr(",robot,1,"));
  // In a run, each robot drives at its own clamp: the trace's commanded speeds say so.
  const auto trace = scratch("robot-trace.csv");
  const auto sim = run("simulate --models " + (out / "reality-001").string() +
                       " --robots 3 --wheels 0.12,0.12 --noise off --duration 1 --trace " +
                       trace.string());
  ASSERT_EQ(sim.code, 0) << sim.out;
  const std::string t = slurp(trace);
  for (int k = 0; k < 3; ++k) {
    EXPECT_THAT(t, HasSubstr("," + limit[k] + "," + limit[k] + "\n")) << "robot " << k;
  }
  // In both profiles; a run with more robots than have a model is refused, saying how to fix it.
  EXPECT_EQ(run("simulate --profile abstract --models " + (out / "reality-001").string() +
                " --robots 3 --controller random-walk --duration 1").code, 0);
  const auto more = run("simulate --models " + (out / "reality-001").string() + " --robots 4 --duration 1");
  EXPECT_EQ(more.code, 2);
  EXPECT_THAT(more.out, HasSubstr("per-robot models (robots/epuck-NNN.xml) for 3 robots; this "
                                  "run has 4 (write the realities with `realities --robots 4`)"));
}

TEST(Realities, ZeroWidthRobotScopeReproducesTheDesignModel) {
  const auto p = write("robot-zero.xml", R"(<perturbations>
  <perturb path="epuck.noise.proximity" distribution="normal" mean="1" sd="0" apply="scale" scope="robot"/>
</perturbations>)");
  const auto out = scratch("robot-zero");
  fs::remove_all(out);
  ASSERT_EQ(run("realities --perturb " + p.string() + " --count 1 --out " + out.string()).code, 0);
  ASSERT_TRUE(fs::exists(out / "reality-001/robots/epuck-007.xml"));  // the missions start 8
  EXPECT_FALSE(fs::exists(out / "reality-001/robots/epuck-008.xml"));
  const std::string args = "evaluate --mission aggregation --controllers " +
                           std::string(HABANERO_MODELS_DIR) + "/designs/aggregation.txt "
                           "--seeds 1..2 --duration 10 --quiet";
  for (const char* profile : {"physics", "abstract"}) {
    const auto nominal = run(args + " --profile " + profile);
    const auto reality = run(args + " --profile " + profile + " --models " + (out / "reality-001").string());
    ASSERT_EQ(reality.code, 0) << reality.out;
    EXPECT_EQ(scores(nominal.out), scores(reality.out)) << profile;
  }
}

// calibrate writes its fit's covariance beside the model; a perturbation file draws from it.
TEST(Realities, CalibrationUncertaintyDrivesTheDraws) {
  const auto material = scratch("fitted.xml");
  const auto c = run("calibrate photochromic --data " + std::string(HABANERO_MODELS_DIR) +
                     "/data/sample-floor-spots.csv --out " + material.string());
  ASSERT_EQ(c.code, 0) << c.out;
  // The fit file follows --out's rules: an existing one is kept unless --force.
  const auto other = scratch("other-fitted.xml");
  fs::remove(other);
  std::ofstream(other.string() + ".fit.json") << "mine";
  const auto kept = run("calibrate photochromic --data " + std::string(HABANERO_MODELS_DIR) +
                        "/data/sample-floor-spots.csv --out " + other.string());
  EXPECT_EQ(kept.code, 2) << kept.out;
  EXPECT_THAT(kept.out, HasSubstr(".fit.json' exists; add --force to replace it"));
  EXPECT_EQ(slurp(other.string() + ".fit.json"), "mine");
  EXPECT_FALSE(fs::exists(other));
  const auto fit = nlohmann::json::parse(slurp(material.string() + ".fit.json"));
  EXPECT_EQ(fit["format"], "habanero-fit-1");
  ASSERT_TRUE(fit["covariance_available"].get<bool>());
  ASSERT_EQ(fit["covariance"].size(), fit["parameters"].size());
  double rate = 0, se = 0;
  for (const auto& p : fit["parameters"]) {
    if (p["path"] == "material.fading.fast_rate") {
      rate = p["value"];
      se = p["standard_error"];
    }
  }
  ASSERT_GT(rate, 0);
  const auto p = write("from-fit.xml", "<perturbations>\n  <fit file=\"fitted.xml.fit.json\" "
                                        "parameters=\"fading.fast_rate fading.slow_rate\"/>\n</perturbations>\n");
  EXPECT_EQ(run("validate " + p.string()).code, 0);
  const auto out = scratch("from-fit");
  fs::remove_all(out);
  const auto r = run("realities --perturb " + p.string() + " --count 40 --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.out;
  // The drawn rates scatter around the fit by about its standard error.
  std::vector<double> drawn;
  std::istringstream rows(slurp(out / "draws.csv"));
  for (std::string line; std::getline(rows, line);) {
    if (line.find("material.fading.fast_rate") == std::string::npos) continue;
    drawn.push_back(std::stod(line.substr(line.rfind(',') + 1)));
  }
  ASSERT_EQ(drawn.size(), 40u);
  double mean = 0, var = 0;
  for (double v : drawn) mean += v / 40.0;
  for (double v : drawn) var += (v - mean) * (v - mean) / 39.0;
  EXPECT_NEAR(mean, rate, 4 * se / std::sqrt(40.0) + 0.01 * rate);
  EXPECT_GT(std::sqrt(var), 0.5 * se);
  EXPECT_LT(std::sqrt(var), 2.0 * se);
}

}  // namespace
