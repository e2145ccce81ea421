// Embedding Habanero: one mission run with an AutoMoDe FSM, then a swarm driven step by step by
// the program's own control code (docs/library.md).
#include <habanero/habanero.h>

#include <cmath>
#include <iostream>

int main() {
  try {
    habanero::Definition d;
    d.mission = "aggregation";
    d.profile = "abstract";
    d.seed = 3;
    const auto r = habanero::run_mission(d, "--nstates 1 --s0 0 --rwm0 50 --phe0 0");
    std::cout << "models " << habanero::default_models_dir() << "\n";
    std::cout << "aggregation score " << r.score << " after " << r.steps << " steps\n";

    // Own control code: every robot turns away from what its proximity sensors see.
    habanero::Definition open;
    open.robots = 4;
    habanero::Simulation sim(open);
    for (long k = 0; k < 100; ++k) {
      for (int i = 0; i < sim.robots(); ++i) {
        const auto s = sim.sensors(i);
        double left = 0.1, right = 0.1;
        for (int j = 0; j < 8; ++j) {
          const double push = s.proximity[j] * std::sin(s.proximity_angle[j]) * 0.1;
          left += push;
          right -= push;
        }
        sim.set_wheels(i, left, right);
      }
      sim.step();
    }
    const auto p = sim.pose(0);
    std::cout << "robot 0 at t = " << sim.time() << " s: x " << p.x << " m, y " << p.y
              << " m, yaw " << p.yaw << " rad\n";
    return 0;
  } catch (const habanero::Error& e) {
    std::cerr << "embed: " << e.what() << "\n";
    return 1;
  }
}
