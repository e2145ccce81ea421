// Calibration data loaders: what the formats mean (units, schedules, empty cells, the
// point-source conversion) and that bad data is refused with file:line messages.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cctype>
#include <cmath>
#include <numbers>
#include <string>

#include "calibration/csv.h"
#include "calibration/floor_data.h"
#include "calibration/motion_data.h"
#include "core/error.h"

namespace habanero::calibration {
namespace {

using ::testing::HasSubstr;

FloorData floor_from(const std::string& text, const PointSourceLed* led = nullptr) {
  return parse_floor_table(parse_csv(text, "spots.csv"), led);
}

// The message of the ModelError thrown by f, or "" if none was thrown.
template <typename F>
std::string model_error(F&& f) {
  try {
    f();
  } catch (const core::ModelError& e) {
    return e.what();
  }
  return "";
}

TEST(FloorTable, ReadsSpotsSchedulesUnitsAndEmptyCells) {
  const auto data = floor_from(
      "# comment lines and blank lines are skipped\n"
      "\n"
      "time_ms,spot,irradiance_mW_cm2,r,g,b\n"
      "0,a,0,240,236,235\n"
      "0,b,0,241,237,236\n"
      "500,a,2,239,235,234\n"  // 2 mW/cm^2 = 20 W/m^2 from 0.5 s on
      "750,a,0,,,\n"           // UV off between two frames: a schedule row only
      "1000,a,0,200,120,190\n"
      "1000,b,0,241,,236\n");  // green not measured
  ASSERT_EQ(data.spots.size(), 2u);
  EXPECT_EQ(data.observable, FloorObservable::kSrgb8);
  const FloorSpot& a = data.spots[0];
  EXPECT_EQ(a.name, "a");
  ASSERT_EQ(a.samples.size(), 3u);  // the schedule row is not a sample
  EXPECT_DOUBLE_EQ(a.samples[1].time, 0.5);
  EXPECT_EQ(a.samples[2].line, 8);
  ASSERT_EQ(a.schedule.size(), 2u);
  EXPECT_DOUBLE_EQ(a.irradiance_at(0.4), 0.0);
  EXPECT_DOUBLE_EQ(a.irradiance_at(0.5), 20.0);
  EXPECT_DOUBLE_EQ(a.irradiance_at(0.7), 20.0);
  EXPECT_DOUBLE_EQ(a.irradiance_at(0.75), 0.0);
  const FloorSpot& b = data.spots[1];
  EXPECT_TRUE(b.samples[1].observed[0]);
  EXPECT_FALSE(b.samples[1].observed[1]);
  EXPECT_EQ(data.observation_count(), 3u * 3 + 3 + 2);
}

TEST(FloorTable, ColumnSuffixesSelectWhatIsMeasured) {
  EXPECT_EQ(floor_from("time_s,spot,irradiance_W_m2,g_linear\n0,a,0,200\n").observable,
            FloorObservable::kLinear8);
  EXPECT_EQ(floor_from("time_s,spot,irradiance_W_m2,g_reflectance\n0,a,0,0.8\n").observable,
            FloorObservable::kReflectance);
  const auto density = floor_from("time_s,spot,irradiance_W_m2,r_density,g_density\n0,a,0,0,0\n");
  EXPECT_EQ(density.observable, FloorObservable::kDensity);
  EXPECT_TRUE(density.channels[0] && density.channels[1] && !density.channels[2]);
}

TEST(FloorTable, ClippedValuesAreDropped) {
  const auto data = floor_from("time_s,spot,irradiance_W_m2,r,g,b\n0,a,0,255,200,0\n");
  EXPECT_EQ(data.saturated, 2u);
  EXPECT_EQ(data.observation_count(), 1u);
}

TEST(FloorTable, PwmAndDistanceFollowThePointSourceLaw) {
  // E = (pwm/255) (m+1) P h^(m+1) / (2π (ρ² + h²)^((m+3)/2)), docs/sources.md §4.
  const PointSourceLed led{0.0065, 30.0 * std::numbers::pi / 180.0, 0.010, "test"};
  const double m = -std::log(2.0) / std::log(std::cos(led.half_angle));
  auto law = [&](double pwm, double rho) {
    return pwm / 255.0 * (m + 1) * led.power * std::pow(led.height, m + 1) /
           (2 * std::numbers::pi * std::pow(rho * rho + led.height * led.height, (m + 3) / 2));
  };
  const auto data = floor_from(
      "time_s,spot,pwm,distance_mm,g\n"
      "0,a,0,0,230\n"
      "1,a,200,0,230\n"
      "2,a,255,5,230\n",
      &led);
  const auto& s = data.spots[0];
  EXPECT_DOUBLE_EQ(s.irradiance_at(0.5), 0.0);
  EXPECT_NEAR(s.irradiance_at(1.5), law(200, 0.0), 1e-9 * law(200, 0.0));
  EXPECT_NEAR(s.irradiance_at(2.5), law(255, 0.005), 1e-9 * law(255, 0.005));
}

TEST(FloorTable, PwmNeedsAnLedModel) {
  EXPECT_THAT(model_error([] { floor_from("time_s,spot,pwm,distance_m,g\n0,a,0,0,230\n"); }),
              HasSubstr("spots.csv:1: pwm + distance_m need an LED model"));
}

TEST(FloorTable, LoadsTheShippedUvModuleLed) {
  const auto led = load_point_source_led(HABANERO_MODELS_DIR "/optics/uv-ring.xml", 1);
  EXPECT_DOUBLE_EQ(led.height, 0.010);
  EXPECT_DOUBLE_EQ(led.power, 0.0065);
  EXPECT_THAT(
      model_error([] { load_point_source_led(HABANERO_MODELS_DIR "/optics/uv-ring.xml", 42); }),
      HasSubstr("no LED with id 42"));
}

// Bad data: each case names the file and the line.
struct BadCase {
  const char* name;
  const char* text;
  const char* message;
};

class BadFloorTable : public ::testing::TestWithParam<BadCase> {};

TEST_P(BadFloorTable, IsRefusedWithFileAndLine) {
  const auto& c = GetParam();
  EXPECT_THAT(model_error([&] { floor_from(c.text); }), HasSubstr(c.message)) << c.name;
}

INSTANTIATE_TEST_SUITE_P(
    Cases, BadFloorTable,
    ::testing::Values(
        BadCase{"empty", "", "spots.csv:1: empty file: no header row"},
        BadCase{"only comments", "# nothing\n# here\n", "spots.csv:2: empty file: no header row"},
        BadCase{"header only", "time_s,spot,irradiance_W_m2,r,g,b\n", "no data rows"},
        BadCase{"missing spot", "time_s,irradiance_W_m2,r,g,b\n0,0,1,2,3\n",
                "spots.csv:1: missing column 'spot'"},
        BadCase{"missing irradiance", "time_s,spot,r,g,b\n0,a,1,2,3\n",
                "spots.csv:1: missing column 'irradiance_W_m2'"},
        BadCase{"missing colours", "time_s,spot,irradiance_W_m2\n0,a,0\n",
                "spots.csv:1: missing colour columns"},
        BadCase{"time unit", "time_min,spot,irradiance_W_m2,g\n0,a,0,1\n",
                "spots.csv:1: column 'time_min': unknown unit 'min' for time (accepted: time_s, "
                "time_ms)"},
        BadCase{"no unit", "time_s,spot,irradiance,g\n0,a,0,1\n",
                "spots.csv:1: column 'irradiance' has no unit"},
        BadCase{"colour unit", "time_s,spot,irradiance_W_m2,g_percent\n0,a,0,1\n",
                "unknown unit 'percent' for g"},
        BadCase{"unknown column", "time_s,spot,irradiance_W_m2,g,temperature_K\n0,a,0,1,300\n",
                "spots.csv:1: unknown column 'temperature_K'"},
        BadCase{"mixed colours", "time_s,spot,irradiance_W_m2,r,g_linear\n0,a,0,1,2\n",
                "measures something else"},
        BadCase{"ragged", "time_s,spot,irradiance_W_m2,g\n0,a,0,1\n1,a,0\n",
                "spots.csv:3: expected 4 fields (as the header at line 1), got 3"},
        BadCase{"nan", "time_s,spot,irradiance_W_m2,r,g,b\n0,a,0,1,2,3\n1,a,0,1,nan,3\n",
                "spots.csv:3: column 'g': 'nan' is not a finite number"},
        BadCase{"inf time", "time_s,spot,irradiance_W_m2,g\ninf,a,0,1\n",
                "spots.csv:2: column 'time_s': 'inf' is not a finite number"},
        BadCase{"text", "time_s,spot,irradiance_W_m2,g\n0,a,zero,1\n",
                "'zero' is not a finite number"},
        BadCase{"non-monotonic",
                "time_s,spot,irradiance_W_m2,g\n0,a,0,1\n0,b,0,1\n2,a,0,1\n1,a,0,1\n",
                "spots.csv:5: time 1 s of spot 'a' is not after 2 s at line 4 (times must "
                "increase per spot)"},
        BadCase{"repeated time", "time_s,spot,irradiance_W_m2,g\n1,a,0,1\n1,a,0,1\n",
                "spots.csv:3: time 1 s of spot 'a' is not after 1 s at line 2"},
        BadCase{"negative irradiance", "time_s,spot,irradiance_W_m2,g\n0,a,-1,1\n",
                "spots.csv:2: column 'irradiance_W_m2': -1 must be >= 0"},
        BadCase{"counts out of range", "time_s,spot,irradiance_W_m2,g\n0,a,0,300\n",
                "spots.csv:2: column 'g': 300 must be in [0, 255]"},
        BadCase{"no colour for a spot", "time_s,spot,irradiance_W_m2,g\n0,a,0,1\n0,b,5,\n",
                "spots.csv:3: spot 'b' has no colour values"},
        BadCase{"empty spot", "time_s,spot,irradiance_W_m2,g\n0,,0,1\n",
                "spots.csv:2: column 'spot' is empty"},
        BadCase{"quoted", "time_s,spot,irradiance_W_m2,g\n0,\"a\",0,1\n",
                "spots.csv:2: quoted fields are not supported"}),
    [](const auto& param_info) {
      std::string n = param_info.param.name;
      for (char& ch : n) ch = std::isalnum(static_cast<unsigned char>(ch)) ? ch : '_';
      return n;
    });

TEST(FloorTable, ReportsEveryBadLineAtOnce) {
  const auto message = model_error(
      [] { floor_from("time_s,spot,irradiance_W_m2,g\n0,a,0,nan\n1,a,0,1\n2,a,x,1\n"); });
  EXPECT_THAT(message, HasSubstr("spots.csv:2:"));
  EXPECT_THAT(message, HasSubstr("spots.csv:4:"));
}

TEST(TrackingTable, ReadsRobotsAndConvertsUnits) {
  const auto data =
      parse_tracking_table(parse_csv("time_s,robot,x_mm,y_mm,yaw_deg,v_left_mm_s,v_right_mm_s\n"
                                     "0,r1,10,20,90,50,60\n"
                                     "0,r2,0,0,0,0,0\n"
                                     "0.05,r1,11,20,91,50,60\n"
                                     "0.05,r2,0,0,0,0,0\n"
                                     "0.1,r1,12,20,92,50,60\n"
                                     "0.1,r2,0,0,0,0,0\n",
                                     "track.csv"));
  ASSERT_EQ(data.robots.size(), 2u);
  const auto& p = data.robots[0].poses[0];
  EXPECT_DOUBLE_EQ(p.x, 0.010);
  EXPECT_DOUBLE_EQ(p.y, 0.020);
  EXPECT_NEAR(p.yaw, std::numbers::pi / 2, 1e-15);
  EXPECT_DOUBLE_EQ(p.command_left, 0.05);
  EXPECT_DOUBLE_EQ(p.command_right, 0.06);
  EXPECT_EQ(data.pose_count(), 6u);
}

class BadTrackingTable : public ::testing::TestWithParam<BadCase> {};

TEST_P(BadTrackingTable, IsRefusedWithFileAndLine) {
  const auto& c = GetParam();
  EXPECT_THAT(model_error([&] { parse_tracking_table(parse_csv(c.text, "track.csv")); }),
              HasSubstr(c.message))
      << c.name;
}

constexpr const char* kTrackingHeader = "time_s,robot,x_m,y_m,yaw_rad,v_left_m_s,v_right_m_s\n";

INSTANTIATE_TEST_SUITE_P(
    Cases, BadTrackingTable,
    ::testing::Values(
        BadCase{"empty", "", "track.csv:1: empty file"},
        BadCase{"missing yaw", "time_s,robot,x_m,y_m,v_left_m_s,v_right_m_s\n0,r,0,0,0,0\n",
                "track.csv:1: missing column 'yaw_rad'"},
        BadCase{"wrong unit",
                "time_s,robot,x_cm,y_m,yaw_rad,v_left_m_s,v_right_m_s\n0,r,0,0,0,0,0\n",
                "track.csv:1: column 'x_cm': unknown unit 'cm' for x"},
        BadCase{"nan",
                "time_s,robot,x_m,y_m,yaw_rad,v_left_m_s,v_right_m_s\n0,r,0,0,0,0,0\n"
                "1,r,0,NaN,0,0,0\n",
                "track.csv:3: column 'y_m': 'NaN' is not a finite number"},
        BadCase{"non-monotonic",
                "time_s,robot,x_m,y_m,yaw_rad,v_left_m_s,v_right_m_s\n0,r,0,0,0,0,0\n"
                "2,r,0,0,0,0,0\n1,r,0,0,0,0,0\n3,r,0,0,0,0,0\n",
                "track.csv:4: time 1 s of robot 'r' is not after 2 s at line 3"},
        BadCase{"too short",
                "time_s,robot,x_m,y_m,yaw_rad,v_left_m_s,v_right_m_s\n0,r,0,0,0,0,0\n"
                "1,r,0,0,0,0,0\n",
                "track.csv:2: robot 'r' has 2 poses; a fit needs at least 3"}),
    [](const auto& param_info) {
      std::string n = param_info.param.name;
      for (char& ch : n) ch = std::isalnum(static_cast<unsigned char>(ch)) ? ch : '_';
      return n;
    });

TEST(VideoInputs, RegionsAndExposureLogAreChecked) {
  const auto regions =
      parse_regions(parse_csv("spot,x,y,w,h\na,0,0,10,10\nb,20,0,10,10\n", "regions.csv"));
  ASSERT_EQ(regions.size(), 2u);
  EXPECT_EQ(regions[1].x, 20);
  EXPECT_THAT(
      model_error([] { parse_regions(parse_csv("spot,x,y,w,h\na,0,0,0,10\n", "regions.csv")); }),
      HasSubstr("regions.csv:2: column 'w': 0 must be a whole number of pixels >= 1"));
  EXPECT_THAT(model_error([] {
                parse_regions(parse_csv("spot,x,y,w,h\na,0,0,5,5\na,1,1,5,5\n", "regions.csv"));
              }),
              HasSubstr("regions.csv:3: spot 'a' already has a region at line 2"));
  const auto log = parse_exposure_log(
      parse_csv("time_s,spot,irradiance_W_m2\n1,a,10\n3,a,0\n", "log.csv"), regions, nullptr);
  ASSERT_EQ(log.size(), 2u);
  EXPECT_EQ(log[0].second.size(), 2u);
  EXPECT_TRUE(log[1].second.empty());  // a dark control spot
  EXPECT_THAT(model_error([&] {
                parse_exposure_log(parse_csv("time_s,spot,irradiance_W_m2\n1,c,10\n", "log.csv"),
                                   regions, nullptr);
              }),
              HasSubstr("log.csv:2: spot 'c' has no region in the regions file"));
}

}  // namespace
}  // namespace habanero::calibration
