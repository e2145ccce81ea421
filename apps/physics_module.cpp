// The physics plug-in's entry point (apps/physics_plugin.h): the table of its functions.
#include "apps/physics_linked.h"

extern "C" const habanero::app::PhysicsPlugin* habanero_physics_plugin() {
  return &habanero::app::linked_physics_plugin();
}
