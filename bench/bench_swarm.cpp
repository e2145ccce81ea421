// Whole-run costs of the physics-accurate swarm (pheromone issue) and of one mission run per
// profile (control-software issue). Plain timed executable; figures are per robot-step and per
// run, so they compare across machines.
//
//   bench_swarm              8 robots, 180 s, octagon, all laying thick trails, cameras and
//                            perception on: cost per robot-step split into physics, floor,
//                            camera render and perception
//   bench_swarm --missions   wall time of one 8-robot 180 s run per mission and profile, for
//                            Random-Walk and for the hand-designed FSMs of models/designs/
//   bench_swarm --floor-memory [SECONDS]
//                            the photochromic field's memory over a long run (default one
//                            hour) of 8 robots laying the thick trail on the open 20 x 20 m
//                            floor, with faded cells released (the model's setting) and without
//                            (white_fraction 0), and the bound the released field stays within
//   --runs N                 best of N runs (default 3): a shared machine slows some runs
//   --default-allocator      without core::keep_freed_memory() (which the habanero program
//                            calls): the C library's defaults, to show what it saves
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <string>

#include "apps/mission_run.h"
#include "apps/physics_linked.h"
#include "automode/fsm_string.h"
#include "bench/start.h"
#include "core/allocator.h"
#include "sim/model_set.h"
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
  std::printf(
      "8 robots, 180 s, octagon, all laying thick trails, cameras on (%d x %d polar "
      "pixels, %.1f mm floor cells); best of %d runs\n",
      m.camera.bearings, m.camera.radial_bins, m.physics.floor_cell_size * 1000, runs);
  std::printf("  wall %.3f s per run  (%.0fx real time; slowest run %.3f s)\n", wall, 180.0 / wall,
              slowest);
  std::printf(
      "  per robot-step: total %.1f us = physics+IR/ground %.1f + floor %.1f + camera "
      "render %.1f + perception %.1f + control %.1f (+ other %.1f)\n",
      wall / rs, t.physics / rs, t.floor / rs, t.camera / rs, t.perception / rs, control / rs,
      (wall - t.physics - t.floor - t.camera - t.perception - control) / rs);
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
          best = std::min(
              best, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
        }
        std::printf("%-18s %-9s %-12s %10.3f %12.1f\n", mission, profile,
                    which == 0 ? "random-walk" : "hand FSM", best, best / (8 * 1800) * 1e6);
        std::fflush(stdout);
      }
    }
  }
  std::printf("targets: physics <= 0.35 s per run, abstract <= 0.1 s (ARGoS3: ~1.0 s)\n");
}

struct MemorySample {
  double t;
  std::size_t cells;
  std::size_t bytes;
};

struct MemoryRun {
  std::vector<MemorySample> samples;  // every 300 s
  std::size_t peak_cells = 0, peak_bytes = 0;
  std::size_t first_step_new = 0;    // cells the first control step stored (whole footprints)
  std::size_t max_new_per_step = 0;  // cells a later control step stored, at most
  double release_age = 0;            // s
  double wall = 0;                   // s
};

MemoryRun floor_memory_run(const app::ModelSet& m, double seconds) {
  automode::PhysicsSetup ps{&m.physics, &m.robot, &m.material, &m.uv, nullptr, false};
  epuck::SwarmSetup setup;
  setup.robots = 8;
  setup.seed = 1;
  world::StartRegion start = m.scenario.start;
  start.half_x = start.half_y = 2.5;  // spread out: the trails rarely cross
  automode::PhysicsSimulation sim(ps, m.arena, start, setup);
  // A random walk that stays near the start on the wall-less floor (the AutoMoDe modules drive
  // straight where nothing is in the way, off the floor): runs of U(2, 10) s at 0.1 m/s and
  // turns in place of U(0.5, 2.5) s either way, the thick trail on all the time.
  struct Walker {
    core::RandomStream random;
    long until = 0;  // control step at which the current run or turn ends
    bool turning = true;
    double left = 0, right = 0;
  };
  std::vector<Walker> walkers;
  for (int i = 0; i < 8; ++i)
    walkers.push_back({core::RandomStream(1, "bench/memory/" + std::to_string(i))});
  const double dt = m.physics.control_step;
  const auto& field = *sim.swarm().world().floor_field();
  MemoryRun r;
  r.release_age = field.release_age();
  automode::Rm41Input in;
  automode::Rm41Output out;
  const long steps = std::lround(seconds / m.physics.control_step);
  const long every = std::lround(300.0 / m.physics.control_step);
  const auto t0 = std::chrono::steady_clock::now();
  for (long k = 1; k <= steps; ++k) {
    for (int i = 0; i < 8; ++i) {
      Walker& w = walkers[static_cast<std::size_t>(i)];
      if (k >= w.until) {
        w.turning = !w.turning;
        const double length = w.turning ? w.random.uniform(0.5, 2.5) : w.random.uniform(2.0, 10.0);
        w.until = k + std::max(1L, std::lround(length / dt));
        const double turn = w.random.bernoulli(0.5) ? 0.05 : -0.05;
        w.left = w.turning ? -turn : 0.1;
        w.right = w.turning ? turn : 0.1;
      }
      sim.read(i, in);
      out = {};
      out.left = w.left;
      out.right = w.right;
      out.uv_leds = 9;
      sim.write(i, out);
    }
    const std::size_t cells = field.touched_cells(), released = field.released_cells();
    sim.step();
    const std::size_t stored = field.touched_cells() + (field.released_cells() - released) - cells;
    if (k == 1) {
      r.first_step_new = stored;
    } else {
      r.max_new_per_step = std::max(r.max_new_per_step, stored);
    }
    r.peak_cells = std::max(r.peak_cells, field.touched_cells());
    r.peak_bytes = std::max(r.peak_bytes, field.storage_bytes());
    if (k % every == 0 || k == steps) {
      r.samples.push_back({static_cast<double>(k) * m.physics.control_step, field.touched_cells(),
                           field.storage_bytes()});
    }
  }
  r.wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

void floor_memory(double seconds) {
  app::ModelSources src;
  src.mission = "open";
  auto m = app::load_model_set(src);
  const auto released = floor_memory_run(m, seconds);
  const double white = m.physics.floor_white_fraction;
  const double interval = m.physics.floor_release_interval;
  m.physics.floor_white_fraction = 0.0;
  const auto kept = floor_memory_run(m, seconds);
  auto mb = [](std::size_t bytes) { return static_cast<double>(bytes) / (1024.0 * 1024.0); };
  auto d = [](std::size_t n) { return static_cast<double>(n); };
  std::printf(
      "8 robots in a random walk laying the thick trail on the open 20 x 20 m floor (%.1f "
      "mm cells), %.0f s, seed 1; floor field storage\n",
      m.physics.floor_cell_size * 1000, seconds);
  std::printf(
      "  released: white_fraction %g, every %g s (a cell is released %.0f s after its "
      "last UV)\n",
      white, interval, released.release_age);
  std::printf("%8s %14s %12s %14s %12s\n", "t_s", "cells(rel.)", "MB(rel.)", "cells(kept)",
              "MB(kept)");
  for (std::size_t k = 0; k < released.samples.size() && k < kept.samples.size(); ++k) {
    const auto& a = released.samples[k];
    const auto& b = kept.samples[k];
    std::printf("%8.0f %14zu %12.2f %14zu %12.2f\n", a.t, a.cells, mb(a.bytes), b.cells,
                mb(b.bytes));
  }
  // A stored cell was lit within the last release age + interval (else the last pass, at most
  // `interval` ago, released it): at most the cells the first step stored (the whole
  // footprints) and, for every other step of the window, the most any later step stored.
  const double window = released.release_age + interval;
  const std::size_t per_step = released.max_new_per_step;
  const std::size_t bound =
      released.first_step_new +
      static_cast<std::size_t>(std::ceil(window / m.physics.control_step) + 1) * per_step;
  std::printf(
      "  bound on stored cells: first step's %zu + (release age + interval) / control "
      "step x the most cells a later step stored (%zu) = %zu cells, %.1f MB at the peak's "
      "bytes per cell\n",
      released.first_step_new, per_step, bound,
      mb(bound * released.peak_bytes / std::max<std::size_t>(1, released.peak_cells)));
  std::printf(
      "  released: peak %zu cells (%.2f of the bound), %.2f MB (%.0f bytes per stored "
      "cell); %s\n",
      released.peak_cells, d(released.peak_cells) / d(bound), mb(released.peak_bytes),
      d(released.peak_bytes) / d(std::max<std::size_t>(1, released.peak_cells)),
      released.peak_cells <= bound ? "within the bound" : "ABOVE THE BOUND");
  std::printf("  kept: %zu cells, %.2f MB at the end (%.1f x the released field's peak)\n",
              kept.samples.back().cells, mb(kept.samples.back().bytes),
              d(kept.samples.back().bytes) / d(std::max<std::size_t>(1, released.peak_bytes)));
  std::printf("  wall: %.1f s released, %.1f s kept (%.2f us per robot-step released, %.2f kept)\n",
              released.wall, kept.wall,
              released.wall / (8.0 * seconds / m.physics.control_step) * 1e6,
              kept.wall / (8.0 * seconds / m.physics.control_step) * 1e6);
}

}  // namespace

int main(int argc, char** argv) {
  if (!habanero::benchmark::environment_ok("bench_swarm")) return 2;
  // The physics code is linked in: runs use it rather than loading the plug-in.
  habanero::app::use_physics_plugin(habanero::app::linked_physics_plugin());
  bool mission_runs = false;
  double memory_seconds = 0;  // > 0: --floor-memory
  bool default_allocator = false;
  int runs = 3;
  for (int k = 1; k < argc; ++k) {
    if (std::strcmp(argv[k], "--missions") == 0) {
      mission_runs = true;
    } else if (std::strcmp(argv[k], "--floor-memory") == 0) {
      memory_seconds = 3600;
      if (k + 1 < argc && argv[k + 1][0] != '-') {
        char* end = nullptr;
        memory_seconds = std::strtod(argv[++k], &end);
        if (end == argv[k] || *end != '\0' || !(memory_seconds >= 300 && memory_seconds <= 86400)) {
          std::fprintf(stderr, "bench_swarm: --floor-memory %s: need seconds from 300 to 86400\n",
                       argv[k]);
          return 2;
        }
      }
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
      std::fprintf(
          stderr,
          "bench_swarm: unknown argument '%s'\nusage: bench_swarm [--missions] "
          "[--floor-memory [SECONDS]] [--runs N (default 3; best of N)] [--default-allocator]\n",
          argv[k]);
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
  if (memory_seconds > 0) {
    floor_memory(memory_seconds);
  } else if (mission_runs) {
    missions(runs);
  } else {
    laying_swarm(runs);
  }
  return 0;
}
