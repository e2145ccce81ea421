// Physics cost and accuracy of the e-puck swarm (issue: foundation benchmark).
//
//   bench_physics            the two reference cases at the shipped settings:
//                            8 robots, 180 s, octagon, random walk; and 8 robots in one pile
//   bench_physics --frontier sub-step and solver vs motion accuracy vs cost
//   bench_physics --free | --pile   one case, once (for profilers)
//
// Figures are per-unit costs (microseconds per robot per control step, per physics sub-step)
// and ratios (real-time factor), so they compare across machines.
#include <Eigen/Dense>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <numbers>
#include <string>
#include <vector>

#include "apps/physics_linked.h"
#include "bench/start.h"
#include "core/allocator.h"
#include "sim/model_set.h"
#include "core/model.h"
#include "core/random.h"
#include "robots/epuck/swarm.h"

namespace {

using namespace habanero;

struct Cost {
  double wall_s, rtf, us_per_robot_step, us_per_substep, us_per_robot_substep;
  double mean_contacts;
};

app::ModelSet models(const std::vector<std::string>& overrides, const std::string& mission) {
  app::ModelSources src;
  src.mission = mission;
  src.overrides = overrides;
  return app::load_model_set(src);
}

// Random walk (docs/original.md §9): straight on; when something is ahead, turn in place for a
// random number of steps.
struct RandomWalk {
  std::vector<int> turn_left;
  std::vector<int> dir;
  std::vector<core::RandomStream> random;
  RandomWalk(int n, std::uint64_t seed) : turn_left(n, 0), dir(n, 1) {
    for (int i = 0; i < n; ++i) random.emplace_back(seed, "bench/rw/" + std::to_string(i));
  }
  void operator()(epuck::Epuck& r, double) {
    const int i = r.index();
    if (turn_left[i] > 0) {
      --turn_left[i];
      r.set_wheels(0.12 * dir[i], -0.12 * dir[i]);
      return;
    }
    const auto& p = r.proximity();
    if (p[0] + p[1] + p[6] + p[7] > 0.1) {
      turn_left[i] = 1 + static_cast<int>(random[i].below(20));
      dir[i] = (p[0] + p[1] > p[6] + p[7]) ? 1 : -1;  // obstacle on the left: turn right
      r.set_wheels(0.12 * dir[i], -0.12 * dir[i]);
      return;
    }
    r.set_wheels(0.12, 0.12);
  }
};

template <class Control>
Cost time_run(epuck::Swarm& swarm, Control control, double duration) {
  const long steps = std::lround(duration / swarm.world().physics().control_step);
  const int n = static_cast<int>(swarm.robots().size());
  const int sub = swarm.world().physics().substeps_per_control_step();
  long contacts = 0;
  const auto t0 = std::chrono::steady_clock::now();
  for (long k = 0; k < steps; ++k) {
    swarm.step(std::ref(control));
    contacts += swarm.world().last_contact_count();
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  Cost c;
  c.wall_s = wall;
  c.rtf = duration / wall;
  c.us_per_robot_step = wall * 1e6 / static_cast<double>(steps * n);
  c.us_per_substep = wall * 1e6 / static_cast<double>(steps * sub);
  c.us_per_robot_substep = c.us_per_substep / n;
  c.mean_contacts = static_cast<double>(contacts) / static_cast<double>(steps);
  return c;
}

Cost free_case(const app::ModelSet& m, int repeats) {
  Cost best{};
  best.wall_s = 1e30;
  for (int r = 0; r < repeats; ++r) {
    epuck::SwarmSetup setup;
    setup.robots = 8;
    setup.seed = 1 + static_cast<std::uint64_t>(r);
    setup.noise = true;
    epuck::Swarm swarm(m.physics, m.arena, m.robot, m.scenario.start, setup);
    const auto c = time_run(swarm, RandomWalk(8, setup.seed), 180.0);
    if (c.wall_s < best.wall_s) best = c;
  }
  return best;
}

Cost pile_case(const app::ModelSet& m, int repeats) {
  // Eight robots touching in a ring around the centre, all driving inwards: one pile (the
  // AGGREGATION end state), every body in contact with its neighbours.
  std::vector<world::Pose2> poses;
  const double ring = m.robot.body_radius / std::sin(std::numbers::pi / 8);
  for (int i = 0; i < 8; ++i) {
    const double a = 2 * std::numbers::pi * i / 8;
    poses.push_back({ring * std::cos(a), ring * std::sin(a), a + std::numbers::pi});
  }
  Cost best{};
  best.wall_s = 1e30;
  for (int r = 0; r < repeats; ++r) {
    epuck::SwarmSetup setup;
    setup.robots = 8;
    setup.poses = poses;
    setup.seed = 1;
    epuck::Swarm swarm(m.physics, m.arena, m.robot, m.scenario.start, setup);
    const auto c = time_run(swarm, [](epuck::Epuck& e, double) { e.set_wheels(0.1, 0.1); }, 180.0);
    if (c.wall_s < best.wall_s) best = c;
  }
  return best;
}

void print_cost(const char* name, const Cost& c) {
  std::printf("%-28s wall %7.3f s  RTF %7.0fx  %6.2f us/robot-step  %6.2f us/sub-step  "
              "%5.2f us/robot-sub-step  %5.1f contacts/step\n",
              name, c.wall_s, c.rtf, c.us_per_robot_step, c.us_per_substep,
              c.us_per_robot_substep, c.mean_contacts);
}

// ---- accuracy probes (noise off), as in tests/epuck/test_motion.cpp ----

const char* kOpen =
    "<arena name=\"o\"><floor x_min=\"-10\" x_max=\"10\" y_min=\"-10\" y_max=\"10\" colour=\"white\"/></arena>";
const char* kWall =
    "<arena name=\"w\"><floor x_min=\"-10\" x_max=\"10\" y_min=\"-10\" y_max=\"10\" colour=\"white\"/>"
    "<box x=\"0.205\" y=\"0\" size_x=\"0.01\" size_y=\"1\" size_z=\"0.1\"/></arena>";

std::unique_ptr<epuck::Swarm> scene(const app::ModelSet& m, const char* arena,
                                    std::vector<world::Pose2> poses, bool noise = false) {
  epuck::SwarmSetup s;
  s.robots = static_cast<int>(poses.size());
  s.poses = std::move(poses);
  s.noise = noise;
  return std::make_unique<epuck::Swarm>(
      m.physics, world::load_arena_model(core::ModelDocument::parse(arena, "bench.xml")), m.robot,
      m.scenario.start, s);
}

epuck::ControlFn wheels(double l, double r) {
  return [l, r](epuck::Epuck& e, double) { e.set_wheels(l, r); };
}

struct Accuracy {
  double straight_pct, spin_pct, arc_pct, rest_drift_mm, rest_tilt_deg, wall_mm, headon_mm;
  double drive_tilt_deg;  // largest |pitch|, |roll| driving straight on with wheel noise
};

Accuracy accuracy(const app::ModelSet& m) {
  Accuracy a{};
  {
    auto s = scene(m, kOpen, {{0, 0, 0}});
    const auto p0 = s->robots()[0]->pose();
    for (int k = 0; k < 100; ++k) s->step(wheels(0.1, 0.1));
    const auto p1 = s->robots()[0]->pose();
    a.straight_pct = 100 * (std::hypot(p1.x - p0.x, p1.y - p0.y) - 1.0);
  }
  {
    auto s = scene(m, kOpen, {{0, 0, 0}});
    s->step(wheels(0.05, -0.05));
    double yaw = s->robots()[0]->pose().yaw, turned = 0;
    for (int k = 0; k < 50; ++k) {
      s->step(wheels(0.05, -0.05));
      const double y = s->robots()[0]->pose().yaw;
      turned += std::remainder(y - yaw, 2 * std::numbers::pi);
      yaw = y;
    }
    a.spin_pct = 100 * (turned / 5.0 / (-0.1 / m.robot.wheel_separation) - 1);
  }
  {
    auto s = scene(m, kOpen, {{0, 0, 0}});
    s->step(wheels(0.05, 0.1));
    Eigen::MatrixXd A(80, 3);
    Eigen::VectorXd b(80);
    for (int k = 0; k < 80; ++k) {
      s->step(wheels(0.05, 0.1));
      const auto p = s->robots()[0]->pose();
      A.row(k) << 2 * p.x, 2 * p.y, 1;
      b(k) = p.x * p.x + p.y * p.y;
    }
    const Eigen::Vector3d c = A.colPivHouseholderQr().solve(b);
    const double radius = std::sqrt(c(2) + c(0) * c(0) + c(1) * c(1));
    a.arc_pct = 100 * (radius / (m.robot.wheel_separation / 2 * 3) - 1);
  }
  {
    auto s = scene(m, kOpen, {{0, 0, 0}});
    s->step(wheels(0, 0));
    const auto p0 = s->robots()[0]->pose();
    double tilt = 0;
    for (int k = 0; k < 600; ++k) {
      s->step(wheels(0, 0));
      const auto p = s->robots()[0]->pose();
      tilt = std::max({tilt, std::abs(p.pitch), std::abs(p.roll)});
    }
    const auto p1 = s->robots()[0]->pose();
    a.rest_drift_mm = 1000 * std::hypot(p1.x - p0.x, p1.y - p0.y);
    a.rest_tilt_deg = tilt * 180 / std::numbers::pi;
  }
  {
    // 60 s at 0.1 m/s with the wheels' noise on: the speed changes every control step and the
    // chassis pitches onto its skids (they catch it at 0.4 degrees).
    auto s = scene(m, kOpen, {{-3, 0, 0}}, true);
    double tilt = 0;
    for (int k = 0; k < 600; ++k) {
      s->step(wheels(0.1, 0.1));
      const auto p = s->robots()[0]->pose();
      tilt = std::max({tilt, std::abs(p.pitch), std::abs(p.roll)});
    }
    a.drive_tilt_deg = tilt * 180 / std::numbers::pi;
  }
  {
    auto s = scene(m, kWall, {{0, 0, 0}});
    double worst = -1;
    for (int k = 0; k < 100; ++k) {
      s->step(wheels(0.12, 0.12));
      worst = std::max(worst, s->robots()[0]->pose().x + m.robot.body_radius - 0.2);
    }
    a.wall_mm = 1000 * worst;
  }
  {
    auto s = scene(m, kOpen, {{-0.06, 0, 0}, {0.06, 0, std::numbers::pi}});
    double gap = 1;
    for (int k = 0; k < 100; ++k) {
      s->step(wheels(0.12, 0.12));
      const auto p = s->robots()[0]->pose(), q = s->robots()[1]->pose();
      gap = std::min(gap, std::hypot(p.x - q.x, p.y - q.y) - 2 * m.robot.body_radius);
    }
    a.headon_mm = -1000 * gap;
  }
  return a;
}

}  // namespace

int main(int argc, char** argv) {
  if (!habanero::benchmark::environment_ok("bench_physics")) return 2;
  // The physics code is linked in: runs use it rather than loading the plug-in.
  habanero::app::use_physics_plugin(habanero::app::linked_physics_plugin());
  habanero::core::keep_freed_memory();  // as the habanero program does (core/allocator.h)
  const bool frontier = argc > 1 && std::strcmp(argv[1], "--frontier") == 0;
  const bool only_free = argc > 1 && std::strcmp(argv[1], "--free") == 0;
  const bool only_pile = argc > 1 && std::strcmp(argv[1], "--pile") == 0;
  if (only_free || only_pile) {  // one case once, for profilers
    const auto octagon = models({}, "octagon");
    if (only_free) print_cost("free: 8 robots octagon RW", free_case(octagon, 1));
    if (only_pile) print_cost("pile: 8 robots touching", pile_case(octagon, 1));
    return 0;
  }
  if (!frontier) {
    const auto octagon = models({}, "octagon");
    std::printf("Shipped settings: solver %s, sub-step %.3f s (%d per control step)\n",
                octagon.physics.solver == world::Solver::kStep ? "dWorldStep" : "dWorldQuickStep",
                octagon.physics.substep, octagon.physics.substeps_per_control_step());
    print_cost("free: 8 robots octagon RW", free_case(octagon, 3));
    print_cost("pile: 8 robots touching", pile_case(octagon, 3));
    std::printf("targets: <= 20 us/robot-step free-moving, <= 60 us/robot-step in the pile; "
                "ARGoS3 2D: 29 us/robot-step\n");
    return 0;
  }
  std::printf("%-10s %-8s %-12s %9s %9s %9s %9s %9s %9s %9s %9s %11s %11s\n", "solver",
              "substep", "variant", "straight%", "spin%", "arc%", "rest_mm", "tilt_deg",
              "drive_deg", "wall_mm", "headon_mm", "free_us/rs", "pile_us/rs");
  struct Point {
    const char* solver;
    const char* substep;
    const char* margin;
    // "shipped": the model files as they are (contact wheel drive, joint ERP 0.95, floor margin
    // 1 mm); "hinge": wheel bodies on motor hinges (epuck.wheels.drive=hinge), the model
    // validated first; "hinge-old": that with ODE's default joint ERP and contacts only on
    // touching the floor (the settings before 2026-12-12); "nofm": the contact drive without
    // the floor margin.
    const char* variant = "shipped";
  };
  const Point points[] = {{"step", "0.005", "0.006"},
                          {"step", "0.01", "0.006"},
                          {"step", "0.02", "0.006"},
                          {"step", "0.025", "0.007"},
                          {"step", "0.05", "0.013"},
                          {"step", "0.1", "0.026"},
                          {"step", "0.1", "0.026", "nofm"},
                          {"step", "0.05", "0.013", "hinge"},
                          {"step", "0.1", "0.026", "hinge"},
                          {"step", "0.05", "0.013", "hinge-old"},
                          {"quickstep", "0.02", "0.006"},
                          {"quickstep", "0.1", "0.026"}};
  for (const auto& p : points) {
    std::vector<std::string> o = {std::string("physics.step.solver=") + p.solver,
                                  std::string("physics.step.substep=") + p.substep,
                                  std::string("physics.contact.margin=") + p.margin};
    const std::string variant = p.variant;
    if (variant == "hinge" || variant == "hinge-old") o.emplace_back("epuck.wheels.drive=hinge");
    if (variant == "hinge-old") o.emplace_back("physics.joints.erp=0.2");
    if (variant == "hinge-old" || variant == "nofm") {
      o.emplace_back("physics.contact.floor_margin=0");
    }
    for (int k = 2; k < argc; ++k) o.emplace_back(argv[k]);  // extra PATH=VALUE overrides
    const auto m = models(o, "octagon");
    const auto a = accuracy(m);
    const auto f = free_case(m, 1);
    const auto pile = pile_case(m, 1);
    std::printf("%-10s %-8s %-12s %9.3f %9.3f %9.3f %9.4f %9.4f %9.3f %9.3f %9.3f %11.2f %11.2f\n",
                p.solver, p.substep, p.variant, a.straight_pct,
                a.spin_pct, a.arc_pct, a.rest_drift_mm, a.rest_tilt_deg, a.drive_tilt_deg,
                a.wall_mm, a.headon_mm, f.us_per_robot_step, pile.us_per_robot_step);
    std::fflush(stdout);
  }
  return 0;
}
