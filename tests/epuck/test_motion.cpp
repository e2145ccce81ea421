// Motion acceptance of the ODE e-puck against differential-drive kinematics (noise off).
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <numbers>

#include "calibration/fit_motion.h"
#include "core/error.h"
#include "tests/epuck/scene.h"

namespace habanero::testing {
namespace {

constexpr double kDeg = std::numbers::pi / 180;

TEST(EpuckMotion, StraightLineTenSecondsAtTenCentimetresPerSecond) {
  const auto m = shipped_models();
  auto swarm = make_swarm(m, arena_from(kOpenFloor), {{0, 0, 0.3}});
  auto& r = *swarm->robots()[0];
  const auto start = r.pose();
  for (int k = 0; k < 100; ++k) swarm->step(constant_wheels(0.1, 0.1));
  const auto end = r.pose();
  const Eigen::Vector2d d(end.x - start.x, end.y - start.y);
  const Eigen::Vector2d heading(std::cos(0.3), std::sin(0.3));
  const double along = d.dot(heading);
  const double lateral = std::abs(heading.x() * d.y() - heading.y() * d.x());
  EXPECT_NEAR(d.norm(), 1.0, 0.01) << "distance within 1 % of 1.000 m";
  EXPECT_NEAR(along, 1.0, 0.01);
  EXPECT_LT(lateral, 0.005) << "lateral drift below 5 mm";
  RecordProperty("distance_m", std::to_string(d.norm()));
}

TEST(EpuckMotion, RotationInPlaceAtKinematicRate) {
  const auto m = shipped_models();
  auto swarm = make_swarm(m, arena_from(kOpenFloor), {{0, 0, 0}});
  auto& r = *swarm->robots()[0];
  // Spin up for one control step, then measure the unwrapped yaw over 5 s.
  swarm->step(constant_wheels(0.05, -0.05));
  double yaw = r.pose().yaw, turned = 0;
  const auto p0 = r.pose();
  for (int k = 0; k < 50; ++k) {
    swarm->step(constant_wheels(0.05, -0.05));
    const double y = r.pose().yaw;
    turned += wrap_angle(y - yaw);
    yaw = y;
  }
  const double rate = turned / 5.0;
  const double expected = -2 * 0.05 / m.robot.wheel_separation;  // clockwise
  EXPECT_NEAR(rate / expected, 1.0, 0.01) << "rate " << rate << " expected " << expected;
  const auto p1 = r.pose();
  EXPECT_LT(std::hypot(p1.x - p0.x, p1.y - p0.y), 0.002) << "turns in place";
}

// Least-squares circle through points (Kasa fit): returns centre and radius.
Eigen::Vector3d fit_circle(const std::vector<Eigen::Vector2d>& pts) {
  Eigen::MatrixXd a(pts.size(), 3);
  Eigen::VectorXd b(pts.size());
  for (std::size_t i = 0; i < pts.size(); ++i) {
    a(i, 0) = 2 * pts[i].x();
    a(i, 1) = 2 * pts[i].y();
    a(i, 2) = 1;
    b(i) = pts[i].squaredNorm();
  }
  const Eigen::Vector3d s = a.colPivHouseholderQr().solve(b);
  return {s(0), s(1), std::sqrt(s(2) + s(0) * s(0) + s(1) * s(1))};
}

TEST(EpuckMotion, ArcHasKinematicTurningRadius) {
  const auto m = shipped_models();
  auto swarm = make_swarm(m, arena_from(kOpenFloor), {{0, 0, 0}});
  auto& r = *swarm->robots()[0];
  const double vl = 0.05, vr = 0.10;
  swarm->step(constant_wheels(vl, vr));
  std::vector<Eigen::Vector2d> pts;
  for (int k = 0; k < 80; ++k) {
    swarm->step(constant_wheels(vl, vr));
    pts.emplace_back(r.pose().x, r.pose().y);
  }
  const double expected = m.robot.wheel_separation / 2 * (vr + vl) / (vr - vl);
  const auto c = fit_circle(pts);
  EXPECT_NEAR(c.z() / expected, 1.0, 0.02) << "radius " << c.z() << " expected " << expected;
  // Counter-clockwise arc: centre on the robot's left at the start.
  EXPECT_NEAR(c.y(), expected, 0.02 * expected);
}

TEST(EpuckMotion, AtRestSixtySecondsNoDriftNoTiltNoJitter) {
  const auto m = shipped_models();
  auto swarm = make_swarm(m, arena_from(kOpenFloor), {{0.2, -0.1, 1.0}});
  auto& r = *swarm->robots()[0];
  swarm->step(constant_wheels(0, 0));  // let contacts settle for one step
  const auto p0 = r.pose();
  double max_step = 0, max_speed = 0;
  auto prev = p0;
  for (int k = 0; k < 600; ++k) {
    swarm->step(constant_wheels(0, 0));
    const auto p = r.pose();
    ASSERT_LT(std::abs(p.pitch), 0.5 * kDeg);
    ASSERT_LT(std::abs(p.roll), 0.5 * kDeg);
    max_step = std::max(max_step, std::hypot(p.x - prev.x, p.y - prev.y));
    max_speed = std::max(max_speed, r.planar_velocity().head<2>().norm());
    prev = p;
  }
  const auto p1 = r.pose();
  EXPECT_LT(std::hypot(p1.x - p0.x, p1.y - p0.y), 0.0005);
  EXPECT_LT(std::abs(wrap_angle(p1.yaw - p0.yaw)), 0.001);
  // No jitter: nothing moves more than a micrometre in a control step.
  EXPECT_LT(max_step, 1e-6);
  EXPECT_LT(max_speed, 1e-5);
}

// Largest |pitch|, |roll| of a robot driving straight on for 60 s with RM 4.1's wheel noise: the
// speed changes every control step and the chassis pitches onto a skid.
double largest_driving_tilt(const app::ModelSet& m) {
  auto swarm = make_swarm(m, arena_from(kOpenFloor), {{-3, 0, 0}}, /*noise=*/true, 7);
  auto& r = *swarm->robots()[0];
  double tilt = 0;
  for (int k = 0; k < 600; ++k) {
    swarm->step(constant_wheels(0.1, 0.1));
    tilt = std::max({tilt, std::abs(r.pose().pitch), std::abs(r.pose().roll)});
  }
  return tilt;
}

TEST(EpuckMotion, DrivingWithWheelNoiseSettlesOnASkidWithoutRocking) {
  // The skids catch a level robot at 0.4 degrees of pitch (docs/physics.md); the speculative
  // floor contacts keep the chassis there, as 5 ms sub-steps do.
  const double shipped = largest_driving_tilt(shipped_models());
  EXPECT_LT(shipped, 0.5 * kDeg);
  EXPECT_GT(shipped, 0.3 * kDeg) << "the robot does pitch onto a skid";
  // Without the floor margin a landing skid sinks in and is popped out: the check can fail.
  const double bare = largest_driving_tilt(shipped_models({"physics.contact.floor_margin=0"}));
  EXPECT_GT(bare, 1.0 * kDeg);
  RecordProperty("tilt_deg", std::to_string(shipped / kDeg));
}

constexpr const char* kWallArena =
    "<arena name=\"wall\"><floor x_min=\"-10\" x_max=\"10\" y_min=\"-10\" y_max=\"10\" "
    "colour=\"white\"/>"
    "<box x=\"0.205\" y=\"0\" size_x=\"0.01\" size_y=\"1\" size_z=\"0.1\"/></arena>";

// Starting from rest at full speed, in any heading, alone, beside another robot or beside a
// wall (within the contact margin, so they share constraint rows): the chassis tips back onto
// its rear skid (0.38 degrees) and nothing else. ODE's solver fails on the degenerate rows with
// either friction bound of the drive in some of these scenes (the box bound beside the wall at
// several headings, the Coulomb bound at RENDEZVOUS POINT's seed 3 start, which it threw onto its
// back); the redone sub-steps must save every one.
TEST(EpuckMotion, FullSpeedStartsInEveryHeadingStayUprightWithoutSolverFailures) {
  const auto m = shipped_models();
  std::vector<double> yaws = {-0.9480217153340994};
  for (int k = 0; k < 72; ++k) yaws.push_back(k * std::numbers::pi / 36);
  double worst = 0;
  int redone = 0;
  for (const double yaw : yaws) {
    // Robots 0 and 1 side by side 1 cm apart, robot 2 alone, robots 3 and 4 5 and 15 mm from
    // the wall's face (x = 0.2).
    auto swarm = make_swarm(m, arena_from(kWallArena),
                            {{-0.2, 0.3, yaw},
                             {-0.12, 0.3, yaw + 0.5},
                             {-0.5, -0.2, -yaw},
                             {0.16, -0.3, yaw},
                             {0.15, 0.0, yaw + 1.0}});
    double tilt = 0;
    for (int k = 0; k < 10; ++k) {
      swarm->step(constant_wheels(0.12, k < 5 ? 0.12 : -0.12));
      for (const auto& r : swarm->robots()) {
        tilt = std::max({tilt, std::abs(r->pose().pitch), std::abs(r->pose().roll)});
      }
    }
    EXPECT_EQ(swarm->world().warnings(), 0) << "yaw " << yaw;
    EXPECT_LT(tilt, 1 * kDeg) << "yaw " << yaw;
    worst = std::max(worst, tilt);
    redone += swarm->world().redone_substeps();
  }
  RecordProperty("largest_tilt_deg", std::to_string(worst / kDeg));
  RecordProperty("redone_substeps", std::to_string(redone));

  // RENDEZVOUS POINT's first start pose for seed 3, where the Coulomb bound (the default)
  // failed and threw the robot onto its back: the redo is exercised here. If the first attempt
  // no longer fails, the recovery is untested: find a scene that still fails.
  app::ModelSources sources;
  sources.mission = "rendezvous-point";
  const auto rv = app::load_model_set(sources);
  epuck::SwarmSetup setup;
  setup.robots = 1;
  setup.seed = 3;
  auto swarm = std::make_unique<epuck::Swarm>(rv.physics, rv.arena, rv.robot, rv.scenario.start,
                                              setup);
  double tilt = 0;
  for (int k = 0; k < 10; ++k) {
    swarm->step(constant_wheels(0.12, 0.12));
    const auto p = swarm->robots()[0]->pose();
    tilt = std::max({tilt, std::abs(p.pitch), std::abs(p.roll)});
  }
  EXPECT_GT(swarm->world().redone_substeps(), 0);
  EXPECT_EQ(swarm->world().warnings(), 0);
  EXPECT_LT(tilt, 1 * kDeg);
}

// The hinge wheel model (wheel bodies on motor hinges) at the 50 ms sub-step it needs.
app::ModelSet hinge_models() {
  return shipped_models({"epuck.wheels.drive=hinge", "physics.step.substep=0.05",
                         "physics.contact.margin=0.013"});
}

// Yaw turned per second while spinning in place at +-0.05 m/s, over the kinematic rate.
double spin_rate_ratio(const app::ModelSet& m) {
  auto swarm = make_swarm(m, arena_from(kOpenFloor), {{0, 0, 0}});
  auto& r = *swarm->robots()[0];
  swarm->step(constant_wheels(0.05, -0.05));
  double yaw = r.pose().yaw, turned = 0;
  for (int k = 0; k < 50; ++k) {
    swarm->step(constant_wheels(0.05, -0.05));
    turned += wrap_angle(r.pose().yaw - yaw);
    yaw = r.pose().yaw;
  }
  return turned / 5.0 / (-2 * 0.05 / m.robot.wheel_separation);
}

TEST(EpuckMotion, HingeWheelModelStillMeetsTheSpinLimitAndItsWheelsSlipOnAWall) {
  const auto m = hinge_models();
  ASSERT_EQ(m.robot.wheel_drive, epuck::EpuckModel::WheelDrive::kHinge);
  EXPECT_NEAR(spin_rate_ratio(m), 1.0, 0.01);
  // Against a wall the hinges' measured rates show the tyres slipping at the commanded rate
  // (the contact drive reports its commanded rate by construction).
  auto swarm = make_swarm(m, arena_from(kWallArena), {{0.0, 0.0, 0.0}});
  auto& r = *swarm->robots()[0];
  for (int k = 0; k < 100; ++k) swarm->step(constant_wheels(0.12, 0.12));
  EXPECT_LT(std::abs(r.planar_velocity().x()), 0.002);
  for (int w = 0; w < 2; ++w) {
    EXPECT_GT(r.wheel_rate(w) / (0.12 / m.robot.wheel_radius), 0.9) << "wheel " << w;
  }
}

// Both wheel models follow differential-drive kinematics along an S-curve of arcs and a spin
// (20 s, 1.5 m, 22.6 rad turned in all): against the exact integration of the commands, the
// end heading is within 1 % of the angle turned (the spin limit), and the contact drive ends at
// least as close to the kinematic end point as the validated hinge model (measured: 23 and
// 31 mm; the heading errors of 0.25 % carried along the path make most of it).
TEST(EpuckMotion, ContactAndHingeWheelModelsFollowTheKinematicPath) {
  auto command = [](int k) -> std::pair<double, double> {
    if (k < 60) return {0.10, 0.06};
    if (k < 120) return {0.04, 0.12};
    if (k < 150) return {0.08, -0.08};
    return {0.11, 0.11};
  };
  const double start_yaw = 0.4;
  const auto contact = shipped_models();
  const auto hinge = hinge_models();
  ASSERT_EQ(contact.robot.wheel_drive, epuck::EpuckModel::WheelDrive::kContact);
  const double b = contact.robot.wheel_separation;
  // Exact unicycle integration over each 100 ms control step.
  double x = 0, y = 0, yaw = start_yaw, turned = 0;
  for (int k = 0; k < 200; ++k) {
    const auto [l, r] = command(k);
    const double v = (l + r) / 2, w = (r - l) / b, dt = 0.1;
    if (std::abs(w) < 1e-12) {
      x += v * dt * std::cos(yaw);
      y += v * dt * std::sin(yaw);
    } else {
      x += v / w * (std::sin(yaw + w * dt) - std::sin(yaw));
      y -= v / w * (std::cos(yaw + w * dt) - std::cos(yaw));
    }
    yaw += w * dt;
    turned += std::abs(w) * dt;
  }
  double error[2] = {0, 0};
  const app::ModelSet* models[2] = {&contact, &hinge};
  for (int i = 0; i < 2; ++i) {
    auto swarm = make_swarm(*models[i], arena_from(kOpenFloor), {{0, 0, start_yaw}});
    auto& r = *swarm->robots()[0];
    for (int k = 0; k < 200; ++k) {
      const auto [l, rr] = command(k);
      swarm->step(constant_wheels(l, rr));
    }
    const auto p = r.pose();
    error[i] = std::hypot(p.x - x, p.y - y);
    EXPECT_LT(std::abs(wrap_angle(p.yaw - yaw)), 0.01 * turned) << (i == 0 ? "contact" : "hinge");
  }
  EXPECT_LE(error[0], error[1]) << "contact " << error[0] * 1000 << " mm, hinge "
                                << error[1] * 1000 << " mm off the kinematic end point";
  RecordProperty("contact_end_error_mm", std::to_string(error[0] * 1000));
  RecordProperty("hinge_end_error_mm", std::to_string(error[1] * 1000));
}


// The calibrated motors (models/epuck.xml <motor>) against their analytic solutions.

TEST(EpuckMotors, LagFollowsTheFirstOrderStepResponse) {
  // From rest, a first-order lag of tau covers v (t - tau (1 - e^{-t/tau})) by time t.
  const double tau = 0.25, v = 0.1;
  const auto m = shipped_models({"epuck.motor.time_constant=" + std::to_string(tau)});
  ASSERT_DOUBLE_EQ(m.robot.motor_time_constant, tau);
  auto swarm = make_swarm(m, arena_from(kOpenFloor), {{0, 0, 0.7}});
  auto& r = *swarm->robots()[0];
  const auto start = r.pose();
  double worst = 0;
  for (int k = 1; k <= 30; ++k) {
    swarm->step(constant_wheels(v, v));
    const double t = 0.1 * k;
    const double expected = v * (t - tau * (1 - std::exp(-t / tau)));
    const double d = std::hypot(r.pose().x - start.x, r.pose().y - start.y);
    worst = std::max(worst, std::abs(d - expected));
    // Within 0.5 mm or 1 %: the drive is exact per control step, the solver adds its own slack.
    EXPECT_NEAR(d, expected, std::max(5e-4, 0.01 * expected)) << "t = " << t << " s";
  }
  // Without the lag the robot is 2.3 cm further on after 0.3 s (v tau (1 - e^{-1.2})): the
  // tolerance above tells the two apart.
  const auto ideal = shipped_models();
  auto fast = make_swarm(ideal, arena_from(kOpenFloor), {{0, 0, 0.7}});
  for (int k = 0; k < 3; ++k) fast->step(constant_wheels(v, v));
  const auto& f = fast->robots()[0]->pose();
  EXPECT_NEAR(std::hypot(f.x, f.y), 0.03, 5e-4);
  RecordProperty("worst_error_mm", std::to_string(worst * 1000));
}

TEST(EpuckMotors, SpeedFactorScalesTheGroundSpeed) {
  const auto m = shipped_models({"epuck.motor.speed_factor=0.9"});
  auto swarm = make_swarm(m, arena_from(kOpenFloor), {{0, 0, -1.2}});
  auto& r = *swarm->robots()[0];
  for (int k = 0; k < 100; ++k) swarm->step(constant_wheels(0.1, 0.1));
  EXPECT_NEAR(std::hypot(r.pose().x, r.pose().y), 0.9, 0.009) << "within 1 % of 0.9 m";
  // The turn rate scales too: a spin in place at 0.05 m/s commanded turns at 0.9 x 2 x 0.05 / b.
  auto spin = make_swarm(m, arena_from(kOpenFloor), {{0, 0, 0}});
  auto& s = *spin->robots()[0];
  spin->step(constant_wheels(-0.05, 0.05));
  double yaw = s.pose().yaw, turned = 0;
  for (int k = 0; k < 30; ++k) {
    spin->step(constant_wheels(-0.05, 0.05));
    turned += wrap_angle(s.pose().yaw - yaw);
    yaw = s.pose().yaw;
  }
  EXPECT_NEAR(turned / 3.0 / (0.9 * 0.1 / m.robot.wheel_separation), 1.0, 0.01);
}

TEST(EpuckMotors, LateralSlipGivesTheSideslipAngleOfTheModel) {
  // On a steady arc the exact path's chord over a step points half-way between the headings at
  // its ends, turned by the sideslip angle -k omega (v_lat = -k v omega, docs/calibration.md).
  // With integration "ode" the sub-step moves along its start heading: the chord trails
  // by omega x substep / 2 more.
  const double vl = 0.05, vr = 0.10;
  auto sideslip = [&](const std::string& heading, double k) {
    const auto m = shipped_models({"epuck.motor.lateral_slip=" + std::to_string(k),
                                   "epuck.wheels.integration=" + heading});
    auto swarm = make_swarm(m, arena_from(kOpenFloor), {{0, 0, 0.3}});
    auto& r = *swarm->robots()[0];
    for (int s = 0; s < 10; ++s) swarm->step(constant_wheels(vl, vr));
    double sum = 0;
    for (int s = 0; s < 40; ++s) {
      const auto p0 = r.pose();
      swarm->step(constant_wheels(vl, vr));
      const auto p1 = r.pose();
      const double mid = p0.yaw + 0.5 * wrap_angle(p1.yaw - p0.yaw);
      sum += wrap_angle(std::atan2(p1.y - p0.y, p1.x - p0.x) - mid);
    }
    return sum / 40;
  };
  const double omega = (vr - vl) / 0.053;
  const double start = sideslip("ode", 0), mid = sideslip("arc", 0), slip = sideslip("arc", 0.02);
  EXPECT_NEAR(start, -0.05 * omega, 0.03 * 0.05 * omega) << "the sub-step's trail";
  EXPECT_NEAR(mid, 0.0, 5e-4) << "no skid without slip";
  EXPECT_NEAR(slip, -0.02 * omega, 0.03 * 0.02 * omega)
      << "sideslip " << slip << " rad, model " << -0.02 * omega;
  RecordProperty("start_rad", std::to_string(start));
  RecordProperty("mid_rad", std::to_string(mid));
  RecordProperty("slip_rad", std::to_string(slip));
}

TEST(EpuckMotors, HingeDriveRefusesLateralSlip) {
  try {
    shipped_models({"epuck.wheels.drive=hinge", "epuck.motor.lateral_slip=0.01",
                    "physics.step.substep=0.05", "physics.contact.margin=0.013"});
    FAIL() << "accepted";
  } catch (const core::ModelError& e) {
    EXPECT_NE(std::string(e.what()).find("lateral_slip"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("contact"), std::string::npos) << e.what();
  }
  EXPECT_THROW(shipped_models({"epuck.wheels.drive=hinge", "epuck.wheels.integration=arc",
                               "physics.step.substep=0.05", "physics.contact.margin=0.013"}),
               core::ModelError);
}

TEST(EpuckMotors, CalibratedMotorsFollowTheMotionFitModel) {
  // The simulator with lag, slip, speed factor and a non-nominal separation against the motion
  // model `calibrate motion` fits (calibration/fit_motion.h), driven by the same commands:
  // what the fit estimates is what the simulator simulates.
  const double factor = 0.95, tau = 0.08, slip = 0.01, separation = 0.0545;
  const auto m = shipped_models({"epuck.motor.speed_factor=0.95", "epuck.motor.time_constant=0.08",
                                 "epuck.motor.lateral_slip=0.01", "epuck.wheels.separation=0.0545",
                                 "epuck.wheels.integration=arc"});
  const auto ideal =
      shipped_models({"epuck.wheels.separation=0.0545", "epuck.wheels.integration=arc"});
  auto command = [](int k) -> std::pair<double, double> {
    const int phase = (k / 15) % 5;
    const double table[5][2] = {{0.10, 0.06}, {0.04, 0.12}, {0.08, -0.08}, {0.11, 0.11},
                                {0.12, 0.02}};
    return {table[phase][0], table[phase][1]};
  };
  calibration::MotionState<double> model{0, 0, 0.4, 0, 0};
  auto swarm = make_swarm(m, arena_from(kOpenFloor), {{0, 0, 0.4}});
  auto plain = make_swarm(ideal, arena_from(kOpenFloor), {{0, 0, 0.4}});
  double worst = 0, worst_yaw = 0, ideal_off = 0;
  for (int k = 0; k < 150; ++k) {
    const auto [l, r] = command(k);
    swarm->step(constant_wheels(l, r));
    plain->step(constant_wheels(l, r));
    calibration::advance_motion(model, factor, separation, tau, slip, l, r, 0.1, 0.005);
    const auto p = swarm->robots()[0]->pose();
    const auto q = plain->robots()[0]->pose();
    worst = std::max(worst, std::hypot(p.x - model.x, p.y - model.y));
    worst_yaw = std::max(worst_yaw, std::abs(wrap_angle(p.yaw - model.yaw)));
    ideal_off = std::max(ideal_off, std::hypot(q.x - model.x, q.y - model.y));
  }
  // 15 s and 1.3 m of driving with integration "arc": the two agree within 2 mm and 2 mrad
  // (measured 0.83 mm), while the same robot with ideal motors ends up 7 cm away.
  EXPECT_LT(worst, 0.002) << "worst " << worst * 1000 << " mm";
  EXPECT_LT(worst_yaw, 0.002);
  EXPECT_GT(ideal_off, 10 * worst) << "ideal motors " << ideal_off * 1000 << " mm off";
  RecordProperty("worst_mm", std::to_string(worst * 1000));
  RecordProperty("ideal_motors_mm", std::to_string(ideal_off * 1000));
}

TEST(EpuckMotion, IntoAWallNoPenetrationStaysUprightWheelsSlip) {
  const auto m = shipped_models();
  auto swarm = make_swarm(m, arena_from(kWallArena), {{0.0, 0.0, 0.0}});
  auto& r = *swarm->robots()[0];
  const double face = 0.2;  // wall's near face
  double worst = -1, max_tilt = 0;
  for (int k = 0; k < 100; ++k) {
    swarm->step(constant_wheels(0.12, 0.12));
    const auto p = r.pose();
    // The body is a vertical cylinder of the model's radius around the robot frame origin.
    worst = std::max(worst, p.x + m.robot.body_radius - face);
    max_tilt = std::max({max_tilt, std::abs(p.pitch), std::abs(p.roll)});
  }
  EXPECT_LT(worst, 0.001) << "penetration below 1 mm";
  // It does reach the wall (speculative contacts must not hold it off at their margin).
  EXPECT_GT(r.pose().x + m.robot.body_radius - face, -0.0005);
  EXPECT_LT(max_tilt, 5 * kDeg) << "stays upright";
  // Blocked against the wall: the robot is still, its wheels keep turning (they slip).
  const auto v = r.planar_velocity();
  EXPECT_LT(std::abs(v.x()), 0.002);
  const double commanded_rate = 0.12 / m.robot.wheel_radius;
  for (int w = 0; w < 2; ++w) {
    EXPECT_GT(r.wheel_rate(w) / commanded_rate, 0.9) << "wheel " << w << " slips";
  }
  RecordProperty("max_penetration_mm", std::to_string(worst * 1000));
}

TEST(EpuckMotion, TwoRobotsHeadOnDoNotInterpenetrate) {
  const auto m = shipped_models();
  auto swarm =
      make_swarm(m, arena_from(kOpenFloor), {{-0.06, 0.0, 0.0}, {0.06, 0.0, std::numbers::pi}});
  // The bodies are cylinders from `clearance` to `clearance + height` along each robot's own z
  // axis; at impact they pitch a little, so compare their axes at the bottom and at the top.
  const auto& r = m.robot;
  double min_gap = 1;
  for (int k = 0; k < 100; ++k) {
    swarm->step(constant_wheels(0.12, 0.12));
    for (double z : {r.clearance, r.clearance + r.body_height}) {
      const auto a = swarm->robots()[0]->to_world({0, 0, z});
      const auto b = swarm->robots()[1]->to_world({0, 0, z});
      min_gap = std::min(min_gap, (a - b).head<2>().norm() - 2 * r.body_radius);
    }
  }
  EXPECT_GT(min_gap, -0.001) << "interpenetration below 1 mm";
  EXPECT_LT(min_gap, 0.0005) << "they do meet";
  RecordProperty("min_gap_mm", std::to_string(min_gap * 1000));
  for (auto& robot : swarm->robots()) {
    EXPECT_LT(std::abs(robot->pose().pitch), 5 * kDeg);
    EXPECT_LT(std::abs(robot->pose().roll), 5 * kDeg);
  }
}

}  // namespace
}  // namespace habanero::testing

