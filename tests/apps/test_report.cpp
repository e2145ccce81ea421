// `habanero report`: the paper's statistics from evaluate and gap CSVs, equal to R's, and its
// figures written as PNG (with provenance) and SVG.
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

fs::path scratch(const std::string& name) { return habanero::test::scratch_file("report", name); }


// The test data, as in the R script below: methods A, B, C (k = 0, 1, 2), seeds 1..8.
int ds(int s, int k) { return 10 + k * 2 + ((s * 7 + k * 3) % 5); }
int rs(int s, int k) { return ds(s, k) + 1 + ((s * 3 + k) % 4); }

void write_csvs(const fs::path& design, const fs::path& reality) {
  const char* header = "label,controller,seed,score,cost,warnings,mission,profile,model_hash,wall_seconds\n";
  std::ofstream d(design), r(reality);
  d << header;
  r << header;
  const char* names[] = {"A", "B", "C"};
  for (int k = 0; k < 3; ++k) {
    for (int s = 1; s <= 8; ++s) {
      // aggregation is minimised (cost = score), decision-making maximised (cost = -score).
      d << names[k] << "," << k << "," << s << "," << ds(s, k) << "," << ds(s, k)
        << ",0,aggregation,abstract,00,0.1\n";
      r << names[k] << "," << k << "," << s << "," << rs(s, k) << "," << rs(s, k)
        << ",0,aggregation,physics,00,0.1\n";
      const int dm = rs(s, 2 - k) + s % 3;
      d << names[k] << "," << k << "," << s << "," << ds(s, 2 - k) << "," << -ds(s, 2 - k)
        << ",0,decision-making,abstract,00,0.1\n";
      r << names[k] << "," << k << "," << s << "," << dm << "," << -dm
        << ",0,decision-making,physics,00,0.1\n";
    }
  }
}

// R 4.2.2:
//   ds <- function(s,k) 10 + k*2 + ((s*7+k*3) %% 5); rs <- function(s,k) ds(s,k) + 1 + ((s*3+k) %% 4)
//   blk <- rbind(t(sapply(1:8, function(s) sapply(0:2, function(k) rs(s,k)))),
//                -t(sapply(1:8, function(s) sapply(0:2, function(k) rs(s,2-k) + s %% 3))))
//   friedman.test(blk)           # chi-squared 18, df 2, p 0.00012340980408667956
//   colMeans(t(apply(blk, 1, rank)))                        # 1.25 2 2.75
//   a <- sapply(1:8, function(s) rs(s,0)); b <- sapply(1:8, function(s) rs(s,1))
//   wilcox.test(a, b, paired = TRUE)                         # V 6, p 0.10257863687708432
//   wilcox.test(sapply(1:8, function(s) ds(s,0)), a, paired = TRUE)  # V 0, p 0.013793700808621004
TEST(Report, StatisticsEqualRs) {
  const auto design = scratch("design.csv"), reality = scratch("reality.csv");
  write_csvs(design, reality);
  const auto out = scratch("out");
  fs::remove_all(out);
  const auto r = run("report --design " + design.string() + " --reality " + reality.string() +
                     " --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.out;
  const auto j = nlohmann::json::parse(slurp(out / "report.json"));
  const auto& f = j["friedman"];
  EXPECT_EQ(f["on"], "reality");
  EXPECT_EQ(f["blocks"], 16);
  EXPECT_NEAR(f["statistic"].get<double>(), 18.0, 1e-12);
  EXPECT_EQ(f["df"], 2);
  EXPECT_NEAR(f["p_value"].get<double>(), 0.00012340980408667956, 1e-16);
  const double ranks[] = {1.25, 2.0, 2.75};
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(f["methods"][k]["average_rank"].get<double>(), ranks[k], 1e-12);
    EXPECT_LT(f["methods"][k]["ci_low"].get<double>(), ranks[k]);
    EXPECT_GT(f["methods"][k]["ci_high"].get<double>(), ranks[k]);
  }
  // A is significantly better than C: their intervals do not overlap.
  EXPECT_LT(f["methods"][0]["ci_high"].get<double>(), f["methods"][2]["ci_low"].get<double>());
  const std::string tests = slurp(out / "tests.csv");
  EXPECT_THAT(tests, HasSubstr("aggregation,A vs B (reality),8,6,0.10257863687708"));
  EXPECT_THAT(tests, HasSubstr("aggregation,A: design vs reality,8,0,0.01379370080862"));
  // The figures: a PNG (with what made it) and an SVG per mission, and the ranks.
  for (const char* name : {"aggregation", "decision-making", "ranks"}) {
    const std::string png = slurp(out / (std::string(name) + ".png"));
    ASSERT_GT(png.size(), 1000u) << name;
    EXPECT_EQ(png.substr(1, 3), "PNG");
    EXPECT_THAT(png, HasSubstr("habanero report"));
    EXPECT_THAT(slurp(out / (std::string(name) + ".svg")), HasSubstr("<svg"));
  }
  EXPECT_THAT(slurp(out / "report.md"), HasSubstr("| A | 8 |"));
  // An existing report is kept unless --force.
  const auto again = run("report --design " + design.string() + " --out " + out.string());
  EXPECT_EQ(again.code, 2);
  EXPECT_THAT(again.out, HasSubstr("already holds a report: give --force"));
  EXPECT_EQ(run("report --design " + design.string() + " --out " + out.string() + " --force").code, 0);
  EXPECT_EQ(nlohmann::json::parse(slurp(out / "report.json"))["friedman"]["on"], "design model");
}

TEST(Report, BadInputIsLocated) {
  const auto bad = scratch("bad.csv");
  std::ofstream(bad) << "label,seed,score,cost,mission\nA,1,3,3,stop\nA,x,3,3,stop\nA,2,3,4,stop\n"
                        "A,1,5,5,stop\n";
  const auto r = run("report --design " + bad.string() + " --out " + scratch("bad-out").string());
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.out, HasSubstr("bad.csv:3: column 'seed': 'x' is not a seed"));
  EXPECT_THAT(r.out, HasSubstr("bad.csv:4: cost 4 is neither the score nor minus the score"));
  EXPECT_THAT(r.out, HasSubstr("bad.csv:5: a second run of 'A' on seed 1 in mission 'stop'"));
  EXPECT_FALSE(fs::exists(scratch("bad-out") / "report.json"));
  const auto unknown = scratch("unknown.csv");
  std::ofstream(unknown) << "label,seed,score,cost,mission,colour\nA,1,3,3,stop,red\n";
  const auto u = run("report --design " + unknown.string() + " --out " + scratch("bad-out").string());
  EXPECT_EQ(u.code, 2);
  EXPECT_THAT(u.out, HasSubstr("unknown.csv:1: unknown column 'colour'"));
}

// A gap study's folder: the design model against the mean over its realities.
TEST(Report, ReadsGapStudies) {
  const auto controllers = scratch("controllers.txt");
  std::ofstream(controllers) << "walk: random-walk\nexplore: --nstates 1 --s0 0 --rwm0 5 --phe0 0\n";
  const auto study = scratch("study");
  fs::remove_all(study);
  const auto g = run("gap --mission aggregation --profile abstract --controllers " +
                     controllers.string() + " --perturb " + std::string(HABANERO_MODELS_DIR) +
                     "/perturbations/mild.xml --count 2 --seeds 1..4 --duration 20 --quiet --out " +
                     study.string());
  ASSERT_EQ(g.code, 0) << g.out;
  const auto out = scratch("gap-report");
  fs::remove_all(out);
  const auto r = run("report --gap " + study.string() + " --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.out;
  const auto j = nlohmann::json::parse(slurp(out / "report.json"));
  ASSERT_EQ(j["missions"].size(), 1u);
  EXPECT_EQ(j["missions"][0]["mission"], "aggregation");
  EXPECT_EQ(j["missions"][0]["methods"][0]["design_n"], 4);
  EXPECT_EQ(j["missions"][0]["methods"][0]["reality_n"], 4);
  EXPECT_TRUE(fs::exists(out / "aggregation.png"));
  // One mission: the blocks are its seeds.
  ASSERT_TRUE(j.contains("friedman"));
  EXPECT_EQ(j["friedman"]["blocks"], 4);
}

}  // namespace
