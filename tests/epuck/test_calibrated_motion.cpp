// Calibrated motion end to end: the simulator drives robots with known motors and geometry,
// `calibrate motion`'s fit takes the tracking log back to those values within its intervals,
// and the simulator run with the robot model the fit writes reproduces the log within the
// tracker's noise.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "calibration/fit_file.h"
#include "calibration/fit_motion.h"
#include <nlohmann/json.hpp>

#include "core/format.h"
#include "core/random.h"
#include "tests/calibration/test_support.h"
#include "tests/epuck/scene.h"

namespace habanero::testing {
namespace {

constexpr double kTrackerSigma = 0.001;  // m
constexpr double kTrackerYawSigma = 0.01;  // rad

struct Truth {
  double speed_factor, separation, time_constant, lateral_slip;
  std::vector<std::string> overrides() const {
    return {"epuck.motor.speed_factor=" + std::to_string(speed_factor),
            "epuck.wheels.separation=" + std::to_string(separation),
            "epuck.motor.time_constant=" + std::to_string(time_constant),
            "epuck.motor.lateral_slip=" + std::to_string(lateral_slip),
            "epuck.wheels.integration=arc"};
  }
};

// Random piecewise-constant commands, as a tracked robot's controller would send them: arcs,
// straights, spins and stops, changing every 0.5-1.5 s. At most 0.10 m/s: with a speed factor
// up to 1.02 and 3 sigma of wheel noise the ground speed stays below the steppers' 0.129 m/s,
// whose clamp the fit's model does not have (near it the fit reads a smaller speed factor).
std::vector<std::pair<double, double>> commands(std::uint64_t seed, int steps) {
  core::RandomStream rng(seed, "test/commands");
  std::vector<std::pair<double, double>> out;
  double l = 0, r = 0;
  int next = 0;
  for (int k = 0; k < steps; ++k) {
    if (k == next) {
      const double pick = rng.uniform();
      if (pick < 0.3) {
        l = r = rng.uniform(0.03, 0.10);
      } else if (pick < 0.5) {
        l = rng.uniform(0.03, 0.08) * (rng.bernoulli(0.5) ? 1 : -1);
        r = -l;
      } else if (pick < 0.9) {
        l = rng.uniform(-0.04, 0.10);
        r = rng.uniform(-0.04, 0.10);
      } else {
        l = r = 0;
      }
      next = k + static_cast<int>(rng.uniform(5, 15));
    }
    out.emplace_back(l, r);
  }
  return out;
}

// The robot's poses at every control step (exact), driven by `cmds` with the RM 4.1 wheel
// noise of seed `seed`.
std::vector<epuck::Pose3> drive(const app::ModelSet& m,
                                const std::vector<std::pair<double, double>>& cmds,
                                std::uint64_t seed) {
  auto swarm = make_swarm(m, arena_from(kOpenFloor), {{0, 0, 0.5}}, /*noise=*/true, seed);
  auto& r = *swarm->robots()[0];
  std::vector<epuck::Pose3> poses{r.pose()};
  for (const auto& [left, right] : cmds) {
    swarm->step(constant_wheels(left, right));
    poses.push_back(r.pose());
  }
  return poses;
}

calibration::TrackedRobot tracked(const std::string& name, const std::vector<epuck::Pose3>& poses,
                                  const std::vector<std::pair<double, double>>& cmds,
                                  core::RandomStream& tracker) {
  calibration::TrackedRobot robot{name, {}};
  for (std::size_t i = 0; i < poses.size(); ++i) {
    calibration::TrackedPose p;
    p.time = 0.1 * static_cast<double>(i);
    p.x = poses[i].x + kTrackerSigma * tracker.gaussian();
    p.y = poses[i].y + kTrackerSigma * tracker.gaussian();
    p.yaw = std::remainder(poses[i].yaw + kTrackerYawSigma * tracker.gaussian(),
                           2 * std::numbers::pi);
    const auto c = i < cmds.size() ? cmds[i] : cmds.back();
    p.command_left = c.first;
    p.command_right = c.second;
    p.line = static_cast<int>(i) + 2;
    robot.poses.push_back(p);
  }
  return robot;
}

double rms_position(const std::vector<epuck::Pose3>& a, const calibration::TrackedRobot& b) {
  double sum = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    sum += std::pow(a[i].x - b.poses[i].x, 2) + std::pow(a[i].y - b.poses[i].y, 2);
  }
  return std::sqrt(sum / (2.0 * static_cast<double>(a.size())));
}

void expect_in_interval(const calibration::FitSummary& s, const char* name, double truth,
                        const std::string& who) {
  const auto* p = s.find(name);
  ASSERT_NE(p, nullptr) << name;
  EXPECT_LE(p->lower, truth) << who << " " << name << " = " << p->value << " [" << p->lower
                             << ", " << p->upper << "], truth " << truth;
  EXPECT_GE(p->upper, truth) << who << " " << name << " = " << p->value << " [" << p->lower
                             << ", " << p->upper << "], truth " << truth;
}

TEST(CalibratedMotion, SimulatedLogIsFittedBackAndTheFittedRobotReproducesIt) {
  // One robot model, three robots of 40 s each (independent runs: no collisions), RM 4.1 wheel
  // noise on, a tracker of 1 mm and 0.01 rad.
  const Truth truth{0.965, 0.0552, 0.06, 0.015};
  const auto models = shipped_models(truth.overrides());
  core::RandomStream tracker(11, "test/tracker");
  calibration::TrackingData data;
  data.description = "simulated tracking log";
  std::vector<std::vector<epuck::Pose3>> exact;
  std::vector<std::vector<std::pair<double, double>>> cmds;
  for (int i = 0; i < 3; ++i) {
    cmds.push_back(commands(100 + static_cast<std::uint64_t>(i), 400));
    exact.push_back(drive(models, cmds.back(), 7 + static_cast<std::uint64_t>(i)));
    data.robots.push_back(tracked("r" + std::to_string(i), exact.back(), cmds.back(), tracker));
  }
  const auto nominal = shipped_models();
  const auto fit = calibration::fit_motion(data, nominal.robot.wheel_radius,
                                           nominal.robot.wheel_separation,
                                           calibration::MotionFitOptions());
  ASSERT_TRUE(fit.summary.converged) << fit.summary.full_report();
  ASSERT_FALSE(fit.summary.ill_conditioned) << fit.summary.conditioning;
  // Fitted back within the fit's 95 % intervals.
  expect_in_interval(fit.summary, "motor.speed_factor", truth.speed_factor, "pooled");
  expect_in_interval(fit.summary, "wheels.separation", truth.separation, "pooled");
  expect_in_interval(fit.summary, "motor.time_constant", truth.time_constant, "pooled");
  expect_in_interval(fit.summary, "motor.lateral_slip", truth.lateral_slip, "pooled");

  // The robot model the fit writes, run with the same commands and wheel noise, reproduces the
  // log within the noise: the RMS of (replay - log) is within what the tracker's noise and the
  // fit's own uncertainty explain, sqrt(tracker^2 + u^2), where u is the 95th percentile of
  // the RMS distance between the replay and runs with 40 parameter vectors drawn from the
  // fit's covariance (measured: replay 1.5-1.8 mm, tracker 1.0 mm, u 4-6 mm). The
  // uncalibrated robot is 4-7 cm off: more than 5 times that bound.
  calibration::testing::TempDir dir("calibrated-motion");
  const auto file = dir / "fitted.xml";
  calibration::write_robot_model(file, fit, HABANERO_MODELS_DIR "/epuck.xml", data);
  app::ModelSources sources;
  sources.robot_file = file;
  const auto fitted = app::load_model_set(sources);
  const auto& s = fit.summary;
  ASSERT_TRUE(s.covariance_available);
  const Eigen::MatrixXd chol = s.internal_covariance.llt().matrixL();
  core::RandomStream draws(13, "test/draws");
  std::vector<app::ModelSet> drawn;
  for (int d = 0; d < 40; ++d) {
    Eigen::VectorXd z(chol.rows());
    for (Eigen::Index k = 0; k < z.size(); ++k) z[k] = draws.gaussian();
    const Eigen::VectorXd u = chol * z;
    std::vector<std::string> overrides = {"epuck.wheels.integration=arc"};
    for (std::size_t k = 0; k < s.correlated.size(); ++k) {
      const auto& p = s.parameters[static_cast<std::size_t>(s.correlated[k])];
      const double internal = s.internal_estimate[k] + u[static_cast<Eigen::Index>(k)];
      const double value = p.transform == calibration::Transform::kLog ? std::exp(internal)
                                                                        : internal;
      overrides.push_back("epuck." + p.name + "=" + core::shortest_number(value));
    }
    app::ModelSources one = sources;
    one.overrides = overrides;
    drawn.push_back(app::load_model_set(one));
  }
  for (std::size_t i = 0; i < 3; ++i) {
    const std::uint64_t seed = 7 + i;
    const auto replay = drive(fitted, cmds[i], seed);
    const auto plain = drive(nominal, cmds[i], seed);
    const auto& logged = data.robots[i];
    std::vector<double> spread;
    for (const auto& m : drawn) {
      const auto run = drive(m, cmds[i], seed);
      double sum = 0;
      for (std::size_t k = 0; k < run.size(); ++k) {
        sum += std::pow(run[k].x - replay[k].x, 2) + std::pow(run[k].y - replay[k].y, 2);
      }
      spread.push_back(std::sqrt(sum / (2.0 * static_cast<double>(run.size()))));
    }
    std::sort(spread.begin(), spread.end());
    const double u95 = spread[spread.size() * 95 / 100 - 1];  // 38th of 40
    const double tracker_rms = rms_position(exact[i], logged);
    const double replay_rms = rms_position(replay, logged);
    const double plain_rms = rms_position(plain, logged);
    EXPECT_LT(replay_rms, std::hypot(tracker_rms, u95))
        << "robot " << i << ": replay " << replay_rms * 1000 << " mm RMS, tracker "
        << tracker_rms * 1000 << " mm, fit uncertainty " << u95 * 1000 << " mm";
    EXPECT_GT(plain_rms, 5 * std::hypot(tracker_rms, u95))
        << "robot " << i << ": nominal " << plain_rms * 1000;
    RecordProperty("replay_rms_mm_" + std::to_string(i), std::to_string(replay_rms * 1000));
    RecordProperty("tracker_rms_mm_" + std::to_string(i), std::to_string(tracker_rms * 1000));
    RecordProperty("fit_u95_mm_" + std::to_string(i), std::to_string(u95 * 1000));
    RecordProperty("nominal_rms_mm_" + std::to_string(i), std::to_string(plain_rms * 1000));
  }
}

TEST(CalibratedMotion, EachRobotOfALogIsFittedAloneAndTheirSpreadIsWritten) {
  // Three robots, each with its own motors: each robot's own fit finds its own values within
  // its intervals, and the fit file holds their spread for a perturbation file.
  const Truth truths[3] = {{0.95, 0.0540, 0.04, 0.010},
                           {0.99, 0.0555, 0.09, 0.020},
                           {1.02, 0.0525, 0.06, 0.000}};
  core::RandomStream tracker(12, "test/tracker");
  calibration::TrackingData data;
  data.description = "three robots";
  for (int i = 0; i < 3; ++i) {
    const auto m = shipped_models(truths[i].overrides());
    const auto c = commands(200 + static_cast<std::uint64_t>(i), 400);
    data.robots.push_back(
        tracked("r" + std::to_string(i), drive(m, c, 20 + static_cast<std::uint64_t>(i)), c, tracker));
  }
  const auto nominal = shipped_models();
  const auto fit = calibration::fit_motion(data, nominal.robot.wheel_radius,
                                           nominal.robot.wheel_separation,
                                           calibration::MotionFitOptions());
  ASSERT_EQ(fit.per_robot.size(), 3u);
  for (int i = 0; i < 3; ++i) {
    const auto& r = fit.per_robot[static_cast<std::size_t>(i)];
    ASSERT_TRUE(r.used) << r.robot << ": " << r.reason;
    expect_in_interval(r.summary, "motor.speed_factor", truths[i].speed_factor, r.robot);
    expect_in_interval(r.summary, "wheels.separation", truths[i].separation, r.robot);
    expect_in_interval(r.summary, "motor.time_constant", truths[i].time_constant, r.robot);
    expect_in_interval(r.summary, "motor.lateral_slip", truths[i].lateral_slip, r.robot);
  }
  // The fit file's spread: the sample mean and covariance of the three robots' estimates on
  // the fit's internal scale (log of the speed factor: its variance is that of the logs).
  calibration::testing::TempDir dir("calibrated-spread");
  const auto members = calibration::fit_members(fit);
  calibration::write_fit_file(dir / "m.fit.json", fit.summary, "motion", "epuck",
                              dir / "m.xml", members);
  const auto j = nlohmann::json::parse(calibration::testing::read_file(dir / "m.fit.json"));
  ASSERT_TRUE(j["robots"]["spread_available"].get<bool>());
  EXPECT_EQ(j["robots"]["count"].get<int>(), 3);
  double logs[3], mean = 0;
  for (int i = 0; i < 3; ++i) {
    logs[i] = std::log(fit.per_robot[static_cast<std::size_t>(i)].parameters.speed_factor);
    mean += logs[i] / 3;
  }
  double var = 0;
  for (double v : logs) var += (v - mean) * (v - mean) / 2;
  EXPECT_NEAR(j["robots"]["mean"][0].get<double>(), mean, 1e-12);
  EXPECT_NEAR(j["robots"]["covariance"][0][0].get<double>(), var, 1e-12);
}

}  // namespace
}  // namespace habanero::testing
