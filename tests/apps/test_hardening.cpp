// Reported defects of the command line: crashes, hangs and nonsense accepted silently. Each
// test runs the reported command: it aborted, hung or exited 0 before its fix.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "apps/validate.h"
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "core/model.h"
#include "tests/apps/run_habanero.h"

namespace {

using ::testing::HasSubstr;
using ::testing::Not;
namespace fs = std::filesystem;

using habanero::test::Result;
using habanero::test::run;

fs::path scratch(const std::string& name) { return habanero::test::scratch_file("hardening", name); }

const std::string kStop = "simulate --mission stop --robots 2 --duration 1 ";

// --- start poses -----------------------------------------------------------------------------

TEST(Hardening, StartPoseFarAwayIsRefusedBeforeTheRun) {
  // ODE aborted (collision_space.cpp) on a robot at 1e9 m.
  const auto r = run(kStop + "--pose 1e9,0,0");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_THAT(r.out, HasSubstr("--pose 1000000000,0,0: robot 0 cannot start there"));
  EXPECT_THAT(r.out, HasSubstr("is not on the floor of arena 'octagon'"));
}

TEST(Hardening, StartPoseOffTheFloorOrInAWallIsRefused) {
  const auto off = run(kStop + "--pose 100,100,0");
  EXPECT_EQ(off.code, 2) << off.out;
  EXPECT_THAT(off.out, HasSubstr("is not on the floor"));
  const auto edge = run(kStop + "--pose 0.59,0,0");  // its disc reaches beyond x = 0.6
  EXPECT_EQ(edge.code, 2) << edge.out;
  EXPECT_THAT(edge.out, HasSubstr("is not on the floor"));
  const auto wall = run(kStop + "--pose 0.54,0.01,0");
  EXPECT_EQ(wall.code, 2) << wall.out;
  EXPECT_THAT(wall.out, HasSubstr("overlaps box 'sideE+0.00'"));
  const auto inside = run(kStop + "--pose 0.3,0,0 --json");
  EXPECT_EQ(inside.code, 0) << inside.out;
}

TEST(Hardening, StartRegionOffTheFloorIsAModelError) {
  const auto moved = run(kStop + "--set mission.start.x=100");
  EXPECT_EQ(moved.code, 2) << moved.out;
  // The line of <start> in the shipped file, found independently.
  int start_line = 0;
  {
    std::ifstream in(std::string(HABANERO_MODELS_DIR) + "/missions/stop.xml");
    std::string line;
    for (int n = 1; std::getline(in, line); ++n) {
      if (line.find("<start ") != std::string::npos) {
        start_line = n;
        break;
      }
    }
  }
  ASSERT_GT(start_line, 0);
  EXPECT_THAT(moved.out,
              HasSubstr("stop.xml:" + std::to_string(start_line) + ": <start>: the start region"));
  EXPECT_THAT(moved.out, HasSubstr("reaches off the floor of arena 'octagon'"));
  const auto large = run(kStop + "--set mission.start.half_x=5");
  EXPECT_EQ(large.code, 2) << large.out;
  EXPECT_THAT(large.out, HasSubstr("reaches off the floor"));
  const auto abstract = run(kStop + "--profile abstract --set mission.start.half_y=2");
  EXPECT_EQ(abstract.code, 2) << abstract.out;
}

// --- physical ranges of the model files --------------------------------------------------------

TEST(Hardening, AbsurdModelValuesAreRefusedWithTheirRange) {
  struct Case {
    const char* set;
    const char* message;
  };
  // Each aborted in ODE, failed with an internal error or hung before.
  const Case cases[] = {
      {"epuck.body.izz=1e300", "<body> attribute 'izz' = '1e300' (from --set epuck.body.izz): must be in (0, 0.08]"},
      {"physics.gravity.g=1e300", "<gravity> attribute 'g' = '1e300' (from --set physics.gravity.g): must be in [0, 100]"},
      {"physics.gravity.g=1e9", "must be in [0, 100]"},
      {"uv_module.leds.power=1e300", "<leds> attribute 'power' = '1e300' (from --set uv_module.leds.power): must be in [0, 1]"},
      {"physics.floor_field.cell_size=1e-9", "'cell_size' = '1e-9' (from --set physics.floor_field.cell_size): must be in [0.001, 0.1]"},
      {"physics.floor_field.cell_size=1e-5", "must be in [0.001, 0.1]"},
      {"physics.floor_field.white_fraction=0.5", "'white_fraction' = '0.5' (from --set physics.floor_field.white_fraction): must be in [0, 0.01]"},
      {"physics.floor_field.release_interval=0", "'release_interval' = '0' (from --set physics.floor_field.release_interval): must be in (0, 3600]"},
      {"physics.contact.cfm=1e300", "<contact> attribute 'cfm' = '1e300' (from --set physics.contact.cfm): must be in [0, 0.001]"},
      {"epuck.wheels.radius=1e-9", "<wheels> attribute 'radius' = '1e-9' (from --set epuck.wheels.radius): must be in [0.005, 0.1]"},
      {"epuck.wheels.radius=20.5", "must be in [0.005, 0.1]"},
      {"epuck.body.mass=200", "<body> attribute 'mass' = '200' (from --set epuck.body.mass): must be in [0.02, 2]"},
  };
  for (const auto& c : cases) {
    const auto r = run(kStop + "--wheels 0.1,0.1 --uv thick --set " + c.set);
    EXPECT_EQ(r.code, 2) << c.set << ": " << r.out;
    EXPECT_THAT(r.out, HasSubstr("invalid model")) << c.set;
    EXPECT_THAT(r.out, HasSubstr(c.message)) << c.set;
  }
}

TEST(Hardening, AbstractProfileValuesAreRefusedWithTheirRange) {
  const std::string a = kStop + "--profile abstract --fsm \"--nstates 1 --s0 5 --fov0 1 --vel0 1 --phe0 2\" ";
  // bad_alloc (pitch, camera range) and 12.5 m jumps a step (control) before.
  const std::pair<const char*, const char*> cases[] = {
      {"profile.pheromone.pitch=1e-5", "'pitch' = '1e-5' (from --set profile.pheromone.pitch): must be in [0.005, 0.2]"},
      {"profile.camera.range=1000", "'range' = '1000' (from --set profile.camera.range): must be in (0, 2]"},
      {"profile.camera.range=1e9", "must be in (0, 2]"},
      {"profile.step.control=100", "'control' = '100' (from --set profile.step.control): must be in (0, 1]"},
  };
  for (const auto& [set, message] : cases) {
    const auto r = run(a + "--set " + set);
    EXPECT_EQ(r.code, 2) << set << ": " << r.out;
    EXPECT_THAT(r.out, HasSubstr(message)) << set;
  }
}

// The abstract profile's options that make it the original (docs/argos.md): the start-pose
// stream, the bounded accelerations, the wall friction and the mission's draw order.
TEST(Hardening, AbstractProfileArgosOptionsAreRefusedWithTheirRule) {
  const std::string a =
      kStop + "--profile abstract --fsm \"--nstates 1 --s0 0 --rwm0 10 --phe0 0\" ";
  const std::pair<const char*, const char*> cases[] = {
      {"profile.start.stream=ode",
       "'stream' = 'ode' (from --set profile.start.stream): must be one of: habanero, argos"},
      {"profile.start.generators_before=-1",
       "'generators_before' = '-1' (from --set profile.start.generators_before): must be in [0, "
       "1000000]"},
      {"profile.start.generators_per_trial=2.5",
       "'generators_per_trial' = '2.5' (from --set profile.start.generators_per_trial): not an "
       "integer"},
      {"profile.start.distribute_half=0",
       "'distribute_half' = '0' (from --set profile.start.distribute_half): must be > 0"},
      {"profile.dynamics.enabled=perhaps",
       "'enabled' = 'perhaps' (from --set profile.dynamics.enabled): must be true or false"},
      {"profile.dynamics.linear_acceleration=0",
       "'linear_acceleration' = '0' (from --set profile.dynamics.linear_acceleration): must be > "
       "0"},
      {"profile.dynamics.angular_acceleration=-3",
       "'angular_acceleration' = '-3' (from --set profile.dynamics.angular_acceleration): must be "
       "> 0"},
      {"profile.collisions.wall_friction=5",
       "'wall_friction' = '5' (from --set profile.collisions.wall_friction): must be in [0, 2]"},
      {"profile.collisions.pushing=shove",
       "'pushing' = 'shove' (from --set profile.collisions.pushing): must be one of: shared, "
       "blocked"},
  };
  for (const auto& [set, message] : cases) {
    const auto r = run(a + "--set " + set);
    EXPECT_EQ(r.code, 2) << set << ": " << r.out;
    EXPECT_THAT(r.out, HasSubstr(message)) << set;
  }
  // The same values, legal, run.
  for (const char* set : {"profile.start.stream=habanero", "profile.dynamics.enabled=true",
                          "profile.collisions.wall_friction=0.7"}) {
    const auto r = run(a + "--set " + set);
    EXPECT_EQ(r.code, 0) << set << ": " << r.out;
  }
  // RENDEZVOUS POINT's region draws y before x, as its original loop functions do.
  const std::string rp =
      "simulate --mission rendezvous-point --robots 2 --duration 1 --profile abstract --fsm "
      "\"--nstates 1 --s0 0 --rwm0 10 --phe0 0\" --set mission.start.argos_draws=";
  const auto bad = run(rp + "z-then-x");
  EXPECT_EQ(bad.code, 2) << bad.out;
  EXPECT_THAT(bad.out, HasSubstr("'argos_draws' = 'z-then-x' (from --set "
                                 "mission.start.argos_draws): must be one of: x-then-y, y-then-x"));
  EXPECT_EQ(run(rp + "x-then-y").code, 0);
}

TEST(Hardening, UnusualModelValuesRunWithAWarningInTheJson) {
  // floor_margin 0 lets the robots rock and tip: possible, but worth a warning.
  const auto r = run("simulate --duration 1 --json --set physics.contact.floor_margin=0");
  ASSERT_EQ(r.code, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out.substr(r.out.find('{')));
  EXPECT_GE(j["warnings"].get<int>(), 1);
  ASSERT_TRUE(j.contains("warning_messages"));
  EXPECT_THAT(j["warning_messages"].dump(),
              HasSubstr("attribute 'floor_margin' = '0' (from --set "
                        "physics.contact.floor_margin): possible but unusual: usually in "
                        "[0.0001, 0.005]"));
  const auto plain = run("simulate --duration 1 --json");
  ASSERT_EQ(plain.code, 0) << plain.out;
  EXPECT_EQ(nlohmann::json::parse(plain.out)["warnings"], 0);
}

TEST(Hardening, UnusualModelValuesAreCountedInEvaluatesCsv) {
  const auto file = scratch("controllers-unusual.txt");
  std::ofstream(file) << "rw: random-walk\n";
  const std::string base = "evaluate --mission stop --robots 2 --duration 1 --controllers " +
                           file.string() + " --seeds 1..2 --quiet";
  const auto count_warnings = [](const std::string& csv) {
    // label,controller,seed,score,cost,warnings,...: the sixth field of each row
    std::vector<int> w;
    std::istringstream lines(csv);
    for (std::string l; std::getline(lines, l);) {
      if (l.rfind("rw,", 0) != 0) continue;
      std::istringstream fields(l);
      std::string f;
      for (int k = 0; k < 6; ++k) std::getline(fields, f, ',');
      w.push_back(std::stoi(f));
    }
    return w;
  };
  const auto plain = run(base);
  ASSERT_EQ(plain.code, 0) << plain.out;
  EXPECT_EQ(count_warnings(plain.out), (std::vector<int>{1, 1}))  // STOP's event after 1 s
      << plain.out;
  const auto unusual = run(base + " --set physics.contact.floor_margin=0");
  ASSERT_EQ(unusual.code, 0) << unusual.out;
  // Counted as simulate --json counts them (0 in the CSV before), seed by seed: floor_margin
  // 0 lets the robots sink and tip too.
  std::vector<int> simulated;
  for (int seed : {1, 2}) {
    const auto j = run("simulate --mission stop --robots 2 --duration 1 --controller random-walk "
                       "--json --set physics.contact.floor_margin=0 --seed " + std::to_string(seed));
    ASSERT_EQ(j.code, 0) << j.out;
    simulated.push_back(nlohmann::json::parse(j.out.substr(j.out.find('{')))["warnings"].get<int>());
  }
  EXPECT_EQ(count_warnings(unusual.out), simulated) << unusual.out;
  for (int w : count_warnings(unusual.out)) EXPECT_GE(w, 2);
  EXPECT_THAT(unusual.out, HasSubstr("evaluate: warning: "));
  EXPECT_THAT(unusual.out, HasSubstr("'floor_margin' = '0' (from --set physics.contact.floor_margin): possible but unusual"));
}

TEST(Hardening, ValidateRefusesAGiantRobot) {
  const auto file = scratch("giant.xml");
  std::ifstream in(std::string(HABANERO_MODELS_DIR) + "/epuck.xml");
  std::string text((std::istreambuf_iterator<char>(in)), {});
  text.replace(text.find("mass=\"0.20\""), 11, "mass=\"200\"");
  text.replace(text.find("radius=\"0.0205\""), 15, "radius=\"20.5\"");
  std::ofstream(file) << text;
  const auto r = run("validate " + file.string());
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_THAT(r.out, HasSubstr("'mass' = '200': must be in [0.02, 2]"));
  EXPECT_THAT(r.out, HasSubstr("'radius' = '20.5': must be in [0.005, 0.1]"));
}

// Found by the fuzzer (habanero-fuzz model, seed 1): an internal error, a crash, a message
// split over lines.
TEST(Hardening, ArenaAndUvModuleCoordinatesHaveARange) {
  const std::pair<const char*, const char*> cases[] = {
      // std::invalid_argument from the floor field before ("too many cells").
      {"arena.floor.x_max=1e308", "'x_max' = '1e308' (from --set arena.floor.x_max): must be in [-100, 100]"},
      {"arena.box[0].size_x=1e9", "must be in (0, 100]"},
      // "cannot create std::vector larger than max_size()" before.
      {"uv_module.leds.led[6].y=2147483647", "'y' = '2147483647' (from --set uv_module.leds.led[6].y): must be in [-0.2, 0.2]"},
      // A denormal half-angle underflowed to 0 rad: "UV footprint: invalid UV module model".
      {"uv_module.leds.half_angle=4.9e-324", "'half_angle' = '4.9e-324' (from --set uv_module.leds.half_angle): must be in [0.1, 89]"},
  };
  for (const auto& [set, message] : cases) {
    const auto r = run(kStop + "--wheels 0.1,0.1 --uv thick --set " + set);
    EXPECT_EQ(r.code, 2) << set << ": " << r.out;
    EXPECT_THAT(r.out, HasSubstr(message)) << set;
  }
}

TEST(Hardening, AMissionNamingItselfAsItsArenaIsAnErrorNotAStackOverflow) {
  const auto file = scratch("self.xml");
  std::ifstream in(std::string(HABANERO_MODELS_DIR) + "/missions/octagon.xml");
  std::string text((std::istreambuf_iterator<char>(in)), {});
  text.replace(text.find("../arenas/octagon.xml"), 21, "self.xml");
  std::ofstream(file) << text;
  const auto r = run("validate " + file.string());  // SIGSEGV (endless recursion) before
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_THAT(r.out, HasSubstr("root element is <mission>, expected <arena>"));
}

TEST(Hardening, ValuesWithNewlinesAreShownOnOneLine) {
  const auto file = scratch("profile-newline.xml");
  std::ofstream(file) << "<profile kind=\"phys\nics\"/>\n";
  const auto r = run("validate " + file.string());
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_THAT(r.out, HasSubstr("found <profile kind=\"phys\\nics\">"));
}

// --- calibration -----------------------------------------------------------------------------

TEST(Hardening, MotionCalibrationOfAFewPosesDoesNotCrash) {
  // Ceres aborted ("Parameter block not found") on logs of 3 and 4 poses: every residual was an
  // "outlier" of its own robust scale and the inlier problem was empty. The documented minimum,
  // 3 poses, and 4 now fit (ill-conditioned, with a warning naming what no data constrains):
  // the fit is bounded to the robot model's admissible values, so what it writes loads.
  const std::string rows[] = {"0.00,epuck1,0.1822,0.0553,-2.016,0.0000,0.0000",
                              "0.05,epuck1,0.1834,0.0552,-2.033,0.0600,0.0600",
                              "0.10,epuck1,0.1837,0.0547,-2.030,0.0600,0.0600",
                              "0.15,epuck1,0.1840,0.0540,-2.031,0.0600,0.0600"};
  for (int n : {3, 4}) {
    const auto data = scratch("track" + std::to_string(n) + ".csv");
    const auto out = scratch("fit" + std::to_string(n) + ".xml");
    {
      std::ofstream f(data);
      f << "time_s,robot,x_m,y_m,yaw_rad,v_left_m_s,v_right_m_s\n";
      for (int k = 0; k < n; ++k) f << rows[k] << "\n";
    }
    const auto r = run("calibrate motion --data " + data.string() + " --out " + out.string());
    EXPECT_EQ(r.code, 0) << r.out;
    EXPECT_THAT(r.out, HasSubstr("ILL-CONDITIONED"));
    EXPECT_THAT(r.out, HasSubstr("warning: Motion fit is ill-conditioned"));
    ASSERT_TRUE(fs::exists(out));
    const auto v = run("validate " + out.string());
    EXPECT_EQ(v.code, 0) << v.out;
  }
}

// --- inputs that are not model files ----------------------------------------------------------

TEST(Hardening, DevicesFifosAndHugeFilesAreNotReadAsModels) {
  // --mission /dev/zero read until memory ran out; a FIFO blocked for ever.
  const auto zero = run("simulate --mission /dev/zero");
  EXPECT_EQ(zero.code, 2) << zero.out;
  EXPECT_THAT(zero.out, HasSubstr("/dev/zero: not a regular file (a character device)"));
  const auto fifo = scratch("fifo.xml");
  fs::remove(fifo);
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  const auto r = run("simulate --robot " + fifo.string(), "timeout 10 ");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_THAT(r.out, HasSubstr("not a regular file (a FIFO)"));
  const auto big = scratch("big.xml");
  {
    std::ofstream f(big);
    f << "<mission name=\"big\">";
    const std::string pad(1 << 20, ' ');
    for (int k = 0; k < 17; ++k) f << pad;
    f << "</mission>";
  }
  const auto huge = run("simulate --mission " + big.string());
  EXPECT_EQ(huge.code, 2) << huge.out;
  EXPECT_THAT(huge.out, HasSubstr("a model file must not exceed 16 MB"));
  fs::remove(big);
}

// --- run health ------------------------------------------------------------------------------

TEST(Hardening, ARobotLeavingTheFloorIsAWarningWithTimeAndRobot) {
  const auto dir = scratch("tile");
  fs::create_directories(dir);
  std::ofstream(dir / "arena.xml")
      << "<arena name=\"tile\"><floor x_min=\"-0.2\" x_max=\"0.2\" y_min=\"-0.2\" "
         "y_max=\"0.2\" colour=\"white\"/></arena>";
  std::ofstream(dir / "tile.xml")
      << "<mission name=\"tile\"><arena file=\"arena.xml\"/><run robots=\"1\" "
         "duration=\"5\"/><start shape=\"ellipse\" x=\"0\" y=\"0\" half_x=\"0.05\" "
         "half_y=\"0.05\" yaw=\"0\"/></mission>";
  for (const char* profile : {"physics", "abstract"}) {
    const auto r = run("simulate --mission " + (dir / "tile.xml").string() +
                       " --wheels 0.12,0.12 --json --profile " + profile);
    ASSERT_EQ(r.code, 0) << r.out;
    const auto j = nlohmann::json::parse(r.out.substr(r.out.find('{')));
    EXPECT_EQ(j["warnings"], 1) << profile;
    EXPECT_THAT(j["warning_messages"].dump(),
                HasSubstr("t = 2.2 s: robot 0: off the arena's floor at (0.2517"))
        << profile;
  }
}

// --- outputs ---------------------------------------------------------------------------------

int temporaries_in(const fs::path& dir) {
  int n = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    n += e.path().filename().string().find(".tmp-") != std::string::npos ? 1 : 0;
  }
  return n;
}

TEST(Hardening, OutputPathsAreCheckedBeforeTheRun) {
  // --snapshot /proc/x.png failed after the whole run, with the trace already written.
  const auto dir = scratch("outputs");
  fs::remove_all(dir);
  fs::create_directories(dir);
  const auto trace = dir / "t.csv";
  const auto r = run("simulate --duration 1 --trace " + trace.string() + " --snapshot /proc/x.png");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_THAT(r.out, HasSubstr("--snapshot: cannot write '/proc/x.png'"));
  EXPECT_FALSE(fs::exists(trace));
  const auto same = run("simulate --duration 1 --trace " + trace.string() + " --floor-out " +
                        trace.string());
  EXPECT_EQ(same.code, 2) << same.out;
  EXPECT_THAT(same.out, HasSubstr("is the same file as --trace"));
  const auto folder = run("simulate --duration 1 --snapshot " + dir.string());
  EXPECT_EQ(folder.code, 2) << folder.out;
  EXPECT_THAT(folder.out, HasSubstr("is a folder"));
  EXPECT_EQ(temporaries_in(dir), 0);
}

TEST(Hardening, TraceThroughASymlinkAndToDevices) {
  // A symlink was replaced by a regular file; as root /dev/full was replaced by one.
  const auto dir = scratch("links");
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ofstream(dir / "real.csv") << "old\n";
  fs::create_symlink("real.csv", dir / "link.csv");
  const auto r = run("simulate --duration 1 --trace " + (dir / "link.csv").string());
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_TRUE(fs::is_symlink(dir / "link.csv"));
  std::ifstream in(dir / "real.csv");
  std::string header;
  while (std::getline(in, header) && header.rfind('#', 0) == 0) {
  }  // provenance lines
  EXPECT_EQ(header, "t,robot,x,y,z,yaw,pitch,roll,v_left,v_right");
  EXPECT_EQ(temporaries_in(dir), 0);
  const auto null = run("simulate --duration 1 --trace /dev/null");
  EXPECT_EQ(null.code, 0) << null.out;
  EXPECT_TRUE(fs::is_character_file("/dev/null"));
  const auto full = run("simulate --duration 1 --trace /dev/full");
  EXPECT_EQ(full.code, 2) << full.out;
  EXPECT_THAT(full.out, HasSubstr("cannot write '/dev/full': No space left on device"));
  EXPECT_TRUE(fs::is_character_file("/dev/full"));
}

TEST(Hardening, AResultThatCannotBeWrittenToStdoutIsAnError) {
  // Exited 0. stderr to the pipe, stdout to /dev/full:
  const auto r = run("simulate --duration 1 --json 2>&1 >/dev/full #");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_THAT(r.out, HasSubstr("cannot write the result to stdout"));
}

TEST(Hardening, ACrashRemovesTemporaries) {
  // A run killed by SIGABRT (as an ODE assertion does) left FILE.tmp-PID behind.
  const auto dir = scratch("crash");
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string cmd = std::string(HABANERO_BINARY) +
                          " simulate --mission aggregation --duration 5000 --controller "
                          "random-walk --trace " + (dir / "t.csv").string() + " >/dev/null 2>&1";
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    execl("/bin/sh", "sh", "-c", ("exec " + cmd).c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  usleep(800 * 1000);
  EXPECT_EQ(temporaries_in(dir), 1) << "the run should be writing its trace";
  kill(pid, SIGABRT);
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status));
  EXPECT_EQ(WTERMSIG(status), SIGABRT);
  EXPECT_EQ(temporaries_in(dir), 0);
}

TEST(Hardening, ASignalStopsARunWithinASecondAndRemovesTemporaries) {
  const auto dir = scratch("signal");
  fs::remove_all(dir);
  fs::create_directories(dir);
  const auto trace = dir / "t.csv";
  const std::string cmd = std::string(HABANERO_BINARY) +
                          " simulate --mission aggregation --duration 5000 --controller "
                          "random-walk --trace " + trace.string() + " >/dev/null 2>&1";
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    execl("/bin/sh", "sh", "-c", ("exec " + cmd).c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  usleep(800 * 1000);
  EXPECT_EQ(temporaries_in(dir), 1) << "the run should be writing its trace";
  const auto t0 = std::chrono::steady_clock::now();
  kill(pid, SIGTERM);
  int status = 0;
  waitpid(pid, &status, 0);
  const double waited =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_LT(waited, 1.0);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 130);
  EXPECT_EQ(temporaries_in(dir), 0);
  EXPECT_FALSE(fs::exists(trace));
}

TEST(Hardening, CalibrateChecksItsOutputsBeforeTheFit) {
  const auto dir = scratch("calibrate");
  fs::remove_all(dir);
  fs::create_directories(dir);
  const auto data = dir / "track.csv";
  fs::copy_file(std::string(HABANERO_MODELS_DIR) + "/data/sample-tracking.csv", data);
  const auto model = dir / "m.xml";
  const std::string base = "calibrate motion --data " + data.string() + " ";
  // The data overwritten by the model.
  const auto self = run(base + "--out " + data.string() + " --force");
  EXPECT_EQ(self.code, 2) << self.out;
  EXPECT_THAT(self.out, HasSubstr("is the input file of --data"));
  // A report folder that cannot be made: nothing written (the model file was).
  const auto proc = run(base + "--out " + model.string() + " --report /proc/rep");
  EXPECT_EQ(proc.code, 2) << proc.out;
  EXPECT_THAT(proc.out, HasSubstr("report_dir = '/proc/rep': cannot create a folder in '/proc'"));
  EXPECT_FALSE(fs::exists(model));
  // First fit, then a second one without and with --force.
  const auto report = dir / "report";
  ASSERT_EQ(run(base + "--out " + model.string() + " --report " + report.string()).code, 0);
  std::ofstream(report / "old-picture.png") << "stale";
  const auto again = run(base + "--out " + model.string() + " --report " + report.string());
  EXPECT_EQ(again.code, 2) << again.out;
  EXPECT_THAT(again.out, HasSubstr("out = '" + model.string() + "': exists; add --force"));
  EXPECT_THAT(again.out, HasSubstr("exists and is not empty; add --force"));
  const auto forced =
      run(base + "--out " + model.string() + " --report " + report.string() + " --force");
  EXPECT_EQ(forced.code, 0) << forced.out;
  EXPECT_FALSE(fs::exists(report / "old-picture.png"));
  EXPECT_TRUE(fs::exists(report / "summary.txt"));
  EXPECT_EQ(temporaries_in(dir), 0);
}

// --- nonsense accepted silently --------------------------------------------------------------

TEST(Hardening, CommandLineNumbersAreFiniteAndInRange) {
  const std::pair<const char*, const char*> cases[] = {
      // printed -9223372036854775808 steps
      {"--duration 1e308", "--duration: '1e308' must be in (0, 1000000]"},
      {"--duration 0.01", "--duration 0.01: shorter than one control step (0.1 s)"},
      {"--uv-for nan", "--uv-for: 'nan' is not a finite number"},
      {"--camera-every 0", "--camera-every: '0' must be in [1, 100000]"},
      {"--robots 0", "--robots: '0' must be in [1, 1000]"},
      {"--robots 2.5", "--robots: '2.5' is not a whole number"},
  };
  for (const auto& [args, message] : cases) {
    const auto r = run(std::string("simulate ") + args);
    EXPECT_EQ(r.code, 2) << args << ": " << r.out;
    EXPECT_THAT(r.out, HasSubstr(message)) << args;
    EXPECT_THAT(r.out, Not(HasSubstr("not in range"))) << args;
  }
}

TEST(Hardening, EmptyFsmAndConflictingControllerFlagsAreErrors) {
  const auto empty = run("simulate --fsm \"\"");  // ran the wheels controller at 0,0
  EXPECT_EQ(empty.code, 2) << empty.out;
  EXPECT_THAT(empty.out, HasSubstr("--fsm '': empty FSM string"));
  const std::string fsm = "simulate --fsm \"--nstates 1 --s0 0\" ";
  const std::pair<const char*, const char*> cases[] = {
      {"--wheels 0.1,0.1", "--wheels sets the built-in wheels controller and cannot be combined with --fsm"},
      {"--uv thick", "--uv sets the built-in wheels controller and cannot be combined with --fsm"},
      {"--uv-for 3", "--uv-for sets the built-in wheels controller"},
  };
  for (const auto& [args, message] : cases) {
    const auto r = run(fsm + args);
    EXPECT_EQ(r.code, 2) << args << ": " << r.out;
    EXPECT_THAT(r.out, HasSubstr(message)) << args;
  }
  const auto walk = run("simulate --controller random-walk --wheels 0.1,0.1");
  EXPECT_EQ(walk.code, 2) << walk.out;
  EXPECT_THAT(walk.out, HasSubstr("cannot be combined with --controller random-walk"));
  EXPECT_EQ(run("simulate --wheels 0.1,0.1 --uv thick --uv-for 1 --duration 1").code, 0);
}

TEST(Hardening, ARunEndingBeforeTheMissionsEventWarns) {
  // STOP's light comes at 70-90 s: a 30 s run never sees it.
  const auto r = run("simulate --mission stop --duration 30 --controller random-walk --json");
  ASSERT_EQ(r.code, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out.substr(r.out.find('{')));
  EXPECT_EQ(j["warnings"], 1);
  EXPECT_THAT(j["warning_messages"].dump(),
              HasSubstr("the run ends at 30 s, before the mission's event (a block lights up; "
                        "drawn from U[70, 90] s)"));
  const auto full = run("simulate --mission stop --duration 100 --controller random-walk --json");
  ASSERT_EQ(full.code, 0) << full.out;
  EXPECT_EQ(nlohmann::json::parse(full.out.substr(full.out.find('{')))["warnings"], 0);
}

// --- messages --------------------------------------------------------------------------------

TEST(Hardening, MisspeltSubcommandsAndFlagsGetASuggestion) {
  const auto command = run("simulat --mission stop");
  EXPECT_EQ(command.code, 2);
  EXPECT_THAT(command.out, HasSubstr("'simulat': did you mean 'simulate'?"));
  const auto flag = run("simulate --misison stop");
  EXPECT_EQ(flag.code, 2);
  EXPECT_THAT(flag.out, HasSubstr("'--misison': did you mean '--mission'?"));
  const auto far = run("simulate --zzzzzz");
  EXPECT_EQ(far.code, 2);
  EXPECT_THAT(far.out, Not(HasSubstr("did you mean")));
}

TEST(Hardening, BrokenXmlIsExplainedInWords) {
  const auto unclosed = scratch("unclosed.xml");
  std::ofstream(unclosed) << "<?xml version=\"1.0\"?>\n<mission name=\"x\">\n"
                             "  <arena file=\"../arenas/open.xml\">\n"
                             "  <run robots=\"1\" duration=\"10\"/>\n</mission>\n";
  const auto r = run("validate " + unclosed.string());
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_THAT(r.out, HasSubstr("unclosed.xml:3: broken XML: element <arena> is not closed"));
  EXPECT_THAT(r.out, Not(HasSubstr("ErrorID")));
  const auto two = scratch("two-roots.xml");
  std::ofstream(two) << "<arena name=\"a\"><floor x_min=\"-1\" x_max=\"1\" y_min=\"-1\" "
                        "y_max=\"1\" colour=\"white\"/></arena>\n<arena name=\"b\"/>\n";
  const auto t = run("validate " + two.string());  // passed before
  EXPECT_EQ(t.code, 2) << t.out;
  EXPECT_THAT(t.out, HasSubstr("two-roots.xml:2: broken XML: a second root element <arena>"));
}

TEST(Hardening, ADuplicatedElementIsReportedOnce) {
  const auto dup = scratch("dup.xml");
  std::ofstream(dup) << "<arena name=\"a\">\n"
                        "<floor x_min=\"-1\" x_max=\"1\" y_min=\"-1\" y_max=\"1\" colour=\"white\"/>\n"
                        "<floor x_min=\"-1\" x_max=\"1\" y_min=\"-1\" y_max=\"1\" colour=\"white\"/>\n"
                        "</arena>\n";
  const auto r = run("validate " + dup.string());
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_THAT(r.out, HasSubstr("dup.xml:3: <floor> may appear only once inside <arena> (first at line 2)"));
  EXPECT_THAT(r.out, Not(HasSubstr("unknown attribute")));
  EXPECT_THAT(r.out, HasSubstr("1 problem\n"));
}

TEST(Hardening, AModelsFolderWithoutMissionsSaysSo) {
  const auto dir = scratch("no-models");
  fs::create_directories(dir);
  const auto r = run("simulate --models " + dir.string());
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_THAT(r.out, HasSubstr("holds no mission files"));
  EXPECT_THAT(r.out, Not(HasSubstr("known: ;")));
}

// --- design and irace-setup flags --------------------------------------------------------------

TEST(Hardening, DesignBudgetAndSeedAreCheckedBeforeTheRace) {
  const auto dir = scratch("design-flags");
  fs::remove_all(dir);
  // 0 evaluations, a mean cost of nan and an unevaluated best before.
  auto r = run("design --mission stop --budget 9223372036854775807 --out " + dir.string());
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_THAT(r.out, HasSubstr("'9223372036854775807' must be in [1, 1000000000]"));
  // Both became 2^64-1 before.
  for (const char* seed : {"-1", "18446744073709551616"}) {
    r = run("design --mission stop --budget 5000 --seed " + std::string(seed) + " --out " + dir.string());
    EXPECT_EQ(r.code, 2) << seed << ": " << r.out;
    EXPECT_THAT(r.out, HasSubstr("--seed '" + std::string(seed) +
                                 "': expected an integer in 0 .. 18446744073709551615"));
  }
  EXPECT_FALSE(fs::exists(dir));
  // Refused after the flags were read (a budget below irace's minimum, a model override out of
  // range): no folder, no design.json left behind. design.json was written before these checks.
  r = run("design --mission stop --budget 300 --out " + dir.string());
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_THAT(r.out, HasSubstr("below irace's minimum"));
  EXPECT_FALSE(fs::exists(dir)) << "a refused design left its folder";
  r = run("design --mission stop --budget 5000 --set epuck.body.mass=200 --out " + dir.string());
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_FALSE(fs::exists(dir)) << "a design refused for its models left its folder";
}

TEST(Hardening, IraceSetupWritesAbsolutePathsAndChecksItsBudget) {
  const auto dir = scratch("irace-rel");
  fs::remove_all(dir);
  fs::create_directories(dir / "work");
  const std::string models = HABANERO_MODELS_DIR;
  fs::copy_file(models + "/missions/stop.xml", dir / "work" / "stop.xml");
  fs::copy_file(models + "/arenas/octagon.xml", dir / "arenas-octagon.xml");
  {  // the copy's arena, relative to it
    std::ifstream in(dir / "work" / "stop.xml");
    std::string text((std::istreambuf_iterator<char>(in)), {});
    text.replace(text.find("../arenas/octagon.xml"), 21, "../arenas-octagon.xml");
    std::ofstream(dir / "work" / "stop.xml") << text;
  }
  fs::copy_file(models + "/floor/phormica.xml", dir / "work" / "floor.xml");
  // Relative paths, from the folder they are relative to.
  const std::string cd = "cd " + (dir / "work").string() + " && ";
  auto r = run("irace-setup --mission stop.xml --material floor.xml --budget 5000 --out ../setup", cd);
  ASSERT_EQ(r.code, 0) << r.out;  // --material was refused before
  std::ifstream runner(dir / "setup" / "target-runner");
  const std::string text((std::istreambuf_iterator<char>(runner)), {});
  EXPECT_THAT(text, HasSubstr("'--mission' '" + (dir / "work" / "stop.xml").string() + "'"));
  EXPECT_THAT(text, HasSubstr("'--material' '" + (dir / "work" / "floor.xml").string() + "'"));
  // The target runner works from the scenario's folder, as irace calls it (it failed before).
  const auto cost = habanero::test::run_shell(
      "cd " + (dir / "setup").string() + " && ./target-runner 1 1 7 " +
      (dir / "work" / "stop.xml").string() + " --nstates 1 --s0 1 --phe0 0");
  EXPECT_EQ(cost.code, 0) << cost.out;
  EXPECT_TRUE(habanero::core::parse_number(cost.out.substr(0, cost.out.find('\n'))).has_value())
      << cost.out;
  // irace stops at once on a budget below its minimum; it is refused up front.
  r = run("irace-setup --mission stop --budget 10 --out " + (dir / "small").string());
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_THAT(r.out, HasSubstr("--budget: 10 runs is below irace's minimum for the Habanero space"));
  EXPECT_FALSE(fs::exists(dir / "small"));
  // A broken model is found now, not at irace's first run.
  r = run("irace-setup --mission stop --budget 5000 --set epuck.body.mass=200 --out " +
          (dir / "bad").string());
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_THAT(r.out, HasSubstr("must be in [0.02, 2]"));
}

// --- data files --------------------------------------------------------------------------------

TEST(Hardening, CalibrationTablesWithABomOrCrLineEndsAreRead) {
  const auto dir = scratch("csv-dialects");
  fs::create_directories(dir);
  const std::string rows = "time_s,spot,irradiance_W_m2,g\n0,a,0,200\n";
  std::ofstream(dir / "bom.csv") << "\xEF\xBB\xBF" << rows;
  std::ofstream(dir / "cr.csv") << "time_s,spot,irradiance_W_m2,g\r0,a,0,200\r";
  for (const char* f : {"bom.csv", "cr.csv"}) {
    // Misread before: "unknown column '\xEF\xBB\xBFtime_s'", "no data rows after the header".
    const auto r = run("calibrate photochromic --data " + (dir / f).string() + " --out " +
                       (dir / (std::string(f) + ".xml")).string());
    EXPECT_THAT(r.out, Not(HasSubstr("unknown column"))) << f;
    EXPECT_THAT(r.out, Not(HasSubstr("no data rows"))) << f;
    // The one row was read (a fit that nothing constrains, but a fit).
    EXPECT_THAT(r.out, HasSubstr("1 residuals")) << f << ": " << r.out;
    // One residual, six parameters: rank deficient. The uncertainty analysis read past the
    // singular values (there is one) before: a heap overflow under AddressSanitizer.
    EXPECT_THAT(r.out, HasSubstr("condition inf: ILL-CONDITIONED")) << f << ": " << r.out;
  }
  // A bad value in a data table is bad data, not a bad model (the prefix said "invalid model").
  std::ofstream(dir / "bad.csv") << "time_s,spot,irradiance_W_m2,g\nsoon,a,0,200\n";
  const auto r = run("calibrate photochromic --data " + (dir / "bad.csv").string() + " --out " +
                     (dir / "bad.xml").string());
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_THAT(r.out, HasSubstr("habanero calibrate: invalid data:\n")) << r.out;
  EXPECT_THAT(r.out, HasSubstr("bad.csv:2:")) << r.out;
}

TEST(Hardening, AControllersLineThatIsNoControllerGetsAHint) {
  const auto file = scratch("controllers-hint.txt");
  std::ofstream(file) << "# controllers\nrandomwalk\n";
  auto r = run("evaluate --mission stop --controllers " + file.string() + " --seeds 1");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_THAT(r.out, HasSubstr("controllers-hint.txt:2: 'randomwalk' is not a controller; did you mean 'random-walk'?"));
  std::ofstream(file) << "exploration\n";
  r = run("evaluate --mission stop --controllers " + file.string() + " --seeds 1");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_THAT(r.out, HasSubstr(":1: 'exploration' is not a controller (one per line: an FSM string"));
}

TEST(Hardening, ValidateChecksAMissionsStartRegionAgainstItsArena) {
  const auto file = scratch("far-start.xml");
  std::ifstream in(std::string(HABANERO_MODELS_DIR) + "/missions/octagon.xml");
  std::string text((std::istreambuf_iterator<char>(in)), {});
  text.replace(text.find("../arenas/octagon.xml"),
               21, std::string(HABANERO_MODELS_DIR) + "/arenas/octagon.xml");
  const auto start = text.find("x=\"0\" y=\"0\" half_x");
  ASSERT_NE(start, std::string::npos);
  text.replace(start, 5, "x=\"5\"");
  std::ofstream(file) << text;
  const auto r = run("validate " + file.string());  // exit 0 before; simulate refused it
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_THAT(r.out, HasSubstr("<start>: the start region"));
  EXPECT_THAT(r.out, HasSubstr("reaches off the floor of arena"));
}

// `validate` accepts every shipped model file (moved here from tests/epuck: the check is the
// command's, apps/validate.h).
TEST(ShippedModels, AllValidate) {
  for (const char* f : {"physics.xml", "epuck.xml", "arenas/open.xml", "arenas/octagon.xml",
                        "missions/open.xml", "missions/octagon.xml"}) {
    const auto problems =
        habanero::app::validate_model_file(std::string(HABANERO_MODELS_DIR) + "/" + f);
    EXPECT_TRUE(problems.empty()) << f << ": " << (problems.empty() ? "" : problems[0]);
  }
}

}  // namespace
