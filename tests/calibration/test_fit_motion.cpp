// The motion fit: recovering known wheel geometry, motor lag and slip from tracking logs (the
// fit's own model, and the shipped sample made differently), the robot model file it writes,
// and unidentifiable data reported as such.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

#include "calibration/fit_motion.h"
#include "core/error.h"
#include "core/model.h"
#include "core/random.h"
#include "robots/epuck/epuck_model.h"
#include "synthetic.h"
#include "test_support.h"

namespace habanero::calibration {
namespace {

using ::testing::HasSubstr;

constexpr double kNominalRadius = 0.0205;  // models/epuck.xml
constexpr double kNominalSeparation = 0.053;

void expect_close(const MotionFit& fit, const MotionParameters& truth, double k) {
  const double values[] = {truth.speed_factor, truth.wheel_separation, truth.motor_time_constant,
                           truth.lateral_slip};
  for (std::size_t i = 0; i < 4; ++i) {
    const auto& p = fit.summary.parameters[i];
    ASSERT_TRUE(std::isfinite(p.standard_error)) << p.name;
    EXPECT_LE(std::abs(p.value - values[i]), k * p.standard_error)
        << p.name << ": " << p.value << " vs truth " << values[i] << " (SE " << p.standard_error
        << ")";
  }
}

TEST(MotionFit, RecoversPerturbedGeometryLagAndSlip) {
  core::RandomStream rng(1, "motion-fit/known");
  const MotionParameters truth{0.0199 / kNominalRadius, 0.0562, 0.07, 0.03};
  const auto data = testing::synthetic_tracking(truth, {}, rng);
  const auto fit = fit_motion(data, kNominalRadius, kNominalSeparation, MotionFitOptions());
  EXPECT_TRUE(fit.summary.converged) << fit.summary.full_report();
  EXPECT_FALSE(fit.summary.ill_conditioned) << fit.summary.conditioning;
  expect_close(fit, truth, 4.0);
  // Stated tolerances, far inside what the simulator's users care about.
  EXPECT_NEAR(fit.parameters.speed_factor, truth.speed_factor, 0.002 * truth.speed_factor);
  EXPECT_NEAR(fit.parameters.wheel_separation, truth.wheel_separation,
              0.005 * truth.wheel_separation);
  EXPECT_NEAR(fit.parameters.motor_time_constant, truth.motor_time_constant, 0.005);
  EXPECT_NEAR(fit.parameters.lateral_slip, truth.lateral_slip, 0.01);
}

TEST(MotionFit, RobustToTrackerMixUps) {
  core::RandomStream rng(2, "motion-fit/outliers");
  const MotionParameters truth{0.0208 / kNominalRadius, 0.0515, 0.04, 0.01};
  testing::SyntheticMotionOptions options;
  options.outlier_fraction = 0.03;
  const auto data = testing::synthetic_tracking(truth, options, rng);
  const auto fit = fit_motion(data, kNominalRadius, kNominalSeparation, MotionFitOptions());
  expect_close(fit, truth, 4.0);
  EXPECT_GT(fit.summary.outlier_count, 0u);
}

TEST(MotionFit, SampleLogRecoversItsGenerator) {
  // models/data/sample-tracking.csv: RM 4.1 wheel noise, Euler integration, rounding and 1 %
  // marker mix-ups on top of r = 0.0201 m, b = 0.0555 m, tau = 0.06 s, slip 0.02 s
  // (calibration/samples.h).
  const auto data = load_tracking_table(HABANERO_MODELS_DIR "/data/sample-tracking.csv");
  const auto fit = fit_motion(data, kNominalRadius, kNominalSeparation, MotionFitOptions());
  EXPECT_TRUE(fit.summary.converged);
  EXPECT_FALSE(fit.summary.ill_conditioned);
  EXPECT_NEAR(fit.parameters.speed_factor, 0.0201 / kNominalRadius, 0.005 * 0.0201 / kNominalRadius);
  EXPECT_NEAR(fit.parameters.wheel_separation, 0.0555, 0.01 * 0.0555);
  EXPECT_NEAR(fit.parameters.motor_time_constant, 0.06, 0.01);
  EXPECT_NEAR(fit.parameters.lateral_slip, 0.02, 0.01);
  // The mix-ups (1 % of poses) are found.
  const double injected = 0.01 * static_cast<double>(data.pose_count());
  EXPECT_GT(static_cast<double>(fit.summary.outlier_count) / 3.0, 0.7 * injected);
}

TEST(MotionFit, WritesARobotModelTheSimulatorLoads) {
  core::RandomStream rng(3, "motion-fit/xml");
  const auto data = testing::synthetic_tracking({0.0201 / kNominalRadius, 0.0548, 0.05, 0.0}, {}, rng);
  const auto fit = fit_motion(data, kNominalRadius, kNominalSeparation, MotionFitOptions());
  testing::TempDir dir("motion-xml");
  const std::filesystem::path base = HABANERO_MODELS_DIR "/epuck.xml";
  write_robot_model(dir / "epuck-fitted.xml", fit, base, data);
  const auto text = testing::read_file(dir / "epuck-fitted.xml");
  EXPECT_THAT(text, HasSubstr("provenance: habanero calibrate motion"));
  EXPECT_THAT(text, HasSubstr("motor.time_constant = "));
  EXPECT_THAT(text, HasSubstr("integration ode -> arc"));
  const auto fitted =
      epuck::load_epuck_model(core::ModelDocument::load_file(dir / "epuck-fitted.xml"));
  const auto original = epuck::load_epuck_model(core::ModelDocument::load_file(base));
  // Written with 10 significant digits.
  EXPECT_EQ(fitted.wheel_radius, original.wheel_radius) << "the geometry stays";
  EXPECT_NEAR(fitted.speed_factor, fit.parameters.speed_factor, 1e-9);
  EXPECT_NEAR(fitted.motor_time_constant, fit.parameters.motor_time_constant, 1e-10);
  EXPECT_NEAR(fitted.lateral_slip, fit.parameters.lateral_slip, 1e-10);
  EXPECT_EQ(fitted.drive_integration, epuck::EpuckModel::DriveIntegration::kArc);
  EXPECT_NEAR(fitted.wheel_separation, fit.parameters.wheel_separation,
              1e-9 * fitted.wheel_separation);
  // Everything else is the base model's.
  EXPECT_EQ(fitted.mass, original.mass);
  EXPECT_EQ(fitted.max_speed, original.max_speed);
  EXPECT_EQ(fitted.proximity_angles, original.proximity_angles);
  EXPECT_EQ(fitted.proximity_table.size(), original.proximity_table.size());
  EXPECT_EQ(fitted.ground_window, original.ground_window);
  EXPECT_EQ(fitted.wheel_noise, original.wheel_noise);
}

TEST(MotionFit, ConstantCommandsLeaveTheLagUndetermined) {
  // One long straight run: the lag never shows, and turning never happens.
  TrackingData data;
  data.description = "straight";
  TrackedRobot robot{"r", {}};
  for (int i = 0; i <= 200; ++i) {
    const double t = 0.05 * i;
    robot.poses.push_back({t, 0.1 * t, 0.0, 0.0, 0.1, 0.1, i + 2});
  }
  data.robots.push_back(robot);
  const auto fit = fit_motion(data, kNominalRadius, kNominalSeparation, MotionFitOptions());
  EXPECT_TRUE(fit.summary.ill_conditioned);
  EXPECT_THAT(fit.summary.brief_report(), HasSubstr("ILL-CONDITIONED"));
  EXPECT_NEAR(fit.parameters.speed_factor, 1.0, 1e-4);
}

TEST(MotionFit, RobotModelWithoutWheelsIsRefused) {
  MotionFit fit;
  fit.summary.parameters.resize(4);
  EXPECT_THROW(robot_model_xml(fit, "<epuck><body/></epuck>", "bad.xml", {}), core::ModelError);
}

}  // namespace
}  // namespace habanero::calibration
