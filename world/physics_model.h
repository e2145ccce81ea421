#pragma once
// Solver and contact parameters of the rigid-body simulation (models/physics.xml).
#include <string>

#include "core/model.h"

namespace habanero::world {

enum class Solver { kStep, kQuickStep };

/// Defaults are models/physics.xml's values (the file is what runs; these serve code that builds
/// a model by hand).
struct PhysicsModel {
  /// Control step, seconds (RM 4.1: 100 ms).
  double control_step = 0.1;
  /// Physics sub-step, seconds; control_step must be an integer multiple of it.
  double substep = 0.1;
  Solver solver = Solver::kStep;
  /// Iterations of dWorldQuickStep (solver = quickstep only).
  int quickstep_iterations = 20;
  /// Islands with more bodies than this are stepped with QuickStep even when solver = step
  /// (0 disables the hybrid).
  int quickstep_island_bodies = 0;
  /// Gravitational acceleration, m/s^2 (downwards).
  double gravity = 9.81;
  /// Global error reduction parameter and constraint force mixing of the joints.
  double erp = 0.95;
  double cfm = 1e-9;
  /// Contact error reduction and mixing (ODE soft_erp, soft_cfm).
  double contact_erp = 0.2;
  double contact_cfm = 1e-9;
  /// Depth of allowed penetration before contacts push back, metres.
  double contact_surface_layer = 0.0;
  /// Maximum velocity with which contacts correct penetration, m/s.
  double max_correcting_velocity = 0.1;
  /// Coulomb coefficients (dContactApprox1) between a robot's body and walls, and between robots.
  double robot_wall_friction = 0.3;
  double robot_robot_friction = 0.3;
  /// Speculative contact margin of robot bodies, metres: contacts exist from this gap on. It
  /// must exceed the distance two robots close in one sub-step (2 x 0.129 m/s x substep).
  double contact_margin = 0.026;
  /// Speculative margin of the wheels and skids against the floor, metres: each gets its floor
  /// contact from this gap on, so a sub-step cannot carry it into the floor while it descends
  /// slower than floor_margin / substep (1 cm/s at the shipped values; a skid landing from a
  /// rock descends at mm/s) (docs/physics.md). 0: contacts only when touching, as ODE's
  /// sphere-plane collider gives them. Optional in the file, with this default.
  double floor_margin = 0.001;
  /// Cell side of the photochromic floor field, metres.
  double floor_cell_size = 0.006;
  /// Faded cells are released (photochromic::PhotochromicField::set_release) once their
  /// coloured fraction is at most this in each population; 0 keeps every cell ever lit.
  double floor_white_fraction = 1e-6;
  /// ... at most every this many seconds.
  double floor_release_interval = 10.0;

  int substeps_per_control_step() const;
};

PhysicsModel load_physics_model(const core::ModelDocument& document);

}  // namespace habanero::world
