// Perturbation files: parsing with located errors, draws that depend only on (seed, reality,
// robot, entry), the distributions' moments, truncation and how a draw becomes a value.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <filesystem>
#include <unistd.h>
#include <string>
#include <vector>

#include "core/error.h"
#include "study/perturbation.h"

namespace {

using habanero::core::ModelDocument;
using habanero::core::ModelError;
using habanero::core::UsageError;
using namespace habanero::study;
using ::testing::HasSubstr;

PerturbationFile parse(const std::string& entries) {
  return load_perturbations(
      ModelDocument::parse("<perturbations>\n" + entries + "\n</perturbations>\n", "p.xml"));
}

std::string error_of(const std::string& entries) {
  try {
    parse(entries);
  } catch (const ModelError& e) {
    return e.what();
  }
  return "";
}

TEST(Perturbation, ReadsEveryDistribution) {
  const auto f = parse(
      R"(<perturb path="epuck.wheels.radius" distribution="normal" mean="1" sd="0.01" apply="scale" min="0.9" max="1.1"/>
<perturb path="physics.gravity.g" distribution="uniform" low="9.7" high="9.9"/>
<perturb path="material.fading.fast_rate" distribution="lognormal" mu="0" sigma="0.2" apply="scale"/>
<perturb path="profile.pheromone.timer" distribution="choice" values="350, 400" weights="1,3"/>
<perturb path="epuck.body.mass" distribution="normal" mean="0" sd="0.001" apply="add" scope="robot"/>)");
  ASSERT_EQ(f.entries.size(), 5u);
  EXPECT_EQ(f.entries[0].line, 2);
  EXPECT_EQ(f.entries[0].apply, Apply::scale);
  EXPECT_EQ(*f.entries[0].min, 0.9);
  EXPECT_EQ(f.entries[1].distribution, Distribution::uniform);
  EXPECT_EQ(f.entries[1].apply, Apply::set);
  EXPECT_EQ(f.entries[2].distribution, Distribution::lognormal);
  EXPECT_EQ(f.entries[3].values, (std::vector<std::string>{"350", "400"}));
  EXPECT_EQ(f.entries[3].weights, (std::vector<double>{1, 3}));
  EXPECT_EQ(f.entries[4].scope, Scope::robot);
  EXPECT_EQ(f.hash.size(), 16u);
}

TEST(Perturbation, ErrorsNameTheFileLineAndRule) {
  EXPECT_THAT(error_of(R"(<perturb path="wheels.radius" distribution="normal" mean="1" sd="0"/>)"),
              HasSubstr("p.xml:2: <perturb> attribute 'path' = 'wheels.radius': must be a --set path"));
  EXPECT_THAT(error_of(R"(<perturb path="epuck.wheels.radius" distribution="normal" mean="1" sd="-1"/>)"),
              HasSubstr("p.xml:2: <perturb> attribute 'sd' = '-1': must be >= 0"));
  EXPECT_THAT(error_of(R"(<perturb path="epuck.wheels.radius" distribution="uniform" low="2" high="1"/>)"),
              HasSubstr("must be >= low (2)"));
  EXPECT_THAT(error_of(R"(<perturb path="epuck.wheels.radius" distribution="gauss" mean="1" sd="0"/>)"),
              HasSubstr("distribution"));
  // A parameter of another distribution is an unknown attribute, not silently ignored.
  EXPECT_THAT(error_of(R"(<perturb path="epuck.wheels.radius" distribution="uniform" low="1" high="2" sd="1"/>)"),
              HasSubstr("sd"));
  EXPECT_THAT(error_of(R"(<perturb path="epuck.wheels.drive" distribution="choice" values="a,b" weights="1"/>)"),
              HasSubstr("one weight per value (2 values)"));
  EXPECT_THAT(error_of(R"(<perturb path="epuck.wheels.drive" distribution="choice" values="a,,b"/>)"),
              HasSubstr("non-empty values"));
  EXPECT_THAT(error_of(R"(<perturb path="physics.gravity.g" distribution="normal" mean="9.8" sd="0" scope="robot"/>)"),
              HasSubstr("'robot' varies the robot model only"));
  EXPECT_THAT(error_of(R"(<perturb path="epuck.body.mass" distribution="normal" mean="1" sd="0" min="2" max="1"/>)"),
              HasSubstr("must be >= min (2)"));
  EXPECT_THAT(error_of(""), HasSubstr("has no <perturb> or <fit> entry"));
  EXPECT_THAT(error_of(R"(<perturbation path="epuck.body.mass"/>)"), HasSubstr("perturbation"));
}

TEST(Perturbation, DrawsDependOnlyOnSeedRealityRobotAndEntry) {
  const auto f = parse(R"(<perturb path="epuck.wheels.radius" distribution="normal" mean="1" sd="0.1"/>
<perturb path="epuck.body.mass" distribution="normal" mean="1" sd="0.1"/>)");
  const auto g = parse(R"(<perturb path="epuck.wheels.radius" distribution="normal" mean="1" sd="0.1"/>)");
  EXPECT_EQ(draw(f, 0, 7, 3, -1), draw(f, 0, 7, 3, -1));
  EXPECT_EQ(draw(f, 0, 7, 3, -1), draw(g, 0, 7, 3, -1));  // another entry shifts nothing
  EXPECT_NE(draw(f, 0, 7, 3, -1), draw(f, 0, 7, 4, -1));
  EXPECT_NE(draw(f, 0, 7, 3, -1), draw(f, 0, 8, 3, -1));
  EXPECT_NE(draw(f, 0, 7, 3, -1), draw(f, 1, 7, 3, -1));
  EXPECT_NE(draw(f, 0, 7, 3, 0), draw(f, 0, 7, 3, 1));
}

// Moments over 20,000 realities, within 4 standard errors of the analytic values (the
// variances within 5 %).
TEST(Perturbation, MomentsOfEachDistribution) {
  const auto f = parse(R"(<perturb path="epuck.b.c" distribution="uniform" low="2" high="4"/>
<perturb path="epuck.b.c" distribution="normal" mean="1" sd="0.5"/>
<perturb path="epuck.b.c" distribution="lognormal" mu="0.1" sigma="0.3"/>
<perturb path="epuck.b.c" distribution="normal" mean="0" sd="1" min="0"/>
<perturb path="epuck.b.c" distribution="choice" values="x,y,z" weights="1,0,3"/>)");
  constexpr int n = 20000;
  std::vector<double> sum(5, 0.0), sum2(5, 0.0);
  std::vector<int> chosen(3, 0);
  double lo3 = 1e9;
  for (int r = 1; r <= n; ++r) {
    for (std::size_t e = 0; e < 4; ++e) {
      const double d = draw(f, e, 1, r, -1);
      sum[e] += d;
      sum2[e] += d * d;
    }
    lo3 = std::min(lo3, draw(f, 3, 1, r, -1));
    ++chosen[static_cast<std::size_t>(draw(f, 4, 1, r, -1))];
  }
  const auto check = [&](std::size_t e, double mean, double var) {
    const double m = sum[e] / n;
    const double v = sum2[e] / n - m * m;
    EXPECT_NEAR(m, mean, 4 * std::sqrt(var / n)) << "entry " << e;
    EXPECT_NEAR(v, var, 0.05 * var) << "entry " << e;
  };
  check(0, 3.0, 4.0 / 12.0);
  check(1, 1.0, 0.25);
  const double s2 = 0.09;
  check(2, std::exp(0.1 + s2 / 2), (std::exp(s2) - 1) * std::exp(0.2 + s2));
  // Half-normal: mean sqrt(2/pi), variance 1 - 2/pi; never below the truncation.
  check(3, std::sqrt(2 / M_PI), 1 - 2 / M_PI);
  EXPECT_GE(lo3, 0.0);
  EXPECT_EQ(chosen[1], 0);
  EXPECT_NEAR(chosen[2] / double(n), 0.75, 4 * std::sqrt(0.75 * 0.25 / n));
}

TEST(Perturbation, ATruncationThatKeepsNothingIsRefused) {
  const auto f = parse(R"(<perturb path="epuck.b.c" distribution="normal" mean="0" sd="1" min="50"/>)");
  try {
    draw(f, 0, 1, 1, -1);
    ADD_FAILURE() << "no error";
  } catch (const UsageError& e) {
    EXPECT_THAT(e.what(), HasSubstr("p.xml:2: <perturb path=\"epuck.b.c\">: no draw in 10000"));
  }
}

TEST(Perturbation, AppliedValues) {
  const auto f = parse(R"(<perturb path="epuck.b.c" distribution="normal" mean="1" sd="0.1" apply="scale"/>
<perturb path="epuck.b.c" distribution="normal" mean="0" sd="0.1" apply="add"/>
<perturb path="epuck.b.c" distribution="normal" mean="0" sd="0.1"/>
<perturb path="epuck.b.c" distribution="choice" values="hinge,velocity"/>)");
  EXPECT_EQ(applied_value(f, 0, 1.5, "0.02"), "0.03");
  EXPECT_EQ(applied_value(f, 1, 0.25, "0.5"), "0.75");
  EXPECT_EQ(applied_value(f, 2, 0.125, "7"), "0.125");
  EXPECT_EQ(applied_value(f, 3, 1, "hinge"), "velocity");
  // The nominal's own text when the value does not change (a zero-width entry).
  EXPECT_EQ(applied_value(f, 0, 1.0, "2.05e-2"), "2.05e-2");
  EXPECT_EQ(applied_value(f, 1, 0.0, "1e-9"), "1e-9");
  // Shortest round-trip text otherwise.
  EXPECT_EQ(applied_value(f, 0, 1.1, "0.0205"), "0.022550000000000004");
  EXPECT_THROW(applied_value(f, 0, 1.1, "hinge"), UsageError);
  EXPECT_THROW(applied_value(f, 0, 1e300, "1e300"), UsageError);  // not finite
}

// A <fit> entry draws from a calibration's covariance on the fit's own scale.
class FitEntry : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() / ("habanero-fit-" + std::to_string(::getpid()));
    std::filesystem::remove_all(dir_);  // a dead process's of the same PID (tests/apps/run_habanero.h)
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  void write_fit(const std::string& text) { std::ofstream(dir_ / "fit.json") << text; }
  PerturbationFile parse_here(const std::string& entries) {
    return load_perturbations(ModelDocument::parse(
        "<perturbations>\n" + entries + "\n</perturbations>\n", (dir_ / "p.xml").string()));
  }
  std::string error_here(const std::string& entries) {
    try {
      parse_here(entries);
    } catch (const ModelError& e) {
      return e.what();
    }
    return "";
  }
  std::filesystem::path dir_;
};

// log rate ~ N(-1.6, 0.04), logit share ~ N(0.4, 0.09), correlation 0.5.
const char* kFit = R"({"format": "habanero-fit-1", "kind": "photochromic", "model": "material",
  "covariance_available": true,
  "parameters": [
    {"name": "fading.fast_rate", "path": "material.fading.fast_rate", "transform": "log", "internal": -1.6},
    {"name": "fading.fast_share", "path": "material.fading.fast_share", "transform": "logit", "internal": 0.4}],
  "covariance": [[0.04, 0.03], [0.03, 0.09]]})";

TEST_F(FitEntry, DrawsTheFitsMultivariateNormal) {
  write_fit(kFit);
  const auto f = parse_here(R"(<perturb path="epuck.body.mass" distribution="normal" mean="1" sd="0.1"/>
<fit file="fit.json"/>)");
  ASSERT_EQ(f.entries.size(), 3u);
  EXPECT_EQ(f.entries[1].path, "material.fading.fast_rate");
  EXPECT_EQ(f.entries[2].path, "material.fading.fast_share");
  EXPECT_EQ(f.entries[1].distribution, Distribution::fit);
  EXPECT_EQ(f.entries[2].line, 3);
  constexpr int n = 20000;
  double s1 = 0, s2 = 0, s11 = 0, s22 = 0, s12 = 0;
  for (int r = 1; r <= n; ++r) {
    const double rate = draw(f, 1, 1, r, -1), share = draw(f, 2, 1, r, -1);
    ASSERT_GT(rate, 0);
    ASSERT_GT(share, 0);
    ASSERT_LT(share, 1);
    const double u1 = std::log(rate), u2 = std::log(share / (1 - share));
    s1 += u1;
    s2 += u2;
    s11 += u1 * u1;
    s22 += u2 * u2;
    s12 += u1 * u2;
  }
  const double m1 = s1 / n, m2 = s2 / n;
  // Means within 4 standard errors; variances and the covariance within 5 %.
  EXPECT_NEAR(m1, -1.6, 4 * std::sqrt(0.04 / n));
  EXPECT_NEAR(m2, 0.4, 4 * std::sqrt(0.09 / n));
  EXPECT_NEAR(s11 / n - m1 * m1, 0.04, 0.05 * 0.04);
  EXPECT_NEAR(s22 / n - m2 * m2, 0.09, 0.05 * 0.09);
  EXPECT_NEAR(s12 / n - m1 * m2, 0.03, 0.05 * 0.03 + 4 * std::sqrt(0.04 * 0.09 / n));
  // The same reality draws the same vector; a subset keeps its own marginal.
  EXPECT_EQ(draw(f, 1, 1, 7, -1), draw(f, 1, 1, 7, -1));
  const auto only = parse_here(R"(<fit file="fit.json" parameters="fading.fast_share"/>)");
  ASSERT_EQ(only.entries.size(), 1u);
  EXPECT_EQ(only.entries[0].path, "material.fading.fast_share");
}

TEST_F(FitEntry, BadFitFilesAreRefused) {
  EXPECT_THAT(error_here(R"(<fit file="missing.json"/>)"), HasSubstr("p.xml:2: <fit> attribute 'file' = 'missing.json': cannot be read"));
  write_fit("{\"format\": \"something\"}");
  EXPECT_THAT(error_here(R"(<fit file="fit.json"/>)"), HasSubstr("not a fit file"));
  write_fit(R"({"format": "habanero-fit-1", "covariance_available": false, "parameters": [], "covariance": []})");
  EXPECT_THAT(error_here(R"(<fit file="fit.json"/>)"), HasSubstr("the fit has no covariance"));
  std::string singular = kFit;
  singular.replace(singular.find("0.09]]"), 6, "-0.5]]");
  write_fit(singular);
  EXPECT_THAT(error_here(R"(<fit file="fit.json"/>)"), HasSubstr("not symmetric positive definite"));
  write_fit(kFit);
  EXPECT_THAT(error_here(R"(<fit file="fit.json" parameters="fading.slow_rate"/>)"),
              HasSubstr("'fading.slow_rate' is not a parameter of the fit (fading.fast_rate, fading.fast_share)"));
  EXPECT_THAT(error_here(R"(<fit file="fit.json" scope="robot"/>)"), HasSubstr("'robot' varies the robot model only"));
}

// A motion fit of three robots in three parameters: the robots' sample covariance (of the
// members' internal values, denominator 2) is singular, rank 2, as a few robots' always is.
const char* kRobotsFit = R"({"format": "habanero-fit-1", "kind": "motion", "model": "epuck",
  "covariance_available": true,
  "parameters": [
    {"name": "motor.speed_factor", "path": "epuck.motor.speed_factor", "transform": "log", "internal": 0.0},
    {"name": "wheels.separation", "path": "epuck.wheels.separation", "transform": "log", "internal": -2.93},
    {"name": "motor.lateral_slip", "path": "epuck.motor.lateral_slip", "transform": "identity", "internal": 0.01}],
  "covariance": [[1e-6, 0, 0], [0, 1e-6, 0], [0, 0, 1e-6]],
  "robots": {"members": [{"name": "a", "used": true, "reason": "", "internal": [-0.02, -2.93, 0.0]},
                         {"name": "b", "used": true, "reason": "", "internal": [0.0, -2.92, 0.01]},
                         {"name": "c", "used": true, "reason": "", "internal": [0.02, -2.94, 0.02]}],
             "count": 3, "spread_available": true,
             "mean": [0.0, -2.93, 0.01],
             "covariance": [[4e-4, -1e-4, 2e-4], [-1e-4, 1e-4, -5e-5], [2e-4, -5e-5, 1e-4]]}})";

TEST_F(FitEntry, RobotsSpreadDrawsTheRobotToRobotVariation) {
  write_fit(kRobotsFit);
  const auto f = parse_here(R"(<fit file="fit.json" spread="robots" scope="robot"/>)");
  // The three parameters, and the exact arcs the motion fit's values belong to.
  ASSERT_EQ(f.entries.size(), 4u);
  EXPECT_EQ(f.entries[0].scope, Scope::robot);
  EXPECT_EQ(f.entries[3].path, "epuck.wheels.integration");
  EXPECT_EQ(applied_value(f, 3, draw(f, 3, 5, 1, 0), "ode"), "arc");
  // Each robot its own draw; the moments are the robots' sample mean and covariance.
  constexpr int n = 20000;
  double s1 = 0, s3 = 0, s11 = 0, s33 = 0, s13 = 0;
  for (int k = 0; k < n; ++k) {
    const double u1 = std::log(draw(f, 0, 5, 1, k)), u3 = draw(f, 2, 5, 1, k);
    s1 += u1;
    s3 += u3;
    s11 += u1 * u1;
    s33 += u3 * u3;
    s13 += u1 * u3;
  }
  const double m1 = s1 / n, m3 = s3 / n;
  EXPECT_NEAR(m1, 0.0, 4 * std::sqrt(4e-4 / n));
  EXPECT_NEAR(m3, 0.01, 4 * std::sqrt(1e-4 / n));
  EXPECT_NEAR(s11 / n - m1 * m1, 4e-4, 0.05 * 4e-4);
  EXPECT_NEAR(s33 / n - m3 * m3, 1e-4, 0.05 * 1e-4);
  EXPECT_NEAR(s13 / n - m1 * m3, 2e-4, 0.05 * 2e-4);
  EXPECT_NE(draw(f, 0, 5, 1, 0), draw(f, 0, 5, 1, 1)) << "robots differ";
  // The estimate's spread of the same file is the calibration's uncertainty instead.
  const auto e = parse_here(R"(<fit file="fit.json" scope="robot"/>)");
  double v = 0;
  for (int k = 0; k < 2000; ++k) v += std::pow(std::log(draw(e, 0, 5, 1, k)), 2) / 2000;
  EXPECT_NEAR(v, 1e-6, 0.1e-6);
}

TEST_F(FitEntry, RobotsSpreadNeedsTwoRobots) {
  write_fit(kFit);
  EXPECT_THAT(error_here(R"(<fit file="fit.json" spread="robots"/>)"),
              HasSubstr("p.xml:2: file 'fit.json': spread=\"robots\" needs the spread of robots"));
  std::string one = kRobotsFit;
  one.replace(one.find("\"spread_available\": true"), 24, "\"spread_available\": false");
  one.replace(one.find("\"count\": 3"), 10, "\"count\": 1");
  write_fit(one);
  EXPECT_THAT(error_here(R"(<fit file="fit.json" spread="robots"/>)"),
              HasSubstr("only 1 of its robots' own fits are well-conditioned"));
  EXPECT_THAT(error_here(R"(<fit file="fit.json" spread="everyone"/>)"), HasSubstr("spread"));
}

}  // namespace
