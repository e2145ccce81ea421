#pragma once
// The physics plug-in (libhabanero_physics.so, apps/physics_module.cpp): everything of the
// program that needs ODE or OpenCV — the physics profile's simulation, a run's pictures and
// videos, replays and the viewer's data, the study reports' figures. The program loads it the
// first time one of these is asked for, so that a run of the abstract profile starts without
// mapping ODE, OpenCV and the twenty-odd libraries they bring, 10 ms of every start of the
// program (docs/speed.md), and irace starts one program per evaluation. Nothing outside the
// plug-in names their types: this header shows the interface in the program's own types.
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "sim/simulation.h"

namespace habanero::automode {
struct PhysicsSetup;
}
namespace habanero::epuck {
struct SwarmSetup;
}
namespace habanero::world {
struct StartRegion;
}

namespace habanero::app {

struct ReplayOptions;
struct ViewerOptions;
struct ReportOptions;

/// The pictures of a `simulate` run (apps/simulate.h's options of the same names; empty: none).
struct PictureRequest {
  std::string video, snapshot, floor_out, camera_dump;
  int camera_robot = 0;
  int camera_every = 1;
  /// A progress line on stderr while the video is written; `steps`: the run's control steps.
  bool progress = true;
  long steps = 0;
  /// The legend's caption (the mission) and the provenance every picture carries.
  std::string caption, provenance;
};

/// A run's pictures. The snapshot's and the floor picture's files are opened at construction,
/// so a path that cannot be written fails before the run; finish() writes and renames them and
/// the video into place.
class RunPictures {
 public:
  virtual ~RunPictures() = default;
  /// After control step `step` (from 1): the video's frame, the camera image when due.
  virtual void step(const automode::SwarmSimulation& sim, const std::vector<int>& states,
                    long step) = 0;
  /// After the run; `states`: the controllers' last states.
  virtual void finish(const automode::SwarmSimulation& sim, const std::vector<int>& states) = 0;
};

/// The plug-in's entry points. The plug-in comes from the same build as the program (it is
/// found beside it); `abi` guards against one from another version all the same.
struct PhysicsPlugin {
  int abi = 0;
  std::unique_ptr<automode::SwarmSimulation> (*make_simulation)(
      const automode::PhysicsSetup& setup, const world::ArenaModel& arena,
      const world::StartRegion& start, const epuck::SwarmSetup& swarm) = nullptr;
  /// Throws core::UsageError on a request the run cannot satisfy (e.g. a floor picture of a
  /// run without a photochromic floor).
  std::unique_ptr<RunPictures> (*make_pictures)(const PictureRequest& request,
                                                automode::SwarmSimulation& sim) = nullptr;
  nlohmann::json (*run_replay)(const ReplayOptions& options) = nullptr;
  nlohmann::json (*viewer_json)(const std::string& recording,
                                const ViewerOptions& options) = nullptr;
  nlohmann::json (*run_report)(const ReportOptions& options) = nullptr;
};

/// Changes whenever PhysicsPlugin or a type it passes changes.
inline constexpr int kPhysicsPluginAbi = 1;

/// The plug-in, loaded on first use (beside the executable, else where CMake built it), or
/// the one a program that links the physics code in named with use_physics_plugin(). Throws
/// core::UsageError listing the paths tried when it cannot be loaded.
const PhysicsPlugin& physics_plugin();

/// For programs that link the physics code in (the library front end, the web server, the
/// tests): use `linked` (apps/physics_linked.h) instead of loading the plug-in. Call it before
/// the first physics_plugin().
void use_physics_plugin(const PhysicsPlugin& linked);

}  // namespace habanero::app
