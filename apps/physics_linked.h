#pragma once
// The physics plug-in's entry points in a program that links the physics code in (the plug-in
// itself, the library front end, the web server, the tests): pass them to use_physics_plugin()
// so that nothing is loaded twice.
#include "apps/physics_plugin.h"

namespace habanero::app {

const PhysicsPlugin& linked_physics_plugin();

}  // namespace habanero::app
