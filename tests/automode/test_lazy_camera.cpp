// Lazy perception: a robot's camera image is rendered and perceived only on a step where its
// controller reads blobs (Controller::reads_blobs), and that changes no result.
#include <gtest/gtest.h>

#include <memory>
#include <string>
#include <vector>

#include "apps/mission_run.h"
#include "sim/model_set.h"
#include "automode/controller.h"
#include "automode/fsm_string.h"
#include "sim/physics_sim.h"
#include "sim/run.h"
#include "core/simd.h"

namespace habanero::automode {
namespace {

FsmController fsm(const std::string& s) { return FsmController(parse_fsm(s), core::RandomStream(3)); }

TEST(ReadsBlobs, FollowsTheCurrentStateAndItsConditions) {
  // State 0 explores (no blobs) and leaves on pheromone; state 1 goes to green; state 2 stops
  // and leaves with a fixed probability.
  auto c = fsm("--nstates 3 --s0 0 --rwm0 5 --phe0 0 --n0 1 --n0x0 0 --c0x0 6 --p0x0 1.0 --f0x0 1 "
               "--s1 2 --clr1 2 --fov1 1 --vel1 1.0 --phe1 0 --n1 1 --n1x0 1 --c1x0 4 --p1x0 1.0 "
               "--s2 1 --phe2 0 --n2 1 --n2x0 0 --c2x0 4 --p2x0 0.0");
  Rm41Input in;
  Rm41Output out;
  EXPECT_FALSE(c.reads_blobs()) << "entry step of an Exploration state: no condition evaluated";
  c.step(in, out);
  EXPECT_EQ(c.state(), 0);
  EXPECT_TRUE(c.reads_blobs()) << "its Pheromone-Detected condition looks from now on";
  c.step(in, out);
  EXPECT_EQ(c.state(), 0);
  in.blobs.push_back({BlobColour::kMagenta, 0.0, 0.1});
  c.step(in, out);
  ASSERT_EQ(c.state(), 1);
  EXPECT_TRUE(c.reads_blobs()) << "Go-to-Colour follows blobs, entry step included";
  in.blobs.clear();
  c.step(in, out);  // entry
  c.step(in, out);  // fixed probability 1: to state 2
  ASSERT_EQ(c.state(), 2);
  EXPECT_FALSE(c.reads_blobs()) << "Stop with a fixed-probability exit needs no camera";
  c.step(in, out);
  EXPECT_FALSE(c.reads_blobs());

  EXPECT_FALSE(RandomWalkController(core::RandomStream(1)).reads_blobs());
}

// The FSM it wraps, but reading the blobs at every step: every frame is perceived.
class AlwaysLooks : public Controller {
 public:
  explicit AlwaysLooks(std::unique_ptr<Controller> inner) : inner_(std::move(inner)) {}
  void step(const Rm41Input& in, Rm41Output& out) override {
    (void)in.seen_blobs();
    inner_->step(in, out);
  }
  int state() const override { return inner_->state(); }
  bool reads_blobs() const override { return true; }

 private:
  std::unique_ptr<Controller> inner_;
};

struct Outcome {
  double score = 0;
  long frames = 0;  // camera frames perceived
  std::vector<double> trace;  // x, y, yaw of every robot at every step
};

Outcome run(const std::string& mission, const std::string& fsm_string, bool always,
            std::vector<std::string> overrides = {}, double duration = 40.0) {
  app::ModelSources sources;
  sources.mission = mission;
  sources.overrides = std::move(overrides);
  const auto models = app::load_model_set(sources);
  app::ControllerChoice choice;
  choice.kind = app::ControllerChoice::Kind::kFsm;
  choice.fsm = parse_fsm(fsm_string);
  app::RunSetup setup;
  setup.seed = 4;
  setup.duration = duration;
  auto prepared = app::prepare_run(models, setup, true);
  auto inner = app::controller_factory(choice, models);
  ControllerFactory factory = [&](int i, core::RandomStream r) -> std::unique_ptr<Controller> {
    auto c = inner(i, std::move(r));
    if (always) return std::make_unique<AlwaysLooks>(std::move(c));
    return c;
  };
  Outcome o;
  o.score = run_mission(*prepared.sim, models.mission.objective, prepared.events, factory,
                        setup.seed, prepared.steps,
                        [&](const SwarmSimulation& sim, const std::vector<int>&, double) {
                          for (int i = 0; i < sim.robots(); ++i) {
                            const auto v = sim.view(i);
                            o.trace.insert(o.trace.end(), {v.position.x(), v.position.y(), v.yaw});
                          }
                        })
                .score;
  o.frames = dynamic_cast<PhysicsSimulation&>(*prepared.sim).swarm().frames_perceived();
  return o;
}

TEST(LazyCamera, SkippedFramesChangeNothing) {
  // Explore laying a thick trail; on pheromone go to it; stop now and then (a Stop state with a
  // fixed-probability exit reads no blobs, so its frames are never rendered) and go on. The
  // robots see trails most of the time, near the threshold as often as not, so the camera
  // noise of every frame matters.
  const std::string laying =
      "--nstates 3 --s0 0 --rwm0 20 --phe0 2 --n0 1 --n0x0 0 --c0x0 6 --p0x0 0.5 --f0x0 1 "
      "--s1 5 --fov1 1 --vel1 1.0 --phe1 2 --n1 1 --n1x0 1 --c1x0 4 --p1x0 0.1 "
      "--s2 1 --phe2 2 --n2 1 --n2x0 0 --c2x0 4 --p2x0 0.05";
  const auto lazy = run("aggregation", laying, false);
  const auto eager = run("aggregation", laying, true);
  ASSERT_EQ(lazy.trace.size(), eager.trace.size());
  EXPECT_EQ(lazy.trace, eager.trace) << "bit-identical poses";
  EXPECT_EQ(lazy.score, eager.score);

  EXPECT_NE(lazy.score, 0.0);
  EXPECT_EQ(eager.frames, 8 * 400);
  EXPECT_LT(lazy.frames, eager.frames);
  RecordProperty("lazy_frames", std::to_string(lazy.frames));
}

TEST(LazyCamera, Avx2AndPortablePathsGiveTheSameRun) {
  // A whole DECISION MAKING run (lit blocks, gate, a laying FSM that follows pheromone and
  // colour) with the camera's AVX2 paths and with the portable ones: the same poses at every
  // step and the same score, so a result does not depend on the CPU.
  if (!core::simd::avx2()) GTEST_SKIP() << "this CPU has no AVX2: only the portable path runs";
  struct Restore {
    ~Restore() { core::simd::allow_avx2(true); }
  } restore;
  const std::string looking =
      "--nstates 2 --s0 5 --fov0 1 --vel0 1.0 --phe0 2 --n0 1 --n0x0 0 --c0x0 5 --p0x0 0.3 --l0x0 2 --f0x0 1 "
      "--s1 2 --clr1 2 --fov1 1 --vel1 1.0 --phe1 1 --n1 1 --n1x0 0 --c1x0 6 --p1x0 0.2 --f1x0 1";
  core::simd::allow_avx2(true);
  const auto wide = run("decision-making", looking, true, {}, 30.0);
  core::simd::allow_avx2(false);
  const auto portable = run("decision-making", looking, true, {}, 30.0);
  core::simd::allow_avx2(true);
  ASSERT_EQ(wide.trace.size(), portable.trace.size());
  EXPECT_EQ(wide.trace, portable.trace) << "bit-identical poses";
  EXPECT_EQ(wide.score, portable.score);
  EXPECT_EQ(wide.frames, 8 * 300);
}

TEST(LazyCamera, AConditionWhoseDrawFailsLooksAtNothing) {
  // Exploration whose only exit is Pheromone-Detected with probability 0: the draw always
  // fails first, so no frame is ever perceived. With p = 0.25, about a quarter of the steps
  // (entry step aside) look.
  const std::string never =
      "--nstates 2 --s0 0 --rwm0 20 --phe0 2 --n0 1 --n0x0 0 --c0x0 6 --p0x0 0.0 --f0x0 1 "
      "--s1 1 --phe1 0 --n1 1 --n1x0 0 --c1x0 4 --p1x0 1.0";
  EXPECT_EQ(run("aggregation", never, false, {}, 10.0).frames, 0);
  const std::string quarter =
      "--nstates 2 --s0 0 --rwm0 20 --phe0 2 --n0 1 --n0x0 0 --c0x0 6 --p0x0 0.25 --f0x0 1 "
      "--s1 1 --phe1 0 --n1 1 --n1x0 0 --c1x0 4 --p1x0 0.0";
  // The robots that see pheromone leave for the Stop state and look no more, so the count is
  // at most a quarter of the 8 x 99 condition steps, give or take the draws' spread.
  const long frames = run("aggregation", quarter, false, {}, 10.0).frames;
  EXPECT_GT(frames, 0);
  EXPECT_LT(frames, 8 * 99 / 4 + 40);
  RecordProperty("quarter_frames", std::to_string(frames));
}

// AGGREGATION's models and a physics run of them with cameras on, default setup. A stack
// object: the run refers to the models.
struct AggregationRun {
  static app::ModelSet models_of() {
    app::ModelSources sources;
    sources.mission = "aggregation";
    return app::load_model_set(sources);
  }
  const app::ModelSet models = models_of();
  app::PreparedRun prepared = app::prepare_run(models, app::RunSetup{}, true);
};

TEST(LazyCamera, BlobsReadAfterTheSimulationSteppedOnAreRefused) {
  AggregationRun scene;
  auto& sim = *scene.prepared.sim;
  Rm41Input in;
  sim.read(0, in);
  (void)in.seen_blobs();  // this step's: fine
  sim.read(1, in);
  sim.step();
  EXPECT_THROW((void)in.seen_blobs(), std::logic_error);
}

TEST(LazyCamera, NoBlobsWhileCamerasAreOff) {
  AggregationRun scene;
  auto& sim = dynamic_cast<PhysicsSimulation&>(*scene.prepared.sim);
  // Every robot lays a thick spot where it stands; the others see some of them.
  for (int i = 0; i < sim.robots(); ++i) sim.write(i, Rm41Output{0.0, 0.0, 9});
  for (int k = 0; k < 20; ++k) sim.step();
  std::size_t seen = 0;
  for (int i = 0; i < sim.robots(); ++i) seen += sim.swarm().blobs(i).size();
  ASSERT_GT(seen, 0u) << "robots see each other's spots";
  sim.swarm().set_cameras(false);
  for (int i = 0; i < sim.robots(); ++i) EXPECT_TRUE(sim.swarm().blobs(i).empty());
}

}  // namespace
}  // namespace habanero::automode
