#pragma once
// The registry of objective functions, keyed by the mission file's <objective kind="...">.
// The four missions' kinds are built in (aggregation, decision-making, rendezvous-point, stop);
// a new kind registers its reader and its function once, before any mission file naming it is
// loaded (docs/architecture.md, "Adding a mission"):
//
//   automode::register_objective("coverage", {
//       automode::Sense::kMaximise,
//       [](const core::ModelNode& node, const MissionModel&, ObjectiveModel& model) {
//         model.parameters["cell"] = node.number("cell", 0.1, core::Range::positive());
//       },
//       [](const ObjectiveModel& model, const MissionEvents&) {
//         return std::make_unique<Coverage>(model.parameters.at("cell"));
//       }});
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "core/model.h"
#include "missions/mission.h"

namespace habanero::automode {

struct ObjectiveType {
  Sense sense = Sense::kMinimise;
  /// Reads the kind's own attributes and children of <objective> into `model` (its regions
  /// are read already), reporting problems through `node`; may be empty.
  std::function<void(const core::ModelNode& node, const MissionModel& mission,
                     ObjectiveModel& model)>
      read;
  /// The function for one run.
  std::function<std::unique_ptr<ObjectiveFunction>(const ObjectiveModel& model,
                                                   const MissionEvents& events)>
      make;
};

/// Adds a kind; throws core::UsageError if `kind` is taken or `type.make` is empty.
void register_objective(const std::string& kind, ObjectiveType type);
/// The kind's type, or null.
const ObjectiveType* find_objective(const std::string& kind);
/// Every registered kind, sorted.
std::vector<std::string> objective_kinds();

}  // namespace habanero::automode
