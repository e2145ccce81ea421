#include "world/physics_model.h"

#include <cmath>

namespace habanero::world {

int PhysicsModel::substeps_per_control_step() const {
  return static_cast<int>(std::lround(control_step / substep));
}

PhysicsModel load_physics_model(const core::ModelDocument& document) {
  using core::Range;
  core::ModelReader reader(document);
  auto root = reader.root("physics");
  PhysicsModel m;

  auto step = root.child("step");
  m.control_step = step.number("control", Range::positive());
  m.substep = step.number("substep", Range::positive());
  m.solver = step.choice("solver", {"step", "quickstep"}, "step") == "step" ? Solver::kStep
                                                                           : Solver::kQuickStep;
  m.quickstep_iterations = step.integer("quickstep_iterations", 20, 1, 1000);
  m.quickstep_island_bodies = step.integer("quickstep_island_bodies", 0, 0, 100000);
  if (m.substep > 0 && m.control_step > 0) {
    const double n = m.control_step / m.substep;
    if (std::abs(n - std::round(n)) > 1e-9 || std::round(n) < 1) {
      step.attribute_error("substep", "must divide the control step (" +
                                          std::to_string(m.control_step) + " s) evenly");
    }
  }

  m.gravity = root.child("gravity").number("g", Range::non_negative());

  auto joints = root.child("joints");
  m.erp = joints.number("erp", Range::between(0, 1));
  m.cfm = joints.number("cfm", Range::non_negative());

  auto contact = root.child("contact");
  m.contact_erp = contact.number("erp", Range::between(0, 1));
  m.contact_cfm = contact.number("cfm", Range::non_negative());
  m.contact_surface_layer = contact.number("surface_layer", 0.0, Range::non_negative());
  m.max_correcting_velocity = contact.number("max_correcting_velocity", Range::positive());
  m.robot_wall_friction = contact.number("robot_wall_friction", Range::non_negative());
  m.robot_robot_friction = contact.number("robot_robot_friction", Range::non_negative());
  m.contact_margin = contact.number("margin", Range::non_negative());
  m.floor_margin =
      contact.number("floor_margin", PhysicsModel{}.floor_margin, Range::non_negative());
  m.floor_cell_size = root.child("floor_field").number("cell_size", Range::positive());
  reader.finish();
  return m;
}

}  // namespace habanero::world
