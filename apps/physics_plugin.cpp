#include "apps/physics_plugin.h"

#include <dlfcn.h>

#include <atomic>
#include <mutex>

#include "apps/plugin.h"
#include "core/error.h"

namespace habanero::app {

namespace {
std::atomic<const PhysicsPlugin*> g_linked{nullptr};
}  // namespace

void use_physics_plugin(const PhysicsPlugin& linked) { g_linked.store(&linked); }

// HABANERO_PHYSICS_PLUGIN: the path CMake built the plug-in at (apps/plugin.h).
const PhysicsPlugin& physics_plugin() {
  if (const auto* linked = g_linked.load()) return *linked;
  static std::once_flag once;
  static const PhysicsPlugin* plugin = nullptr;
  static std::string error;
  std::call_once(once, [] {
    // The plug-in binds to the program's own functions and objects where it has them
    // (apps/CMakeLists.txt); RTLD_LOCAL keeps its other symbols out of later look-ups.
    void* handle = open_plugin("libhabanero_physics.so", HABANERO_PHYSICS_PLUGIN,
                               RTLD_NOW | RTLD_LOCAL, error);
    if (!handle) return;
    const PhysicsPlugin* (*entry)() = nullptr;
    bind_plugin_function(handle, "habanero_physics_plugin", entry, error);
    if (!entry) return;
    const PhysicsPlugin* p = entry();
    if (p == nullptr || p->abi != kPhysicsPluginAbi) {
      error += "\n  the plug-in is of another version of habanero (interface " +
               std::to_string(p ? p->abi : 0) + ", this program's " +
               std::to_string(kPhysicsPluginAbi) + ")";
      return;
    }
    plugin = p;
  });
  if (plugin == nullptr) {
    throw core::UsageError(
        "cannot load the physics plug-in (the physics profile, pictures, videos, replays, "
        "reports):" +
        error);
  }
  return *plugin;
}

}  // namespace habanero::app
