// `habanero calibrate`: end to end from data files to a model file and a report directory,
// and bad input refused before anything is written.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <opencv2/imgcodecs.hpp>

#include "calibration/command.h"
#include "calibration/fit_file.h"
#include "core/error.h"
#include "core/model.h"
#include "core/random.h"
#include "photochromic/material.h"
#include "robots/epuck/epuck_model.h"
#include "synthetic.h"
#include "test_support.h"

namespace habanero::calibration {
namespace {

using ::testing::HasSubstr;

CalibrateOptions options_for(CalibrateOptions::Kind kind, const testing::TempDir& dir,
                             const std::string& data) {
  CalibrateOptions o;
  o.kind = kind;
  o.data = dir / data;
  o.out = dir / "model.xml";
  o.report_dir = dir / "report";
  return o;
}

TEST(Calibrate, PhotochromicWritesAMaterialAndAReport) {
  testing::TempDir dir("command-photochromic");
  core::RandomStream rng(1, "command/photochromic");
  const auto truth = testing::random_material(rng);
  const auto data = testing::synthetic_floor(truth, testing::default_floor_options(), rng);
  testing::write_file(dir / "spots.csv", testing::floor_table_csv(data));
  auto o = options_for(CalibrateOptions::Kind::kPhotochromic, dir, "spots.csv");

  ::testing::internal::CaptureStdout();
  EXPECT_EQ(run_calibrate(o), 0);
  const std::string out = ::testing::internal::GetCapturedStdout();
  EXPECT_THAT(out, HasSubstr("Photochromic fit: 10 of 11 parameters"));
  EXPECT_EQ(std::count(out.begin(), out.end(), '\n'), 1);  // the brief report only

  const auto material =
      photochromic::load_photochromic_material(core::ModelDocument::load_file(o.out));
  EXPECT_EQ(material.name, "model");
  EXPECT_NEAR(material.slow_fading_rate, truth.slow_fading_rate, 0.05 * truth.slow_fading_rate);
  const auto summary = testing::read_file(o.report_dir / "summary.txt");
  EXPECT_THAT(summary, HasSubstr("Correlations of the fitted parameters"));
  EXPECT_THAT(summary, HasSubstr("Ceres report of the last solve"));
  EXPECT_THAT(testing::read_file(o.report_dir / "fit.csv"),
              HasSubstr("time_s,spot,channel,observed,model,residual,outlier"));
  for (const auto& spot : data.spots) {
    const cv::Mat png = cv::imread((o.report_dir / ("spot-" + spot.name + ".png")).string());
    EXPECT_FALSE(png.empty()) << spot.name;
    EXPECT_EQ(png.cols, 1200);
  }
  // Nothing but the outputs: no temporary files left behind.
  std::size_t files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(o.report_dir)) {
    EXPECT_EQ(entry.path().string().find(".tmp-"), std::string::npos);
    ++files;
  }
  EXPECT_EQ(files, 2 + data.spots.size());
}

TEST(Calibrate, MotionWritesARobotModelAndAReport) {
  testing::TempDir dir("command-motion");
  core::RandomStream rng(2, "command/motion");
  const auto data = testing::synthetic_tracking({0.0202 / 0.0205, 0.055, 0.05, 0.01}, {}, rng);
  testing::write_file(dir / "track.csv", testing::tracking_table_csv(data));
  auto o = options_for(CalibrateOptions::Kind::kMotion, dir, "track.csv");
  ::testing::internal::CaptureStdout();
  EXPECT_EQ(run_calibrate(o), 0);
  const std::string out = ::testing::internal::GetCapturedStdout();
  EXPECT_THAT(out, HasSubstr("Motion fit: 4 of 4"));
  EXPECT_THAT(out, HasSubstr("robot epuck1: speed_factor "));
  EXPECT_THAT(out, HasSubstr("robot epuck2: speed_factor "));
  const auto robot = epuck::load_epuck_model(core::ModelDocument::load_file(o.out));
  EXPECT_NEAR(robot.speed_factor, 0.0202 / 0.0205, 0.002);
  // The lag and slip are written (their recovery within the intervals: test_fit_motion).
  EXPECT_GT(robot.motor_time_constant, 0.0);
  EXPECT_NE(robot.lateral_slip, 0.0);
  EXPECT_EQ(robot.drive_integration, epuck::EpuckModel::DriveIntegration::kArc);
  // The robots' own fits: a table in the report and the spread in the fit file.
  const auto robots = testing::read_file(o.report_dir / "robots.csv");
  EXPECT_THAT(robots, HasSubstr("\nepuck1,1,"));
  EXPECT_THAT(robots, HasSubstr("\nepuck2,1,"));
  const auto fit_json = testing::read_file(fit_file_of(o.out));
  EXPECT_THAT(fit_json, HasSubstr("\"spread_available\": true"));
  EXPECT_THAT(fit_json, HasSubstr("\"path\": \"epuck.motor.speed_factor\""));
  EXPECT_NEAR(robot.wheel_separation, 0.055, 0.005 * 0.055);
  EXPECT_TRUE(std::filesystem::exists(o.report_dir / "robot-epuck1.png"));
  EXPECT_TRUE(std::filesystem::exists(o.report_dir / "robot-epuck2-path.png"));
  EXPECT_TRUE(std::filesystem::exists(o.report_dir / "summary.txt"));
}

// Bad data files: an error naming file and line, and no output at all.
struct BadData {
  const char* name;
  CalibrateOptions::Kind kind;
  const char* text;
  const char* message;  // after "<file>:"
};

class CalibrateBadData : public ::testing::TestWithParam<BadData> {};

TEST_P(CalibrateBadData, FailsWithFileAndLineAndWritesNothing) {
  const auto& c = GetParam();
  testing::TempDir dir(std::string("command-bad-") + c.name);
  testing::write_file(dir / "data.csv", c.text);
  const auto o = options_for(c.kind, dir, "data.csv");
  try {
    run_calibrate(o);
    FAIL() << "no exception";
  } catch (const core::ModelError& e) {
    EXPECT_THAT(e.what(), HasSubstr((dir / "data.csv").string() + ":" + c.message));
  }
  EXPECT_FALSE(std::filesystem::exists(o.out));
  EXPECT_FALSE(std::filesystem::exists(o.report_dir));
  std::size_t files = 0;
  for ([[maybe_unused]] const auto& entry : std::filesystem::directory_iterator(dir.path())) {
    ++files;
  }
  EXPECT_EQ(files, 1u);  // only the data file
}

constexpr auto kFloor = CalibrateOptions::Kind::kPhotochromic;
constexpr auto kMotion = CalibrateOptions::Kind::kMotion;

INSTANTIATE_TEST_SUITE_P(
    Cases, CalibrateBadData,
    ::testing::Values(
        BadData{"floor_missing_column", kFloor, "time_s,irradiance_W_m2,g\n0,0,200\n",
                "1: missing column 'spot'"},
        BadData{"floor_non_monotonic", kFloor,
                "time_s,spot,irradiance_W_m2,g\n0,a,0,200\n5,a,0,200\n4,a,0,200\n",
                "4: time 4 s of spot 'a' is not after 5 s at line 3"},
        BadData{"floor_nan", kFloor, "time_s,spot,irradiance_W_m2,g\n0,a,0,200\n1,a,nan,200\n",
                "3: column 'irradiance_W_m2': 'nan' is not a finite number"},
        BadData{"floor_empty", kFloor, "", "1: empty file"},
        BadData{"floor_wrong_units", kFloor, "time_h,spot,irradiance_W_m2,g\n0,a,0,200\n",
                "1: column 'time_h': unknown unit 'h' for time"},
        BadData{"motion_missing_column", kMotion, "time_s,robot,x_m,y_m\n0,r,0,0\n",
                "1: missing column 'yaw_rad'"},
        BadData{"motion_non_monotonic", kMotion,
                "time_s,robot,x_m,y_m,yaw_rad,v_left_m_s,v_right_m_s\n1,r,0,0,0,0,0\n"
                "0.5,r,0,0,0,0,0\n",
                "3: time 0.5 s of robot 'r' is not after 1 s at line 2"},
        BadData{"motion_nan", kMotion,
                "time_s,robot,x_m,y_m,yaw_rad,v_left_m_s,v_right_m_s\n0,r,0,0,nan,0,0\n",
                "2: column 'yaw_rad': 'nan' is not a finite number"},
        BadData{"motion_empty", kMotion, "# only a comment\n", "1: empty file"},
        BadData{"motion_wrong_units", kMotion,
                "time_s,robot,x_m,y_m,yaw_rad,v_left_rpm,v_right_m_s\n0,r,0,0,0,0,0\n",
                "1: column 'v_left_rpm': unknown unit 'rpm' for v_left"}),
    [](const auto& param_info) { return std::string(param_info.param.name); });

TEST(Calibrate, BadOptionsAreRefusedBeforeReading) {
  testing::TempDir dir("command-options");
  CalibrateOptions o;
  o.kind = CalibrateOptions::Kind::kMotion;
  o.data = dir / "missing.csv";
  o.out = dir / "no-such-folder" / "model.xml";
  o.video = dir / "floor.avi";
  try {
    run_calibrate(o);
    FAIL() << "no exception";
  } catch (const core::UsageError& e) {
    EXPECT_THAT(e.what(), HasSubstr("no-such-folder' does not exist"));
    EXPECT_THAT(e.what(), HasSubstr("only photochromic calibration reads videos"));
    EXPECT_THAT(e.what(), HasSubstr("needs --regions"));
    EXPECT_THAT(e.what(), HasSubstr("missing.csv': no such file"));
  }
}

TEST(Calibrate, ABadPriorIsReportedWithItsLine) {
  testing::TempDir dir("command-prior");
  testing::write_file(dir / "spots.csv", "time_s,spot,irradiance_W_m2,g\n0,a,0,200\n");
  testing::write_file(dir / "prior.xml",
                      "<material>\n  <colouring per_irradiance=\"-1\"/>\n"
                      "</material>\n");
  auto o = options_for(kFloor, dir, "spots.csv");
  o.prior_material = dir / "prior.xml";
  try {
    run_calibrate(o);
    FAIL() << "no exception";
  } catch (const core::ModelError& e) {
    EXPECT_THAT(e.what(), HasSubstr("prior.xml:2:"));
  }
  EXPECT_FALSE(std::filesystem::exists(o.out));
}

}  // namespace
}  // namespace habanero::calibration
