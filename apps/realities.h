#pragma once
// `habanero realities`: pseudo-realities drawn from a perturbation file (study/perturbation.h).
// Each is a complete copy of a models folder with the perturbed parameters written in, so
// every command runs in it with `--models DIR/reality-NNN` (docs/perturbations.md).
#include <atomic>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "study/perturbation.h"

namespace habanero::app {

struct RealitiesOptions {
  std::filesystem::path perturb;
  int count = 10;
  std::uint64_t seed = 1;
  std::filesystem::path out;
  /// The models the realities perturb (default: the shipped ones).
  std::filesystem::path models_dir = HABANERO_MODELS_DIR;
  /// Robots that get their own model (robots/epuck-NNN.xml) when the file has scope="robot"
  /// entries; 0: the most any mission of the folder starts with.
  int robots = 0;
  /// Replace an existing output folder (only one `realities` wrote: it holds realities.json).
  bool force = false;
  const std::atomic<bool>* stop = nullptr;
};

struct RealitiesResult {
  std::vector<std::filesystem::path> folders;
  std::size_t draws = 0;
};

/// Every parameter a perturbation file names, resolved in the model files of `models_dir`:
/// problems ("file:line: <perturb path=...>: ...") for entries that name no parameter there.
std::vector<std::string> perturbation_problems(const study::PerturbationFile& file,
                                               const std::filesystem::path& models_dir);

/// Writes `count` pseudo-realities into `out` (staged in a sibling folder and renamed when all
/// are written and valid): out/reality-NNN/ (a models folder, with reality.json: its draws and
/// model hashes; with scope="robot" entries, robots/epuck-NNN.xml: each robot's own model, the
/// folder's epuck.xml with the robot's draws), out/draws.csv (every draw: reality, entry, robot, file, nominal, value) and
/// out/realities.json. Throws core::UsageError naming the entry, the reality and the value
/// when a draw makes an invalid model, before anything is written under `out`.
RealitiesResult write_realities(const RealitiesOptions& options);

}  // namespace habanero::app
