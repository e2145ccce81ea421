// Whole-run costs of the physics-accurate swarm (pheromone issue) and of one mission run per
// profile (control-software issue). Plain timed executable; figures are per robot-step and per
// run, so they compare across machines.
//
//   bench_swarm              8 robots, 180 s, octagon, all laying thick trails, cameras and
//                            perception on: cost per robot-step split into physics, floor,
//                            camera render and perception
//   bench_swarm --missions   wall time of one 8-robot 180 s run per mission and profile, for
//                            Random-Walk and for the hand-designed FSMs of models/designs/
//   --runs N                 best of N runs (default 3): a shared machine slows some runs
//   --default-allocator      without core::keep_freed_memory() (which the habanero program
//                            calls): the C library's defaults, to show what it saves
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <string>

#include "bench/start.h"
#include "core/allocator.h"
#include "apps/mission_run.h"
#include "sim/model_set.h"
#include "automode/fsm_string.h"
#include "sim/physics_sim.h"

namespace {

using namespace habanero;

struct LayingRun {
  double wall = 0;     // s
  double control = 0;  // s, the controllers' own time
  epuck::Swarm::Timing timing;
  double trail_area = 0;  // m^2
};

LayingRun laying_run(const app::ModelSet& m) {
  automode::PhysicsSetup ps{&m.physics, &m.robot, &m.material, &m.uv, &m.camera, true};
  epuck::SwarmSetup setup;
  setup.robots = 8;
  setup.seed = 1;
  automode::PhysicsSimulation sim(ps, m.arena, m.scenario.start, setup);
  sim.swarm().set_timing(true);
  std::vector<automode::FsmController> controllers;
  for (int i = 0; i < 8; ++i) {
    controllers.emplace_back(automode::parse_fsm("--nstates 1 --s0 0 --rwm0 20 --phe0 2"),
                             core::RandomStream(1, "bench/" + std::to_string(i)));
  }
  automode::Rm41Input in;
  automode::Rm41Output out;
  const long steps = 1800;
  LayingRun r;
  const auto t0 = std::chrono::steady_clock::now();
  for (long k = 0; k < steps; ++k) {
    const auto c0 = std::chrono::steady_clock::now();
    for (int i = 0; i < 8; ++i) {
      sim.read(i, in);
      // Every robot's camera is rendered and perceived at every step (the benchmark of issue
      // 3), whether or not its controller looks at the blobs.
      (void)in.seen_blobs();
      out = {};
      controllers[static_cast<std::size_t>(i)].step(in, out);
      sim.write(i, out);
    }
    r.control += std::chrono::duration<double>(std::chrono::steady_clock::now() - c0).count();
    sim.step();
  }
  r.wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  r.timing = sim.swarm().timing();
  // Cameras are perceived when a controller reads its blobs, inside the control loop.
  r.control -= r.timing.camera + r.timing.perception;
  r.trail_area = sim.floor_coloured_area();
  return r;
}

void laying_swarm(int runs) {
  app::ModelSources src;
  src.mission = "octagon";
  const auto m = app::load_model_set(src);
  // The same run `runs` times (same seed, same work): the fastest is reported, as the others
  // were slowed by whatever else the machine did.
  LayingRun best;
  double slowest = 0;
  for (int k = 0; k < runs; ++k) {
    const LayingRun r = laying_run(m);
    if (k == 0 || r.wall < best.wall) best = r;
    slowest = std::max(slowest, r.wall);
  }
  const auto& t = best.timing;
  const double wall = best.wall;
  const double control = best.control;
  const double rs = 8.0 * 1800 * 1e-6;
  std::printf("8 robots, 180 s, octagon, all laying thick trails, cameras on (%d x %d polar "
              "pixels, %.1f mm floor cells); best of %d runs\n",
              m.camera.bearings, m.camera.radial_bins, m.physics.floor_cell_size * 1000, runs);
  std::printf("  wall %.3f s per run  (%.0fx real time; slowest run %.3f s)\n", wall,
              180.0 / wall, slowest);
  std::printf("  per robot-step: total %.1f us = physics+IR/ground %.1f + floor %.1f + camera "
              "render %.1f + perception %.1f + control %.1f (+ other %.1f)\n",
              wall / rs, t.physics / rs, t.floor / rs, t.camera / rs, t.perception / rs,
              control / rs, (wall - t.physics - t.floor - t.camera - t.perception - control) / rs);
  std::printf("  visible trail area at the end: %.3f m^2\n", best.trail_area);
  std::printf("  target: <= 25 us per robot-step (ARGoS3 with pheromone: 67 us)\n");
}

void missions(int runs) {
  std::printf("%-18s %-9s %-12s %10s %12s\n", "mission", "profile", "controller", "wall_s",
              "us/robot-step");
  for (const char* mission : {"aggregation", "decision-making", "rendezvous-point", "stop"}) {
    std::string hand;
    std::ifstream in(std::string(HABANERO_MODELS_DIR) + "/designs/" + mission + ".txt");
    for (std::string l; std::getline(in, l);) {
      if (!l.empty() && l[0] != '#') {
        hand = l;
        break;
      }
    }
    for (const char* profile : {"physics", "abstract"}) {
      app::ModelSources src;
      src.mission = mission;
      src.profile = profile;
      const auto m = app::load_model_set(src);
      for (int which = 0; which < 2; ++which) {
        app::ControllerChoice c;
        if (which == 0) {
          c.kind = app::ControllerChoice::Kind::kRandomWalk;
        } else {
          if (hand.empty()) continue;
          c.kind = app::ControllerChoice::Kind::kFsm;
          c.fsm = automode::parse_fsm(hand);
        }
        double best = 1e30;
        for (int rep = 0; rep < runs; ++rep) {
          app::RunSetup setup;
          setup.seed = 1 + static_cast<std::uint64_t>(rep);
          const auto t0 = std::chrono::steady_clock::now();
          auto run = app::prepare_run(m, setup, c.needs_camera());
          automode::run_mission(*run.sim, m.mission.objective, run.events,
                                app::controller_factory(c, m), setup.seed, run.steps);
          best = std::min(best, std::chrono::duration<double>(std::chrono::steady_clock::now() -
                                                              t0)
                                    .count());
        }
        std::printf("%-18s %-9s %-12s %10.3f %12.1f\n", mission, profile,
                    which == 0 ? "random-walk" : "hand FSM", best, best / (8 * 1800) * 1e6);
        std::fflush(stdout);
      }
    }
  }
  std::printf("targets: physics <= 0.35 s per run, abstract <= 0.1 s (ARGoS3: ~1.0 s)\n");
}

}  // namespace

int main(int argc, char** argv) {
  if (!habanero::benchmark::environment_ok("bench_swarm")) return 2;
  bool mission_runs = false;
  bool default_allocator = false;
  int runs = 3;
  for (int k = 1; k < argc; ++k) {
    if (std::strcmp(argv[k], "--missions") == 0) {
      mission_runs = true;
    } else if (std::strcmp(argv[k], "--default-allocator") == 0) {
      default_allocator = true;
    } else if (std::strcmp(argv[k], "--runs") == 0 && k + 1 < argc) {
      char* end = nullptr;
      const long n = std::strtol(argv[++k], &end, 10);
      if (end == argv[k] || *end != '\0' || n < 1 || n > 1000) {
        std::fprintf(stderr, "bench_swarm: --runs %s: need an integer from 1 to 1000\n", argv[k]);
        return 2;
      }
      runs = static_cast<int>(n);
    } else {
      std::fprintf(stderr, "bench_swarm: unknown argument '%s'\nusage: bench_swarm [--missions] "
                   "[--runs N (default 3; best of N)] [--default-allocator]\n", argv[k]);
      return 2;
    }
  }
  // As the habanero program does (core/allocator.h), unless --default-allocator asks for the C
  // library's defaults (to measure what the setting saves).
  if (!default_allocator && !core::keep_freed_memory()) {
    std::fprintf(stderr, "bench_swarm: the C library refused the allocator settings\n");
  }
  std::printf("allocator: %s\n", default_allocator ? "C library defaults (--default-allocator)"
                                                    : "freed memory kept (core/allocator.h)");
  if (mission_runs) {
    missions(runs);
  } else {
    laying_swarm(runs);
  }
  return 0;
}
