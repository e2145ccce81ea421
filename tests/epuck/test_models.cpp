// The shipped model files and the rejection of broken ones, with pinned line numbers.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <regex>

#include "sim/model_set.h"
#include "core/error.h"
#include "tests/epuck/scene.h"

namespace habanero::testing {
namespace {

using ::testing::HasSubstr;

std::string shipped(const std::string& rel) {
  std::ifstream in(std::string(HABANERO_MODELS_DIR) + "/" + rel);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

int line_of(const std::string& text, const std::string& needle) {
  const auto pos = text.find(needle);
  EXPECT_NE(pos, std::string::npos) << needle;
  return 1 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<long>(pos), '\n'));
}

std::string epuck_error(const std::string& text) {
  try {
    epuck::load_epuck_model(core::ModelDocument::parse(text, "epuck.xml"));
  } catch (const core::ModelError& e) {
    return e.what();
  }
  return "";
}

TEST(ShippedModels, OctagonHasTwentyWallBlocks) {
  const auto a = arena_from(shipped("arenas/octagon.xml"));
  EXPECT_EQ(a.boxes.size(), 20u);
}

TEST(EpuckModelFile, MissingAttributeIsRejectedWithLine) {
  std::string t = shipped("epuck.xml");
  const int line = line_of(t, "<wheels radius=\"0.0205\"");
  t = std::regex_replace(t, std::regex("<wheels radius=\"0.0205\" "), "<wheels ");
  EXPECT_THAT(epuck_error(t), HasSubstr("epuck.xml:" + std::to_string(line) +
                                        ": <wheels> is missing required attribute 'radius'"));
}

TEST(EpuckModelFile, NegativeMassIsRejectedWithLine) {
  std::string t = shipped("epuck.xml");
  const int line = line_of(t, "<body mass=\"0.20\"");
  t = std::regex_replace(t, std::regex("<body mass=\"0.20\""), "<body mass=\"-0.2\"");
  EXPECT_THAT(epuck_error(t), HasSubstr("epuck.xml:" + std::to_string(line) +
                                        ": <body> attribute 'mass' = '-0.2': must be in [0.02, 2]"));
}

TEST(EpuckModelFile, ContactDriveNeedsATorqueLimitAboveTraction) {
  // The contact drive turns the wheels at the commanded speed whatever the load, which holds
  // only if the tyres slip before the steppers stall.
  std::string t = shipped("epuck.xml");
  const int line = line_of(t, "<wheels radius=\"0.0205\"");
  EXPECT_EQ(epuck_error(t), "");
  const std::string weak = std::regex_replace(t, std::regex("max_torque=\"0.05\""),
                                              "max_torque=\"0.005\"");
  EXPECT_THAT(epuck_error(weak),
              HasSubstr("epuck.xml:" + std::to_string(line) + ": <wheels> attribute 'drive'"));
  EXPECT_THAT(epuck_error(weak), HasSubstr("use \"hinge\""));
  // The hinge model limits the torque itself, so the same motors are accepted there.
  EXPECT_EQ(epuck_error(std::regex_replace(weak, std::regex("drive=\"contact\""),
                                           "drive=\"hinge\"")),
            "");
  EXPECT_THAT(epuck_error(std::regex_replace(t, std::regex("drive=\"contact\""),
                                             "drive=\"wheels\"")),
              HasSubstr("'drive'"));
}

TEST(EpuckModelFile, UnknownElementIsRejectedWithLine) {
  std::string t = shipped("epuck.xml");
  const int line = line_of(t, "  <noise ");
  t = std::regex_replace(t, std::regex("  <noise "), "  <turret/>\n  <noise ");
  EXPECT_THAT(epuck_error(t), HasSubstr("epuck.xml:" + std::to_string(line) +
                                        ": unknown element <turret> inside <epuck>"));
}

TEST(EpuckModelFile, BrokenXmlIsRejectedWithLine) {
  // An unterminated element on a known line: tinyxml2 reports where the error was found.
  const std::string t = "<?xml version=\"1.0\"?>\n<epuck>\n  <body mass=\"0.2\"\n</epuck>\n";
  try {
    core::ModelDocument::parse(t, "epuck.xml");
    FAIL() << "accepted broken XML";
  } catch (const core::ModelError& e) {
    EXPECT_THAT(e.what(), HasSubstr("epuck.xml:3: broken XML"));
  }
}

TEST(ModelSet, OverridesChangeTheModelAndItsHash) {
  const auto base = shipped_models();
  const auto changed = shipped_models({"epuck.wheels.radius=0.0200"});
  EXPECT_DOUBLE_EQ(changed.robot.wheel_radius, 0.02);
  EXPECT_NE(base.hash, changed.hash);
  EXPECT_EQ(base.hash, shipped_models().hash);
}

TEST(ModelSet, UnknownOverridePathsAreRejected) {
  EXPECT_THROW(shipped_models({"epuck.wheel.radius=0.02"}), core::UsageError);
  EXPECT_THROW(shipped_models({"robot.wheels.radius=0.02"}), core::UsageError);
  EXPECT_THROW(shipped_models({"epuck.wheels.radius"}), core::UsageError);
  EXPECT_THROW(shipped_models({"epuck.wheels.radios=0.02"}), core::ModelError);
  EXPECT_THROW(shipped_models({"epuck.wheels.radius=-1"}), core::ModelError);
  EXPECT_THROW(shipped_models({"physics.step.substep=0.03"}), core::ModelError);
}

}  // namespace
TEST(ShippedModels, AbstractProfileSaysItDoesNotSimulateCalibratedMotors) {
  auto says = [](const std::string& profile, const std::string& set) {
    app::ModelSources s;
    s.profile = profile;
    if (!set.empty()) s.overrides = {set};
    const auto m = app::load_model_set(s);
    for (const auto& w : m.warnings) {
      if (w.find("<motor>") != std::string::npos) return true;
    }
    return false;
  };
  EXPECT_TRUE(says("abstract", "epuck.motor.time_constant=0.05"));
  EXPECT_TRUE(says("abstract", "epuck.motor.speed_factor=0.97"));
  EXPECT_FALSE(says("abstract", "")) << "ideal motors: nothing to say";
  EXPECT_FALSE(says("physics", "epuck.motor.time_constant=0.05")) << "simulated there";
}

}  // namespace habanero::testing
