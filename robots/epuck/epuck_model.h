#pragma once
// Parameters of the e-puck (models/epuck.xml). Every value's source is given in the model file.
#include <Eigen/Core>
#include <array>
#include <vector>

#include "core/model.h"

namespace habanero::epuck {

struct ProximityCurvePoint {
  double distance;  ///< metres from the sensor
  double value;     ///< normalised reading
};

struct EpuckModel {
  // Body.
  double mass = 0.0;          ///< whole robot, kg
  double body_radius = 0.0;   ///< m
  double body_height = 0.0;   ///< m
  double clearance = 0.0;     ///< height of the body's underside above the floor, m
  double com_x = 0.0;         ///< centre of mass ahead of the axle, m
  double com_height = 0.0;    ///< centre of mass above the floor, m
  Eigen::Vector3d inertia = Eigen::Vector3d::Zero();  ///< principal moments of the chassis, kg m^2

  // Wheels and motors.
  /// How the wheels are simulated (docs/physics.md, "Wheel models"). kContact: the chassis is
  /// the robot's only body and each wheel is a sphere on it whose floor contact drives the
  /// surface at the stepper's speed (ODE contact motion), within the tyre's friction; the
  /// torque limit must exceed what traction allows, so it never binds. kHinge: two wheel
  /// bodies on motor hinges with the torque limit (the model validated first; 1.9-2.2x the solver
  /// cost at the same sub-step).
  enum class WheelDrive { kContact, kHinge } wheel_drive = WheelDrive::kContact;
  /// How a physics sub-step moves the contact-driven robot (docs/physics.md, "Arcs in a
  /// sub-step"). kOde: as ODE's semi-implicit step does, along the heading at the sub-step's
  /// start (the path trails the heading by omega x substep / 2: a sideslip of 0.047 rad at
  /// 1 rad/s with 100 ms sub-steps) and with its first-order rotation update (turns short by
  /// (omega x substep)^2 / 12: 0.64 % at 2.8 rad/s); the shipped model's choice, kept so that
  /// results stay as they were. kArc: along the exact arc's chord direction (a sideways tyre
  /// speed of v x omega x substep / 2) with ODE's finite rotation mode (turns exact): what the
  /// motion fit's model assumes, so `calibrate motion` writes it. Contact drive only.
  enum class DriveIntegration { kOde, kArc } drive_integration = DriveIntegration::kOde;
  double wheel_radius = 0.0;      ///< m
  double wheel_separation = 0.0;  ///< axle length between the wheels' contact points, m
  double wheel_mass = 0.0;        ///< each, kg
  double tyre_friction = 0.0;     ///< Coulomb coefficient of tyre on floor
  double max_torque = 0.0;        ///< stepper torque limit per wheel, N m
  double max_speed = 0.0;         ///< fastest the steppers turn, m/s at the rim
  double command_limit = 0.0;     ///< RM 4.1 clamp on commanded wheel speed, m/s

  // Motors as calibration measures them (`calibrate motion`, docs/calibration.md). The defaults
  // (1, 0, 0) are the ideal motors of every model before them: results are unchanged bit for
  // bit. Simulated in the physics profile; the abstract profile, like the original ARGoS e-puck,
  // has none of them (docs/models.md).
  /// Ground speed per commanded rim speed (r_eff / r_nominal: tyre compression, longitudinal
  /// slip, stepper calibration).
  double speed_factor = 1.0;
  /// First-order lag of each wheel's speed behind its command, s (0: none).
  double motor_time_constant = 0.0;
  /// Sideways skid in turns: lateral speed -lateral_slip x v x omega (m/s) at the axle, so the
  /// sideslip angle is -lateral_slip x omega; s. Needs the contact wheel drive.
  double lateral_slip = 0.0;

  // Skids (frictionless support points under the body, front and back).
  double skid_radius = 0.0;   ///< m
  double skid_front_x = 0.0;  ///< m ahead of the axle
  double skid_back_x = 0.0;   ///< m (negative: behind the axle)
  double skid_clearance = 0.0;  ///< gap between a skid and the floor when level, m

  // Proximity sensors.
  std::array<double, 8> proximity_angles{};  ///< headings in the robot frame, rad
  double proximity_height = 0.0;             ///< m above the floor
  double proximity_range = 0.0;              ///< rays end here, m from the sensor
  enum class Curve { kRm41, kTable } proximity_curve = Curve::kRm41;
  /// RM 4.1 quadratic a d^2 + b d + c (d in metres), clipped to [0, 1].
  double rm41_a = 0.0, rm41_b = 0.0, rm41_c = 0.0;
  std::vector<ProximityCurvePoint> proximity_table;  ///< ascending distance, linear between

  // Ground sensors and RM 4.1's majority filter.
  std::array<Eigen::Vector2d, 3> ground_positions{};  ///< robot frame, m
  int ground_window = 5;        ///< readings kept per sensor
  int ground_majority = 10;     ///< more than this many of the window*3 values decide
  double ground_black = 0.1;    ///< a value below is black
  double ground_white = 0.95;   ///< a value above is white
  /// Relative drop of a ground sensor's reading over fully coloured (magenta) coating: the
  /// reading is grey level x (1 - magenta_darkening x coloured fraction).
  double ground_magenta_darkening = 0.0;

  // Noise (RM 4.1).
  double wheel_noise = 0.0;      ///< sigma of multiplicative Gaussian on wheel speed
  double proximity_noise = 0.0;  ///< half-width of uniform additive noise
  double ground_noise = 0.0;     ///< half-width of uniform additive noise

  /// Proximity reading at distance d (metres) from the sensor, before noise.
  double proximity_response(double d) const;
};

EpuckModel load_epuck_model(const core::ModelDocument& document);

}  // namespace habanero::epuck
