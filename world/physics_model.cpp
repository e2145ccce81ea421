#include "world/physics_model.h"

#include <cmath>

namespace habanero::world {

int PhysicsModel::substeps_per_control_step() const {
  return static_cast<int>(std::lround(control_step / substep));
}

// Every parameter has an admissible range (outside it the file is refused: the value is not
// physical, or the simulation cannot run with it) and, inside it, a usual range (outside it a
// warning: possible, but not a lab's e-puck arena on Earth). docs/models.md lists them.
PhysicsModel load_physics_model(const core::ModelDocument& document) {
  using core::Range;
  core::ModelReader reader(document);
  auto root = reader.root("physics");
  PhysicsModel m;

  auto step = root.child("step");
  m.control_step = step.number("control", Range{0.0, 10.0, true, false}.usual(0.01, 1.0));
  m.substep = step.number("substep", Range{1e-5, 1.0, false, false}.usual(1e-4, 0.1));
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

  // 0 (no gravity) to 100 m/s^2 (10 g); Earth's surface: 9.78 to 9.84.
  m.gravity = root.child("gravity").number("g", Range::between(0, 100).usual(9.7, 9.9));

  auto joints = root.child("joints");
  m.erp = joints.number("erp", Range::between(0, 1).usual(0.1, 1));
  m.cfm = joints.number("cfm", Range::between(0, 1e-3).usual(0, 1e-5));

  auto contact = root.child("contact");
  m.contact_erp = contact.number("erp", Range::between(0, 1).usual(0.05, 1));
  // Above 1e-3 the contacts are so soft that a robot sinks through the floor.
  m.contact_cfm = contact.number("cfm", Range::between(0, 1e-3).usual(0, 1e-5));
  m.contact_surface_layer =
      contact.number("surface_layer", 0.0, Range::between(0, 0.005).usual(0, 0.001));
  m.max_correcting_velocity =
      contact.number("max_correcting_velocity", Range{0.0, 10.0, true, false}.usual(0.01, 1));
  m.robot_wall_friction =
      contact.number("robot_wall_friction", Range::between(0, 2).usual(0.05, 1.2));
  m.robot_robot_friction =
      contact.number("robot_robot_friction", Range::between(0, 2).usual(0.05, 1.2));
  m.contact_margin = contact.number("margin", Range::between(0, 0.2).usual(0.005, 0.05));
  // 0 is allowed (ODE's touching contacts) but lets a landing skid sink in: robots rock and
  // tip (docs/physics.md), hence the warning.
  m.floor_margin = contact.number("floor_margin", PhysicsModel{}.floor_margin,
                                  Range::between(0, 0.01).usual(1e-4, 0.005));
  // The field's cells: 1 mm (finer than the camera resolves by far; a 1.2 x 1.7 m arena then
  // has 2 M cells) to 0.1 m.
  auto floor_field = root.child("floor_field");
  m.floor_cell_size =
      floor_field.number("cell_size", Range::between(0.001, 0.1).usual(0.002, 0.02));
  // Above 0.01 a released cell would read visibly whiter than it is (the camera's 8-bit grey
  // levels are 0.004 of x apart at the shipped densities).
  m.floor_white_fraction = floor_field.number("white_fraction", PhysicsModel{}.floor_white_fraction,
                                              Range::between(0, 0.01).usual(0, 1e-4));
  m.floor_release_interval =
      floor_field.number("release_interval", PhysicsModel{}.floor_release_interval,
                         Range{0.0, 3600.0, true, false}.usual(0.1, 100));
  reader.finish();
  return m;
}

}  // namespace habanero::world
