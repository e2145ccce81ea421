// The overhead of a reality-gap study (habanero gap): drawing the realities, writing their
// model folders, loading each model set, writing the CSVs and computing the statistics, as a
// fraction of the simulation time of the study's runs (evaluate's per-run wall time: preparing
// and simulating a run). Issue target: below 2 %. Plain timed executable, not a test.
//
//   bench_gap [--profile abstract|physics] [--realities N] [--seeds N] [--duration S]
//
// Defaults: the abstract profile (the cheapest runs, so the largest relative overhead), the
// AGGREGATION hand FSM and Random-Walk, 10 realities of models/perturbations/mild.xml, 10 seeds.
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>

#include "apps/physics_linked.h"
#include "apps/gap.h"
#include "apps/model_draws.h"
#include "core/allocator.h"

namespace fs = std::filesystem;

int main(int argc, char** argv) {
  // The physics code is linked in: runs use it rather than loading the plug-in.
  habanero::app::use_physics_plugin(habanero::app::linked_physics_plugin());
  habanero::core::keep_freed_memory();
  std::string profile = "abstract";
  int realities = 10, seeds = 10;
  double duration = 0;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--profile")) profile = argv[i + 1];
    else if (!std::strcmp(argv[i], "--realities")) realities = std::atoi(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--seeds")) seeds = std::atoi(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--duration")) duration = std::atof(argv[i + 1]);
    else {
      std::fprintf(stderr, "usage: bench_gap [--profile P] [--realities N] [--seeds N] [--duration S]\n");
      return 2;
    }
  }
  const fs::path dir = fs::temp_directory_path() / ("bench-gap-" + std::to_string(getpid()));
  fs::create_directories(dir);
  const fs::path controllers = dir / "controllers.txt";
  {
    std::ifstream design(std::string(HABANERO_MODELS_DIR) + "/designs/aggregation.txt");
    std::ofstream out(controllers);
    out << design.rdbuf() << "walk: random-walk\n";
  }
  habanero::app::GapOptions o;
  o.sources.mission = "aggregation";
  o.sources.profile = profile;
  o.controllers_file = controllers.string();
  o.first_seed = 1;
  o.last_seed = static_cast<std::uint64_t>(seeds);
  o.perturb = std::string(HABANERO_MODELS_DIR) + "/perturbations/mild.xml";
  o.count = realities;
  o.out = dir / "study";
  o.progress = false;
  if (duration > 0) o.run.duration = duration;

  const auto t0 = std::chrono::steady_clock::now();
  const auto result = habanero::app::run_gap(o);
  const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  double simulation = 0;
  for (const auto& r : result.rows) simulation += r.wall_seconds;
  const double overhead = total - simulation;
  // The drawing and writing of the realities alone, again, into a new folder.
  habanero::app::RealitiesOptions ro;
  ro.perturb = o.perturb;
  ro.count = realities;
  ro.out = dir / "realities-only";
  const auto t1 = std::chrono::steady_clock::now();
  habanero::app::write_realities(ro);
  const double drawing = std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
  std::printf("bench_gap: profile %s, %d realities + the design model, %zu runs (%d seeds, "
              "2 controllers, %d models), 1 thread\n",
              profile.c_str(), realities, result.rows.size(), seeds, result.models);
  std::printf("  simulation (sum of the runs' own time)  %9.3f s   %7.2f ms per run\n", simulation,
              1e3 * simulation / static_cast<double>(result.rows.size()));
  std::printf("  whole study                              %9.3f s\n", total);
  std::printf("  overhead (study - simulation)            %9.3f s   %7.3f %% of the simulation "
              "(target < 2 %%)\n",
              overhead, 100 * overhead / simulation);
  std::printf("  of which drawing and writing realities   %9.3f s   %7.3f ms per reality\n",
              drawing, 1e3 * drawing / realities);
  // Noise injection (design/evaluate --perturb): the cost of drawing one instance's model
  // (draws, overrides, loading the model set; every instance new, so nothing is cached).
  {
    habanero::app::ModelSources sources = o.sources;
    habanero::app::ModelDraws draws(sources, o.perturb, 1, std::nullopt);
    constexpr int kInstances = 200;
    const auto t2 = std::chrono::steady_clock::now();
    for (int i = 1; i <= kInstances; ++i) draws.for_instance(1000000 + static_cast<std::uint64_t>(i));
    const double per =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t2).count() / kInstances;
    const double run = simulation / static_cast<double>(result.rows.size());
    // For comparison, loading the unperturbed model set (what every command does once).
    const auto t3 = std::chrono::steady_clock::now();
    for (int i = 0; i < kInstances; ++i) habanero::app::load_model_set(sources);
    const double load =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t3).count() / kInstances;
    std::printf("  drawing one instance's model (--perturb)  %7.3f ms   %7.3f %% of a run "
                "(target < 1 %%; a race reuses it for every candidate on the instance)\n",
                1e3 * per, 100 * per / run);
    std::printf("    of which loading a model set            %7.3f ms\n", 1e3 * load);
  }
  fs::remove_all(dir);
  return 0;
}
