#include "robots/epuck/epuck_model.h"

#include <algorithm>
#include <string>

#include "core/format.h"

namespace habanero::epuck {

double EpuckModel::proximity_response(double d) const {
  if (d >= proximity_range) return 0.0;
  double v = 0.0;
  if (proximity_curve == Curve::kRm41) {
    v = rm41_a * d * d + rm41_b * d + rm41_c;
  } else {
    const auto& t = proximity_table;
    if (d <= t.front().distance) {
      v = t.front().value;
    } else if (d >= t.back().distance) {
      v = t.back().value;
    } else {
      const auto hi = std::upper_bound(t.begin(), t.end(), d, [](double x, const auto& p) {
        return x < p.distance;
      });
      const auto lo = hi - 1;
      const double f = (d - lo->distance) / (hi->distance - lo->distance);
      v = lo->value + f * (hi->value - lo->value);
    }
  }
  return std::clamp(v, 0.0, 1.0);
}

EpuckModel load_epuck_model(const core::ModelDocument& document) {
  using core::Range;
  core::ModelReader reader(document);
  auto root = reader.root("epuck");
  EpuckModel m;

  // Admissible ranges: a small differential-drive robot (centimetres, up to 2 kg); usual
  // ranges: an e-puck (0.2 kg, 7 cm across, 4.1 cm wheels). Outside the first the file is
  // refused, outside the second it loads with a warning (docs/models.md).
  auto body = root.child("body");
  m.mass = body.number("mass", Range::between(0.02, 2.0).usual(0.1, 0.4));
  m.body_radius = body.number("radius", Range::between(0.01, 0.2).usual(0.03, 0.04));
  m.body_height = body.number("height", Range::between(0.005, 0.3).usual(0.03, 0.08));
  m.clearance = body.number("clearance", Range::between(0, 0.02).usual(0.0005, 0.005));
  m.com_x = body.number("com_x", 0.0, Range::between(-0.05, 0.05).usual(-0.01, 0.01));
  m.com_height = body.number("com_height", Range{0.0, 0.2, true, false}.usual(0.005, 0.04));
  // Principal moments of a body of at most 2 kg within 0.2 m: below 2 x 0.2^2 kg m^2.
  const Range inertia = Range{0.0, 0.08, true, false}.usual(1e-5, 1e-3);
  m.inertia = {body.number("ixx", inertia), body.number("iyy", inertia),
               body.number("izz", inertia)};
  if (body.valid()) {
    // Any rigid body's principal moments obey the triangle inequality.
    const char* names[] = {"ixx", "iyy", "izz"};
    for (int k = 0; k < 3; ++k) {
      const double a = m.inertia[k], b = m.inertia[(k + 1) % 3], c = m.inertia[(k + 2) % 3];
      if (a > 0 && b > 0 && c > 0 && a > (b + c) * (1 + 1e-9)) {
        body.attribute_error(names[k], "must not exceed the sum of the other two principal "
                                       "moments (" + core::format_number(b + c, 6) +
                                       " kg m^2): no rigid body has such an inertia");
      }
    }
  }

  auto wheels = root.child("wheels");
  m.wheel_radius = wheels.number("radius", Range::between(0.005, 0.1).usual(0.019, 0.022));
  m.wheel_separation = wheels.number("separation", Range::between(0.01, 0.4).usual(0.045, 0.06));
  m.wheel_mass = wheels.number("mass", Range{0.0, 0.5, true, false}.usual(0.001, 0.02));
  m.tyre_friction = wheels.number("friction", Range::between(0, 3).usual(0.3, 1.5));
  m.max_torque = wheels.number("max_torque", Range{0.0, 10.0, true, false}.usual(0.01, 0.2));
  m.max_speed = wheels.number("max_speed", Range{0.0, 1.0, true, false}.usual(0.1, 0.16));
  m.command_limit = wheels.number("command_limit", Range{0.0, 1.0, true, false}.usual(0.1, 0.16));
  if (body.valid() && wheels.valid() && m.wheel_separation > 2 * m.body_radius + 0.02) {
    wheels.attribute_error("separation", "must be within the body's diameter (" +
                                             core::format_number(2 * m.body_radius, 6) +
                                             " m) plus 2 cm");
  }
  if (body.valid() && wheels.valid() && m.mass <= 2 * m.wheel_mass) {
    body.attribute_error("mass", "must exceed the two wheels' mass");
  }
  const std::string drive = wheels.choice("drive", {"contact", "hinge"}, "contact");
  m.wheel_drive = drive == "hinge" ? EpuckModel::WheelDrive::kHinge
                                   : EpuckModel::WheelDrive::kContact;
  const std::string integration = wheels.choice("integration", {"ode", "arc"}, "ode");
  m.drive_integration = integration == "arc" ? EpuckModel::DriveIntegration::kArc
                                             : EpuckModel::DriveIntegration::kOde;
  if (m.drive_integration == EpuckModel::DriveIntegration::kArc &&
      m.wheel_drive == EpuckModel::WheelDrive::kHinge) {
    wheels.attribute_error("integration", "\"arc\" corrects the contact wheel drive only "
                                          "(drive=\"contact\")");
  }
  // The contact model turns each wheel at its commanded speed whatever the load: true only if
  // the tyre slips before the stepper stalls, i.e. the torque limit's rim force exceeds the
  // friction a wheel can get carrying half the robot's weight (standard gravity).
  if (m.wheel_drive == EpuckModel::WheelDrive::kContact && wheels.valid() && body.valid()) {
    const double rim_force = m.max_torque / m.wheel_radius;
    const double traction = m.tyre_friction * m.mass * 9.80665 / 2;
    if (!(rim_force > traction)) {
      wheels.attribute_error(
          "drive", "\"contact\" needs max_torque / radius (" + std::to_string(rim_force) +
                       " N) above friction x half the weight (" + std::to_string(traction) +
                       " N), or the motors would stall before the tyres slip: use \"hinge\"");
    }
  }

  // <motor> is optional (files written before it had none); its absence means ideal motors.
  if (auto motor = root.optional_child("motor")) {
    m.speed_factor = motor->number("speed_factor", 1.0, Range::between(0.25, 4).usual(0.8, 1.2));
    m.motor_time_constant =
        motor->number("time_constant", 0.0, Range::between(0, 2).usual(0, 0.2));
    // Within +-0.1 s (sideslip angles up to 0.1 x 4.9 rad/s at full turn) the axle's ground
    // speed stays below max_speed whatever the wheels do (sqrt(v^2 + (k v omega)^2) peaks at
    // v = max_speed, omega = 0 while |k| < sqrt(3) x separation / max_speed = 0.7 s), so the
    // physics' contact margin needs no change.
    m.lateral_slip = motor->number("lateral_slip", 0.0, Range::between(-0.1, 0.1).usual(-0.02, 0.02));
    if (m.lateral_slip != 0 && m.wheel_drive == EpuckModel::WheelDrive::kHinge) {
      motor->attribute_error("lateral_slip", "is simulated by the contact wheel drive only "
                                             "(wheels drive=\"contact\"); the hinge model's "
                                             "wheels are bodies with their own friction");
    }
  }

  auto skids = root.child("skids");
  m.skid_radius = skids.number("radius", Range{0.0, 0.02, true, false}.usual(0.001, 0.01));
  m.skid_front_x = skids.number("front_x", Range{0.0, 0.2, true, false}.usual(0.01, 0.04));
  m.skid_back_x = skids.number("back_x", Range{-0.2, 0.0, false, true}.usual(-0.04, -0.01));
  m.skid_clearance = skids.number("clearance", Range::between(0, 0.01).usual(0, 0.002));

  auto prox = root.child("proximity");
  m.proximity_height = prox.number("height", Range{0.0, 0.3, true, false}.usual(0.01, 0.06));
  m.proximity_range = prox.number("range", Range{0.0, 1.0, true, false}.usual(0.02, 0.1));
  const auto sensors = prox.children("sensor");
  if (prox.valid() && sensors.size() != 8) {
    prox.error("<proximity> needs exactly 8 <sensor> elements, found " +
               std::to_string(sensors.size()));
  }
  for (std::size_t i = 0; i < sensors.size() && i < 8; ++i) {
    m.proximity_angles[i] = sensors[i].number("angle", Range::between(-7, 7));
  }
  const std::string curve = prox.choice("curve", {"rm41", "table"}, "rm41");
  if (curve == "rm41") {
    m.proximity_curve = EpuckModel::Curve::kRm41;
    auto q = prox.child("rm41");
    m.rm41_a = q.number("a");
    m.rm41_b = q.number("b");
    m.rm41_c = q.number("c");
    if (auto t = prox.optional_child("table")) {
      for (const auto& p : t->children("point")) (void)p.number("distance"), (void)p.number("value");
    }
  } else {
    m.proximity_curve = EpuckModel::Curve::kTable;
    if (auto q = prox.optional_child("rm41")) {
      (void)q->number("a"), (void)q->number("b"), (void)q->number("c");
    }
    auto t = prox.child("table");
    double last = -1.0;
    for (const auto& p : t.children("point")) {
      ProximityCurvePoint pt{p.number("distance", Range::between(0, 1)),
                             p.number("value", Range::between(0, 1))};
      if (pt.distance <= last) p.attribute_error("distance", "must increase from point to point");
      last = pt.distance;
      m.proximity_table.push_back(pt);
    }
    if (t.valid() && m.proximity_table.size() < 2) t.error("<table> needs at least 2 <point>");
  }

  auto ground = root.child("ground");
  const auto gs = ground.children("sensor");
  if (ground.valid() && gs.size() != 3) {
    ground.error("<ground> needs exactly 3 <sensor> elements, found " + std::to_string(gs.size()));
  }
  for (std::size_t i = 0; i < gs.size() && i < 3; ++i) {
    m.ground_positions[i] = {gs[i].number("x", Range::between(-0.2, 0.2)),
                             gs[i].number("y", Range::between(-0.2, 0.2))};
  }
  m.ground_magenta_darkening = ground.number("magenta_darkening", Range::between(0, 1));
  auto filter = ground.child("filter");
  m.ground_window = filter.integer("window", 1, 100);
  m.ground_majority = filter.integer("majority", 0, 300);
  m.ground_black = filter.number("black", Range::between(0, 1));
  m.ground_white = filter.number("white", Range::between(0, 1));
  if (filter.valid() && m.ground_majority >= 3 * m.ground_window) {
    filter.attribute_error("majority", "must be below 3 x window");
  }

  auto noise = root.child("noise");
  m.wheel_noise = noise.number("wheels", Range::between(0, 1).usual(0, 0.2));
  m.proximity_noise = noise.number("proximity", Range::between(0, 1).usual(0, 0.2));
  m.ground_noise = noise.number("ground", Range::between(0, 1).usual(0, 0.2));

  reader.finish();
  return m;
}

}  // namespace habanero::epuck
