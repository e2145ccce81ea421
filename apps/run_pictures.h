#pragma once
// A `simulate` run's pictures, in the physics plug-in (apps/physics_plugin.h says why).
#include <memory>
#include <string>
#include <vector>

#include "apps/physics_plugin.h"
#include "world/world.h"

namespace habanero::app {

/// The pictures `request` asks for of the run `sim` (apps/physics_plugin.h RunPictures).
std::unique_ptr<RunPictures> make_run_pictures(const PictureRequest& request,
                                               automode::SwarmSimulation& sim);

/// Encodes the coloured fraction of the floor at time t as a 16-bit grey PNG (65535 = fully
/// coloured; north up: row 0 is the largest y). The whole floor when it has at most 16 M
/// cells, else the box of the cells that received UV (plus 8 cells), so a 20 x 20 m floor does
/// not make a 64 M-pixel file. Throws UsageError when there is no floor field.
std::vector<unsigned char> floor_png(const world::World& world, double t,
                                     const std::string& comment = "");

}  // namespace habanero::app
