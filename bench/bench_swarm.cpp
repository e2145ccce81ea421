// Whole-run costs of the physics-accurate swarm (pheromone issue) and of one mission run per
// profile (control-software issue). Plain timed executable; figures are per robot-step and per
// run, so they compare across machines.
//
//   bench_swarm              8 robots, 180 s, octagon, all laying thick trails, cameras and
//                            perception on: cost per robot-step split into physics, floor,
//                            camera render and perception
//   bench_swarm --missions   wall time of one 8-robot 180 s run per mission and profile, for
//                            Random-Walk and for the hand-designed FSMs of models/designs/
#include <chrono>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <string>

#include "apps/mission_run.h"
#include "apps/model_set.h"
#include "automode/fsm_string.h"
#include "automode/physics_sim.h"

namespace {

using namespace habanero;

void laying_swarm() {
  app::ModelSources src;
  src.mission = "octagon";
  const auto m = app::load_model_set(src);
  automode::PhysicsSetup ps{&m.physics, &m.robot, &m.material, &m.uv, &m.camera, true};
  epuck::SwarmSetup setup;
  setup.robots = 8;
  setup.seed = 1;
  automode::PhysicsSimulation sim(ps, m.arena, m.scenario.start, setup);
  sim.swarm().set_timing(true);
  automode::FsmController prototype(automode::parse_fsm("--nstates 1 --s0 0 --rwm0 20 --phe0 2"),
                                    core::RandomStream(1, "bench"));
  std::vector<automode::FsmController> controllers;
  for (int i = 0; i < 8; ++i) {
    controllers.emplace_back(automode::parse_fsm("--nstates 1 --s0 0 --rwm0 20 --phe0 2"),
                             core::RandomStream(1, "bench/" + std::to_string(i)));
  }
  automode::Rm41Input in;
  automode::Rm41Output out;
  const long steps = 1800;
  double control = 0;
  const auto t0 = std::chrono::steady_clock::now();
  for (long k = 0; k < steps; ++k) {
    const auto c0 = std::chrono::steady_clock::now();
    for (int i = 0; i < 8; ++i) {
      sim.read(i, in);
      out = {};
      controllers[static_cast<std::size_t>(i)].step(in, out);
      sim.write(i, out);
    }
    control += std::chrono::duration<double>(std::chrono::steady_clock::now() - c0).count();
    sim.step();
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const auto& t = sim.swarm().timing();
  // Cameras are perceived when a controller reads its blobs, inside the control loop.
  control -= t.camera + t.perception;
  const double rs = 8.0 * steps * 1e-6;
  std::printf("8 robots, 180 s, octagon, all laying thick trails, cameras on (%d x %d polar "
              "pixels, %.1f mm floor cells)\n",
              m.camera.bearings, m.camera.radial_bins, m.physics.floor_cell_size * 1000);
  std::printf("  wall %.3f s per run  (%.0fx real time)\n", wall, 180.0 / wall);
  std::printf("  per robot-step: total %.1f us = physics+IR/ground %.1f + floor %.1f + camera "
              "render %.1f + perception %.1f + control %.1f (+ other %.1f)\n",
              wall / rs, t.physics / rs, t.floor / rs, t.camera / rs, t.perception / rs,
              control / rs, (wall - t.physics - t.floor - t.camera - t.perception - control) / rs);
  std::printf("  visible trail area at the end: %.3f m^2\n", sim.floor_coloured_area());
  std::printf("  target: <= 25 us per robot-step (ARGoS3 with pheromone: 67 us)\n");
}

void missions() {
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
        for (int rep = 0; rep < 3; ++rep) {
          app::RunSetup setup;
          setup.seed = 1 + static_cast<std::uint64_t>(rep);
          const auto t0 = std::chrono::steady_clock::now();
          auto run = app::prepare_run(m, setup, c.needs_camera());
          automode::run_mission(*run.sim, m.mission.objective, run.events,
                                app::controller_factory(c), setup.seed, run.steps);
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
  if (argc > 1 && std::strcmp(argv[1], "--missions") == 0) {
    missions();
  } else {
    laying_swarm();
  }
  return 0;
}
