#include "apps/validate.h"

#include <sstream>

#include "apps/realities.h"
#include "core/error.h"
#include "core/model.h"
#include "sim/model_set.h"
#include "study/perturbation.h"

namespace habanero::app {

std::vector<std::string> validate_model_file(const std::filesystem::path& file) {
  std::vector<std::string> problems;
  auto collect = [&](const core::ModelError& e) {
    std::istringstream lines(e.what());
    for (std::string l; std::getline(lines, l);) problems.push_back(l);
  };
  try {
    const auto doc = core::ModelDocument::load_file(file);
    const std::string root = doc.root_name();
    if (root == "physics") {
      world::load_physics_model(doc);
    } else if (root == "epuck") {
      epuck::load_epuck_model(doc);
    } else if (root == "material") {
      photochromic::load_photochromic_material(doc);
    } else if (root == "uv_module") {
      optics::load_uv_module_model(doc);
    } else if (root == "camera") {
      optics::load_camera_model(doc);
    } else if (root == "profile") {
      check_profile(doc);
    } else if (root == "arena") {
      world::load_arena_model(doc);
    } else if (root == "mission") {
      world::ScenarioModel s;
      try {
        s = automode::load_mission_model(doc).scenario;
      } catch (const core::ModelError& e) {
        collect(e);
      }
      if (!s.arena_file.empty()) {
        if (std::filesystem::exists(s.arena_file)) {
          // Read as an arena, whatever it holds: a mission naming itself (or another
          // mission) as its arena would otherwise be checked again and again.
          try {
            const auto arena = world::load_arena_model(core::ModelDocument::load_file(s.arena_file));
            // The start region must fit the floor; for the robot, the shipped e-puck's radius
            // (a run checks it again with the robot it is given).
            double radius = 0.035;
            try {
              radius = epuck::load_epuck_model(core::ModelDocument::load_file(
                                                   std::filesystem::path(HABANERO_MODELS_DIR) /
                                                   "epuck.xml"))
                           .body_radius;
            } catch (const std::exception&) {
            }
            const std::string p = world::start_region_problem(arena, s.start, radius);
            if (!p.empty()) {
              problems.push_back(file.string() + ":" + std::to_string(s.start.line) +
                                 ": <start>: " + p);
            }
          } catch (const core::ModelError& e) {
            collect(e);
          }
        } else {
          problems.push_back(file.string() + ": <arena> file '" + s.arena_file.string() +
                             "' does not exist");
        }
      }
    } else if (root == "perturbations") {
      // Its entries must name parameters of the shipped models (a study may perturb another
      // models folder: `realities --models` checks against that one).
      const auto found = perturbation_problems(study::load_perturbations(doc), HABANERO_MODELS_DIR);
      problems.insert(problems.end(), found.begin(), found.end());
    } else {
      problems.push_back(file.string() + ":" + std::to_string(doc.root()->GetLineNum()) +
                         ": unknown kind of model <" + root +
                         "> (expected physics, epuck, material, uv_module, camera, profile, arena, "
                         "mission or perturbations)");
    }
  } catch (const core::ModelError& e) {
    collect(e);
  } catch (const core::UsageError& e) {
    problems.push_back(e.what());
  }
  return problems;
}

}  // namespace habanero::app
