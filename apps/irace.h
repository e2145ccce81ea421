#pragma once
// Stock irace interoperation (Debian r-cran-irace 3.5): the Habanero parameter space as an
// irace parameters file, a scenario and a target runner, and the target-runner command.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "apps/mission_run.h"
#include "sim/model_set.h"

namespace habanero::app {

/// The Habanero grammar of docs/original.md §4 in irace's parameters-file syntax: 109 lines (105
/// tuned, 4 constant VEL). The original patched irace's `dependencyFile` for the upper bound of
/// N{i}x{j}; irace 3.5 writes it as a dependent domain (0, "NumStates-2").
std::string irace_parameters();

struct IraceSetupOptions {
  std::filesystem::path out;
  /// Arguments passed to every `habanero target-runner` call before `--` (mission options).
  std::vector<std::string> runner_arguments;
  std::string mission;
  long budget = 5000;
  std::uint64_t seed = 1;
  int parallel = 1;
  /// The habanero executable the target runner calls (absolute).
  std::filesystem::path executable;
};

/// Writes parameters.txt, scenario.txt, instances.txt and an executable target-runner into
/// `out` (created if missing); every file is written whole or not at all.
void write_irace_setup(const IraceSetupOptions& options);

/// `habanero target-runner [mission options] -- <config id> <instance id> <seed> <instance>
/// <switches...>`: runs the FSM given by the switches on the instance (a mission name or file,
/// or `-` for the --mission option) with the seed, and returns the cost to minimise.
/// With `perturb`, the run's model is drawn from that perturbation file for (perturb_seed, the
/// instance's seed), as design --perturb draws it (apps/model_draws.h).
double run_target(const ModelSources& sources, const RunSetup& setup,
                  const std::vector<std::string>& positional,
                  const std::filesystem::path& perturb = {}, std::uint64_t perturb_seed = 1);

}  // namespace habanero::app
