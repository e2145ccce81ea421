// Missions: files, lights and events, and the objective functions on scripted trajectories
// against values computed by hand.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

#include "sim/model_set.h"
#include "missions/mission.h"
#include "missions/objective.h"
#include "core/error.h"

namespace habanero::automode {
namespace {

using ::testing::HasSubstr;
using V = Eigen::Vector2d;

app::ModelSet mission(const std::string& name) {
  app::ModelSources s;
  s.mission = name;
  return app::load_model_set(s);
}

TEST(Objective, AggregationIsTheSumOfMeanPairwiseDistances) {
  ObjectiveModel m;
  m.kind = "aggregation";
  Objective o(m, {});
  o.start({V(0, 0), V(1, 0), V(0, 1)});
  // Step 1: a 3-4-5 triangle: pairs 3, 4, 5 -> mean 4. Step 2: all at one point -> 0.
  o.observe(0.1, {V(0, 0), V(3, 0), V(0, 4)});
  o.observe(0.2, {V(1, 1), V(1, 1), V(1, 1)});
  EXPECT_DOUBLE_EQ(o.score(), 4.0);
  EXPECT_DOUBLE_EQ(o.cost(), 4.0);
  m.legacy_normalisation = true;  // original code: sum of pair distances / N = 12 / 3
  Objective legacy(m, {});
  legacy.observe(0.1, {V(0, 0), V(3, 0), V(0, 4)});
  EXPECT_DOUBLE_EQ(legacy.score(), 4.0);
  legacy.observe(0.2, {V(0, 0), V(6, 0), V(0, 8)});  // pairs 6, 8, 10: 24 / 3 = 8
  EXPECT_DOUBLE_EQ(legacy.score(), 12.0);
}

TEST(Objective, DecisionMakingCountsWeightedRobotsPerStep) {
  const auto ms = mission("decision-making");
  Objective o(ms.mission.objective, {});
  EXPECT_EQ(o.model().sense, Sense::kMaximise);
  o.start({V(0, 0), V(0, 0), V(0, 0)});
  // green region x <= -0.125, y <= -0.375 (I = 1); blue x >= 0.125, y >= 0.375 (I = 2).
  o.observe(0.1, {V(-0.2, -0.5), V(0.2, 0.5), V(0, 0)});    // 1 + 2 + 0
  o.observe(0.2, {V(-0.125, -0.375), V(0.3, 0.6), V(0.3, 0.6)});  // boundary counts: 1 + 2 + 2
  o.observe(0.3, {V(-0.12, -0.5), V(0.1, 0.6), V(0, 0)});   // just outside: 0
  EXPECT_DOUBLE_EQ(o.score(), 8.0);
  EXPECT_DOUBLE_EQ(o.cost(), -8.0);
}

TEST(Objective, RendezvousCountsInMinusOutAtTheEnd) {
  const auto ms = mission("rendezvous-point");
  Objective o(ms.mission.objective, {});
  o.start({V(0, 0), V(0, 0), V(0, 0), V(0, 0)});
  o.observe(0.1, {V(-0.5, -0.5), V(-0.5, -0.5), V(-0.5, -0.5), V(-0.5, -0.5)});
  // Only the final positions matter: 3 in (x <= -0.17, y <= -0.10), 1 out.
  o.observe(0.2, {V(-0.2, -0.2), V(-0.17, -0.10), V(-0.5, -0.7), V(0.3, -0.5)});
  EXPECT_DOUBLE_EQ(o.score(), 2.0);
}

TEST(Objective, StopCountsStoppedBeforeAndMovingAfterTheSignal) {
  const auto ms = mission("stop");
  MissionEvents e;
  e.event_time = 0.25;
  Objective o(ms.mission.objective, e);
  o.start({V(0, 0), V(1, 1)});
  o.observe(0.1, {V(0.001, 0), V(1, 1)});       // robot 1 stopped: +1
  o.observe(0.2, {V(0.001, 0), V(1.0004, 1)});  // both stopped (0.4 mm < 0.5 mm): +2
  o.observe(0.3, {V(0.002, 0), V(1.0004, 1)});  // after the signal robot 0 moves: +1
  o.observe(0.4, {V(0.002, 0), V(1.0004, 1)});  // nobody moves: +0
  EXPECT_DOUBLE_EQ(o.score(), 4.0);
  EXPECT_EQ(o.model().sense, Sense::kMinimise);
}

TEST(Mission, LightsAndEventsFollowTheSeed) {
  const auto ms = mission("decision-making");
  const auto e1 = draw_events(ms.mission, ms.arena, 1), e2 = draw_events(ms.mission, ms.arena, 1);
  const auto e3 = draw_events(ms.mission, ms.arena, 2);
  ASSERT_EQ(e1.lights_off.size(), 2u);
  EXPECT_EQ(e1.lights_off, e2.lights_off);
  EXPECT_NE(e1.lights_off, e3.lights_off);
  for (double t : e1.lights_off) {
    EXPECT_GE(t, 70);
    EXPECT_LE(t, 90);
  }
  const auto lit = lit_arena(ms.mission, e1, ms.arena);
  int green = 0, blue = 0;
  for (const auto& b : lit.boxes) {
    green += b.colour_at(0) == world::LedColour::kGreen;
    blue += b.colour_at(0) == world::LedColour::kBlue;
    EXPECT_EQ(b.colour_at(95), world::LedColour::kOff) << b.name;
  }
  EXPECT_EQ(green, 3);
  EXPECT_EQ(blue, 3);
}

TEST(Mission, StopTurnsOneRandomBlockBlue) {
  const auto ms = mission("stop");
  const auto e = draw_events(ms.mission, ms.arena, 7);
  ASSERT_GE(e.stop_block, 0);
  EXPECT_GE(e.event_time, 70);
  EXPECT_LE(e.event_time, 90);
  const auto lit = lit_arena(ms.mission, e, ms.arena);
  int blue_before = 0, blue_after = 0;
  for (const auto& b : lit.boxes) {
    blue_before += b.colour_at(e.event_time - 0.01) == world::LedColour::kBlue;
    blue_after += b.colour_at(e.event_time) == world::LedColour::kBlue;
  }
  EXPECT_EQ(blue_before, 0);
  EXPECT_EQ(blue_after, 1);
}

TEST(Mission, RendezvousHasItsGate) {
  const auto ms = mission("rendezvous-point");
  int gates = 0;
  for (const auto& b : ms.arena.boxes) gates += b.name.rfind("gate", 0) == 0;
  EXPECT_EQ(gates, 2);
}

TEST(Mission, UnknownBlockIsAnError) {
  auto ms = mission("decision-making");
  ms.mission.lights[0].blocks.push_back("nowhere");
  const auto e = draw_events(ms.mission, ms.arena, 1);
  try {
    lit_arena(ms.mission, e, ms.arena);
    FAIL() << "accepted";
  } catch (const core::ModelError& err) {
    EXPECT_THAT(err.what(), HasSubstr("no block named 'nowhere'"));
  }
}

TEST(Mission, ObjectiveErrorsNameTheLine) {
  const std::string text =
      "<mission name=\"m\">\n<arena file=\"../arenas/octagon.xml\"/>\n<run robots=\"8\" "
      "duration=\"180\"/>\n<start shape=\"ellipse\" x=\"0\" y=\"0\" half_x=\"0.3\" "
      "half_y=\"0.3\"/>\n<objective kind=\"rendezvous-point\"/>\n<objective kind=\"stop\"/>\n"
      "</mission>\n";
  try {
    load_mission_model(core::ModelDocument::parse(text, "m.xml"));
    FAIL() << "accepted";
  } catch (const core::ModelError& e) {
    EXPECT_THAT(e.what(), HasSubstr("m.xml:5: <objective kind=\"rendezvous-point\"> needs exactly "
                                    "one <region>"));
    EXPECT_THAT(e.what(), HasSubstr("m.xml:6: <objective> may appear only once"));
  }
}

// A new objective kind: registered once, then named by mission files like the built-in ones.
class FarthestX : public ObjectiveFunction {
 public:
  explicit FarthestX(double scale) : scale_(scale) {}
  void observe(double, const std::vector<Eigen::Vector2d>& p) override {
    for (const auto& q : p) best_ = std::max(best_, q.x());
  }
  double score() const override { return scale_ * best_; }

 private:
  double scale_;
  double best_ = -1e300;
};

TEST(Mission, ANewObjectiveKindIsRegisteredAndRead) {
  register_objective("test-farthest-x",
                     {Sense::kMaximise,
                      [](const core::ModelNode& node, const MissionModel&, ObjectiveModel& m) {
                        m.parameters["scale"] = node.number("scale", 1.0, core::Range::positive());
                      },
                      [](const ObjectiveModel& m, const MissionEvents&) {
                        return std::make_unique<FarthestX>(m.parameters.at("scale"));
                      }});
  EXPECT_THROW(register_objective("test-farthest-x", {Sense::kMaximise, {}, {}}), core::UsageError);
  EXPECT_THROW(register_objective("aggregation",
                                  {Sense::kMaximise, {},
                                   [](const ObjectiveModel&, const MissionEvents&) {
                                     return std::unique_ptr<ObjectiveFunction>();
                                   }}),
               core::UsageError);
  const std::string text =
      "<mission name=\"m\">\n<arena file=\"" HABANERO_MODELS_DIR "/arenas/octagon.xml\"/>\n"
      "<run robots=\"2\" duration=\"10\"/>\n<start shape=\"ellipse\" x=\"0\" y=\"0\" "
      "half_x=\"0.3\" half_y=\"0.3\"/>\n<objective kind=\"test-farthest-x\" scale=\"2\"/>\n"
      "</mission>\n";
  const auto m = load_mission_model(core::ModelDocument::parse(text, "m.xml"));
  EXPECT_EQ(m.objective.kind, "test-farthest-x");
  Objective o(m.objective, {});
  o.observe(0.1, {V(0.1, 0), V(-0.3, 0)});
  o.observe(0.2, {V(0.2, 0), V(0.05, 0)});
  EXPECT_DOUBLE_EQ(o.score(), 0.4);
  EXPECT_DOUBLE_EQ(o.cost(), -0.4) << "maximised";
  // An unknown kind names the registered ones.
  std::string bad = text;
  bad.replace(bad.find("test-farthest-x"), 15, "test-nowhere-xx");
  try {
    load_mission_model(core::ModelDocument::parse(bad, "m.xml"));
    FAIL() << "accepted";
  } catch (const core::ModelError& e) {
    EXPECT_THAT(e.what(), HasSubstr("m.xml:5: <objective> attribute 'kind' = 'test-nowhere-xx': "
                                    "must be one of: aggregation, decision-making,"));
    EXPECT_THAT(e.what(), HasSubstr("test-farthest-x"));
  }
}

}  // namespace
}  // namespace habanero::automode
