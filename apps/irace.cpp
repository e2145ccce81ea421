#include "apps/irace.h"
#include "apps/model_draws.h"

#include <sys/stat.h>

#include <sstream>

#include "automode/fsm_string.h"
#include "design/iterated_race.h"
#include "design/param_space.h"
#include "core/atomic_file.h"
#include "core/error.h"
#include "core/model.h"

namespace habanero::app {

std::string irace_parameters() {
  std::ostringstream p;
  p << "# Habanero (AutoMoDe) parameter space, docs/original.md §4, for stock irace 3.5.\n"
       "# Written by `habanero irace-setup`. N{i}x{j}'s upper bound depends on NumStates (an\n"
       "# irace 3.5 dependent domain), replacing the original's patched `dependencyFile`.\n"
       "# name              switch          type values                conditions\n";
  p << "NumStates           \"--nstates \"    i    (1, 4)\n";
  for (int i = 0; i < 4; ++i) {
    const std::string s = std::to_string(i);
    const std::string active = i == 0 ? "" : " | NumStates > " + s;
    p << "S" << s << "                  \"--s" << s << " \"        c    (0, 1, 2, 3, 4, 5, 6)"
      << active << "\n";
    p << "RWM" << s << "                \"--rwm" << s << " \"      i    (1, 100)             | S"
      << s << " == 0\n";
    p << "FOV" << s << "                \"--fov" << s << " \"      c    (0, 1)               | S"
      << s << " %in% c(2, 3, 5, 6)\n";
    p << "VEL" << s << "                \"--vel" << s << " \"      c    (1.0)                | S"
      << s << " %in% c(2, 3, 5, 6)\n";
    p << "CLR" << s << "                \"--clr" << s << " \"      c    (2, 3)               | S"
      << s << " %in% c(2, 3)\n";
    p << "PHE" << s << "                \"--phe" << s << " \"      c    (0, 1, 2)"
      << (i == 0 ? "" : "            | NumStates > " + s) << "\n";
    p << "NumConnections" << s << "     \"--n" << s << " \"        i    (1, 4)               | "
      << "NumStates > " << std::max(1, i) << "\n";
    for (int j = 0; j < 4; ++j) {
      const std::string t = s + "x" + std::to_string(j);
      p << "N" << t << "               \"--n" << t << " \"      i    (0, \"NumStates-2\")  | "
        << "NumConnections" << s << " > " << j << "\n";
      p << "C" << t << "               \"--c" << t << " \"      c    (0, 1, 2, 3, 4, 5, 6) | "
        << "NumConnections" << s << " > " << j << "\n";
      p << "P" << t << "               \"--p" << t << " \"      r    (0, 1)               | "
        << "NumConnections" << s << " > " << j << "\n";
      p << "F" << t << "               \"--f" << t << " \"      c    (0, 1)               | C"
        << t << " %in% c(5, 6)\n";
      p << "L" << t << "               \"--l" << t << " \"      c    (2, 3)               | C"
        << t << " == 5\n";
    }
  }
  return p.str();
}

namespace {

std::string shell_quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

void write_file(const std::filesystem::path& path, const std::string& text, bool executable) {
  core::AtomicFile f(path);
  f.stream() << text;
  f.commit();
  if (executable) ::chmod(path.c_str(), 0755);
}

}  // namespace

void write_irace_setup(const IraceSetupOptions& o) {
  if (o.budget < 1) throw core::UsageError("--budget: must be at least 1 run");
  // irace refuses a budget below its computeMinimumBudget, but only once it has started.
  const std::int64_t minimum = automode::minimum_budget(
      automode::IteratedRaceOptions{}, automode::habanero_param_space().variable_count());
  if (o.budget < minimum) {
    throw core::UsageError("--budget: " + std::to_string(o.budget) +
                           " runs is below irace's minimum for the Habanero space (" +
                           std::to_string(minimum) + ")");
  }
  std::error_code ec;
  std::filesystem::create_directories(o.out, ec);
  if (ec || !std::filesystem::is_directory(o.out)) {
    throw core::UsageError("--out: cannot create folder '" + o.out.string() + "'");
  }
  write_file(o.out / "parameters.txt", irace_parameters(), false);
  std::ostringstream scenario;
  scenario << "## irace 3.5 scenario written by `habanero irace-setup` (mission " << o.mission
           << ").\n## Run from this folder: irace --scenario scenario.txt\n"
           << "parameterFile = \"parameters.txt\"\n"
           << "targetRunner = \"./target-runner\"\n"
           << "trainInstancesDir = \"\"\n"
           << "trainInstancesFile = \"instances.txt\"\n"
           << "maxExperiments = " << o.budget << "\n"
           << "seed = " << o.seed << "\n"
           << "parallel = " << o.parallel << "\n"
           << "digits = 2\n";
  write_file(o.out / "scenario.txt", scenario.str(), false);
  // irace draws instances from this list and gives each a fresh seed: one line races the
  // mission over many seeds.
  write_file(o.out / "instances.txt", o.mission + "\n", false);
  std::ostringstream runner;
  runner << "#!/bin/sh\n# irace target runner written by `habanero irace-setup`: irace calls it "
            "with\n# <config id> <instance id> <seed> <instance> <switches...>; it prints the "
            "cost.\nexec " << shell_quote(o.executable.string()) << " target-runner";
  for (const auto& a : o.runner_arguments) runner << ' ' << shell_quote(a);
  runner << " -- \"$@\"\n";
  write_file(o.out / "target-runner", runner.str(), true);
}

double run_target(const ModelSources& base, const RunSetup& base_setup,
                  const std::vector<std::string>& positional, const std::filesystem::path& perturb,
                  std::uint64_t perturb_seed) {
  if (positional.size() < 4) {
    throw core::UsageError("target-runner: expected <config id> <instance id> <seed> <instance> "
                           "<switches...>, got " + std::to_string(positional.size()) +
                           " arguments");
  }
  const std::string& seed_text = positional[2];
  std::uint64_t seed = 0;
  const auto v = core::parse_number(seed_text);
  if (!v || *v < 0 || *v != static_cast<double>(static_cast<std::uint64_t>(*v)) ||
      seed_text.find_first_not_of("0123456789") != std::string::npos) {
    throw core::UsageError("target-runner: seed '" + seed_text + "' is not a non-negative integer");
  }
  seed = static_cast<std::uint64_t>(*v);
  ModelSources sources = base;
  if (positional[3] != "-") sources.mission = positional[3];
  ControllerChoice c;
  c.kind = ControllerChoice::Kind::kFsm;
  c.fsm = automode::parse_fsm(
      std::vector<std::string>(positional.begin() + 4, positional.end()));
  ModelDraws draws(sources, perturb, perturb_seed, base_setup.robots);
  const auto drawn = draws.for_instance(seed);
  const ModelSet& models = *drawn;
  RunSetup setup = base_setup;
  setup.seed = seed;
  auto run = prepare_run(models, setup, c.needs_camera());
  return automode::run_mission(*run.sim, models.mission.objective, run.events,
                               controller_factory(c, models), seed, run.steps)
      .cost;
}

}  // namespace habanero::app
