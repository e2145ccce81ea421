#pragma once
// The resolved model of a run: physics, robot, mission and arena documents after `--set`
// overrides, and the parameter structs compiled from them.
#include <filesystem>
#include <string>
#include <vector>

#include "core/model.h"
#include "missions/mission.h"
#include "optics/camera_model.h"
#include "optics/uv_module.h"
#include "photochromic/material.h"
#include "robots/epuck/epuck_model.h"
#include "sim/abstract_sim.h"
#include "world/arena.h"
#include "world/physics_model.h"
#include "world/scenario.h"

namespace habanero::app {

struct ModelSources {
  /// Folder of the shipped model files.
  std::filesystem::path models_dir = HABANERO_MODELS_DIR;
  /// A mission name (models/missions/NAME.xml) or a path to a mission file.
  std::string mission = "open";
  /// Empty: models/epuck.xml, models/physics.xml.
  std::filesystem::path robot_file;
  std::filesystem::path physics_file;
  /// Empty: models/floor/phormica.xml.
  std::filesystem::path material_file;
  /// Fidelity profile: `physics`, `abstract` (models/profiles/NAME.xml) or a profile file.
  std::string profile = "physics";
  /// PATH=VALUE overrides; PATH starts with a document's root element name.
  std::vector<std::string> overrides;
  /// Each robot's own overrides of the robot model (robot i the i-th list): the run then has
  /// per-robot models (ModelSet::robot_models), the robot model with the robot's overrides.
  std::vector<std::vector<std::string>> robot_overrides;
};

/// `p` absolute and normal ("" stays ""): recorded paths (design.json, recordings) find the same
/// files from any folder.
std::string absolute_path(const std::string& p);
/// A mission or profile given as a file (a path with '/' or ending in .xml; a profile other than
/// the names physics and abstract) as an absolute path; a name as it is.
std::string normalised_mission(const std::string& mission);
std::string normalised_profile(const std::string& profile);
/// `sources` with every folder and file absolute (mission and profile as above).
ModelSources with_absolute_paths(ModelSources sources);

/// One model document a run uses: its kind (root element), its file and the hash of its
/// resolved content (FNV-1a 64 of the canonical form after --set, hex).
struct ModelFile {
  std::string model;
  std::string file;
  std::string hash;
  friend bool operator==(const ModelFile&, const ModelFile&) = default;
};

/// The two fidelity profiles (docs/architecture.md): ODE e-pucks with a photochromic floor and a
/// rendered camera, or the original ARGoS abstraction.
enum class ProfileKind { kPhysics, kAbstract };
/// "physics" or "abstract", as profile files, CSVs and JSON name them.
const char* profile_name(ProfileKind kind);

struct ModelSet {
  // physics, epuck, material, uv_module, camera, profile, mission, arena
  std::vector<core::ModelDocument> documents;
  /// The documents the profile uses, in the order above: every one for the physics profile;
  /// for the abstract profile physics (its control step sets the number of steps), epuck,
  /// profile, mission and arena, not the floor material, the UV module or the camera.
  std::vector<ModelFile> files;
  world::PhysicsModel physics;
  epuck::EpuckModel robot;
  /// Each robot's own model when the models folder has robots/epuck-000.xml, -001, ... (a
  /// pseudo-reality with robot-to-robot differences, docs/perturbations.md): robot i runs
  /// with the i-th; empty otherwise (every robot is `robot`), and with --robot.
  std::vector<epuck::EpuckModel> robot_models;
  photochromic::PhotochromicMaterial material;
  optics::UvModuleModel uv;
  optics::CameraModel camera;
  /// The profile's kind (<profile kind="physics|abstract">) and, for the abstract one, its
  /// parameters.
  ProfileKind profile_kind = ProfileKind::kPhysics;
  automode::AbstractProfile abstract;
  /// The profile's module semantics (<modules> of the profile file; both kinds).
  automode::ModuleOptions modules;
  world::ScenarioModel scenario;  // == mission.scenario
  automode::MissionModel mission;
  world::ArenaModel arena;
  /// FNV-1a 64 of the canonical forms of the documents in `files`, hex: the provenance of a
  /// result. A model the profile ignores (e.g. --material in the abstract profile) is not in it.
  std::string hash;
  /// Possible but unusual values found while loading ("file:line: ... usually in [a, b]").
  std::vector<std::string> warnings;
};

/// "robots/epuck-007.xml": robot k's own model file in a models folder.
std::string robot_model_file(int k);

/// Resolves a mission name or path to a file; throws UsageError naming the known missions.
std::filesystem::path resolve_mission(const std::filesystem::path& models_dir,
                                      const std::string& mission);

/// Checks a fidelity profile document (models/profiles/*.xml) of either kind, with the abstract
/// profile's physical ranges; throws ModelError.
void check_profile(const core::ModelDocument& doc);

/// Loads, overrides and compiles every document; throws ModelError / UsageError.
ModelSet load_model_set(const ModelSources& sources);

}  // namespace habanero::app
