// Recordings (simulate --record, docs/recordings.md) and what replay makes of them.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "apps/recording.h"
#include "core/error.h"
#include "tests/apps/run_habanero.h"

namespace {

using ::testing::HasSubstr;
namespace fs = std::filesystem;
using habanero::test::run;

fs::path scratch(const std::string& name) {
  return habanero::test::scratch_file("recording", name);
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

long lines(const std::string& text) { return std::count(text.begin(), text.end(), '\n'); }

// A laying physics run: the recording's tables have a row per robot per step (and t = 0), a
// score per step, the UV paths of every sub-step; replay gives back the trace byte for byte;
// the same seed gives the same archive.
TEST(Recording, PhysicsRunReplaysItsTraceExactly) {
  const auto rec = scratch("laying.zip"), again = scratch("again.zip");
  const auto live = scratch("live.csv"), replayed = scratch("replayed.csv");
  const std::string args =
      "simulate --mission aggregation --fsm '--nstates 1 --s0 0 --rwm0 5 --phe0 2' --duration 3 "
      "--seed 7 --set physics.step.substep=0.02 ";
  const auto r = run(args + "--record " + rec.string() + " --trace " + live.string());
  ASSERT_EQ(r.code, 0) << r.out;
  ASSERT_EQ(run(args + "--record " + again.string()).code, 0);
  EXPECT_EQ(slurp(rec), slurp(again)) << "same seed, same archive";
  const auto rp = run("replay " + rec.string() + " --trace " + replayed.string() + " --json");
  ASSERT_EQ(rp.code, 0) << rp.out;
  EXPECT_EQ(slurp(live), slurp(replayed));
  const auto summary = nlohmann::json::parse(rp.out);
  EXPECT_EQ(summary["mission"], "aggregation");
  EXPECT_EQ(summary["steps"], 30);
  EXPECT_EQ(summary["version"], habanero::app::kRecordingVersion);

  const auto recording = habanero::app::read_recording(rec.string());
  const int robots = recording.header["robots"].get<int>();
  EXPECT_EQ(robots, 8);
  EXPECT_EQ(lines(recording.steps), 1 + robots * 31);  // header, t = 0 and 30 steps
  EXPECT_EQ(lines(recording.score), 1 + 30);
  EXPECT_THAT(recording.steps, HasSubstr(",0,9\n"));  // state 0, the thick trail
  // Every robot lays at every step: the step's start and each of the 5 sub-steps' ends (20 ms
  // sub-steps here; the shipped 100 ms sub-step gives 2 poses a step).
  EXPECT_EQ(lines(recording.uv_paths), 1 + robots * 30 * 6);
  EXPECT_EQ(recording.header["controller"]["kind"], "fsm");
  EXPECT_THAT(recording.header["provenance"].get<std::string>(),
              HasSubstr("# habanero simulate: mission aggregation, profile physics, seed 7"));
  EXPECT_FALSE(recording.header["arena"]["boxes"].empty());
}

// The STOP mission's light is a lights.csv row when it comes on; the abstract profile has no UV
// paths (its pheromone grid follows from the positions).
TEST(Recording, LightsAndTheAbstractProfile) {
  const auto rec = scratch("stop.zip");
  const auto r =
      run("simulate --mission stop --profile abstract --duration 100 --record " + rec.string());
  ASSERT_EQ(r.code, 0) << r.out;
  const auto recording = habanero::app::read_recording(rec.string());
  EXPECT_THAT(recording.lights, HasSubstr(",blue\n"));
  EXPECT_EQ(lines(recording.uv_paths), 1);  // the header only
  EXPECT_EQ(recording.header["profile"], "abstract");
}

// 8 robots laying a thick trail for 180 s, the most a physics run records: under 2 MB.
TEST(Recording, EightRobotsForThreeMinutesTakeUnderTwoMegabytes) {
  const auto rec = scratch("full.zip");
  const auto r =
      run("simulate --mission aggregation --fsm '--nstates 1 --s0 0 --rwm0 5 --phe0 2' "
          "--record " +
          rec.string());
  ASSERT_EQ(r.code, 0) << r.out;
  const auto bytes = fs::file_size(rec);
  RecordProperty("bytes", std::to_string(bytes));
  EXPECT_LT(bytes, 2'000'000u);
  EXPECT_GT(bytes, 100'000u);
}

// replay draws the snapshot and the video byte for byte as the live run wrote them, in both
// profiles: the physics floor dosed again along the recorded UV paths (5 sub-steps a step
// here), the abstract grid stamped again, the lights from lights.csv.
TEST(Recording, ReplayDrawsThePicturesOfTheLiveRun) {
  for (const std::string profile : {"physics", "abstract"}) {
    const auto rec = scratch(profile + ".zip");
    const auto live_png = scratch(profile + "-live.png"), live_mp4 = scratch(profile + "-live.mp4");
    const auto rep_png = scratch(profile + "-replay.png"),
               rep_mp4 = scratch(profile + "-replay.mp4");
    const auto r =
        run("simulate --mission decision-making --profile " + profile +
            " --fsm '--nstates 2 --s0 0 --rwm0 5 --phe0 2 --n0 1 --n0x0 0 --c0x0 0 "
            "--p0x0 0.05 --s1 1 --phe1 1 --n1 1 --n1x0 0 --c1x0 0 --p1x0 0.05' "
            "--duration 4 --seed 3 --set physics.step.substep=0.02 --quiet --record " +
            rec.string() + " --snapshot " + live_png.string() + " --video " + live_mp4.string());
    ASSERT_EQ(r.code, 0) << r.out;
    const auto rp = run("replay " + rec.string() + " --snapshot " + rep_png.string() + " --video " +
                        rep_mp4.string());
    ASSERT_EQ(rp.code, 0) << rp.out;
    EXPECT_THAT(rp.out, HasSubstr("replay: video, step 40/40"));
    EXPECT_EQ(slurp(live_png), slurp(rep_png)) << profile;
    EXPECT_EQ(slurp(live_mp4), slurp(rep_mp4)) << profile;
    EXPECT_GT(fs::file_size(rep_png), 10'000u);
  }
}

// Faded cells released during the run are released at the same steps in replay: the same
// pictures. A fast-fading floor and the largest white fraction, 0.01 (released 3.7 s after their
// last UV, checked every second), so that a released cell is visibly whiter than a kept one
// (2 % in green) and the pictures would differ if replay kept them.
TEST(Recording, ReplayReleasesFadedCellsAsTheLiveRunDid) {
  const auto rec = scratch("released.zip"), live = scratch("released-live.png"),
             replayed = scratch("released-replay.png");
  const std::string floor =
      " --set material.fading.fast_rate=2 --set material.fading.slow_rate=1"
      " --set physics.floor_field.white_fraction=0.01 --set physics.floor_field.release_interval=1"
      " --set physics.step.substep=0.02";
  const auto r =
      run("simulate --mission stop --robots 4 --fsm '--nstates 1 --s0 0 --rwm0 5 "
          "--phe0 2' --duration 15 --seed 2 --quiet --json --record " +
          rec.string() + " --snapshot " + live.string() + floor);
  ASSERT_EQ(r.code, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out.substr(r.out.find('{')));
  EXPECT_GT(j["floor_cells_released"].get<long>(), 1000) << r.out;
  EXPECT_GT(j["floor_cells_stored"].get<long>(), 0) << r.out;
  const auto rp = run("replay " + rec.string() + " --snapshot " + replayed.string());
  ASSERT_EQ(rp.code, 0) << rp.out;
  EXPECT_EQ(slurp(live), slurp(replayed));
}

// Pictures need the run's models: a model file changed since is refused, naming both hashes.
TEST(Recording, ReplayRefusesChangedModels) {
  const auto material = scratch("material.xml"), rec = scratch("models.zip");
  fs::copy_file(fs::path(HABANERO_MODELS_DIR) / "floor" / "phormica.xml", material,
                fs::copy_options::overwrite_existing);
  ASSERT_EQ(run("simulate --mission stop --duration 1 --material " + material.string() +
                " --record " + rec.string())
                .code,
            0);
  // The trace needs no models; the pictures do.
  EXPECT_EQ(run("replay " + rec.string() + " --trace " + scratch("t.csv").string()).code, 0);
  std::string text = slurp(material);
  const auto at = text.find("per_irradiance=\"");
  ASSERT_NE(at, std::string::npos);
  text.insert(text.find('"', at + 16), "1");  // 0.5 -> 0.51
  std::ofstream(material, std::ios::binary | std::ios::trunc) << text;
  const auto r = run("replay " + rec.string() + " --snapshot " + scratch("s.png").string());
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_THAT(r.out, HasSubstr("the model files have changed since the run was recorded"));
  EXPECT_FALSE(fs::exists(scratch("s.png")));
}

// --record-seeds alone (no folder to record into) and a reversed range are refused before any run.
TEST(Recording, RecordSeedsNeedARecordFolderAndARange) {
  const auto controllers = scratch("controllers-refused.txt");
  std::ofstream(controllers) << "walk: random-walk\n";
  const std::string base = "evaluate --mission stop --controllers " + controllers.string() +
                           " --seeds 1..3 --duration 3 --quiet ";
  const auto alone = run(base + "--record-seeds 2..2");
  EXPECT_EQ(alone.code, 2) << alone.out;
  EXPECT_THAT(alone.out, HasSubstr("--record-seeds needs --record DIR"));
  const auto dir = scratch("evaluate-refused-recordings");
  fs::remove_all(dir);
  const auto reversed = run(base + "--record " + dir.string() + " --record-seeds 3..2");
  EXPECT_EQ(reversed.code, 2) << reversed.out;
  EXPECT_THAT(reversed.out, HasSubstr("--record-seeds '3..2': the range is empty (B < A)"));
  EXPECT_FALSE(fs::exists(dir) && !fs::is_empty(dir)) << "a refused command recorded runs";
}

// evaluate --record keeps the chosen seeds' runs, a file per controller and seed, each the
// run the CSV scored (replay's trace is simulate's on that seed); gap keeps them per model.
TEST(Recording, EvaluateAndGapRecordChosenSeeds) {
  const auto dir = scratch("evaluate-recordings"), controllers = scratch("controllers.txt");
  fs::remove_all(dir);
  std::ofstream(controllers)
      << "walk: random-walk\nlay-thick: --nstates 1 --s0 0 --rwm0 5 --phe0 2\n";
  const auto r =
      run("evaluate --mission stop --controllers " + controllers.string() +
          " --seeds 1..3 --record " + dir.string() + " --record-seeds 2..2 --duration 3 --quiet");
  ASSERT_EQ(r.code, 0) << r.out;
  std::vector<std::string> files;
  for (const auto& e : fs::directory_iterator(dir)) files.push_back(e.path().filename().string());
  std::sort(files.begin(), files.end());
  EXPECT_EQ(files, (std::vector<std::string>{"lay-thick-seed2.zip", "walk-seed2.zip"}));
  const auto recording = habanero::app::read_recording((dir / "lay-thick-seed2.zip").string());
  // The CSV's row of that run: controller 1, seed 2.
  const auto row = r.out.find("lay-thick,1,2,");
  ASSERT_NE(row, std::string::npos) << r.out;
  EXPECT_EQ(std::stod(r.out.substr(row + 14)), recording.header["score"].get<double>());
  const auto replayed = scratch("evaluate-replayed.csv"), live = scratch("evaluate-live.csv");
  ASSERT_EQ(
      run("replay " + (dir / "lay-thick-seed2.zip").string() + " --trace " + replayed.string())
          .code,
      0);
  ASSERT_EQ(run("simulate --mission stop --fsm '--nstates 1 --s0 0 --rwm0 5 --phe0 2' --seed 2 "
                "--duration 3 --trace " +
                live.string())
                .code,
            0);
  const auto body = [](const std::string& text) { return text.substr(text.find('\n')); };
  EXPECT_EQ(body(slurp(live)), body(slurp(replayed)));  // all but "# habanero simulate|evaluate"
  EXPECT_THAT(slurp(replayed), HasSubstr("# habanero evaluate: mission stop"));

  const auto study = scratch("gap-recordings");
  fs::remove_all(study);
  const auto g = run("gap --mission stop --profile abstract --controllers " + controllers.string() +
                     " --perturb " + HABANERO_MODELS_DIR +
                     "/perturbations/mild.xml --count 1 --seeds 1..2 --record-seeds 2..2 "
                     "--duration 3 --quiet --out " +
                     study.string());
  ASSERT_EQ(g.code, 0) << g.out;
  for (const char* model : {"design", "reality-001"}) {
    for (const char* file : {"walk-seed2.zip", "lay-thick-seed2.zip"}) {
      EXPECT_TRUE(fs::exists(study / "recordings" / model / file)) << model << "/" << file;
    }
    EXPECT_FALSE(fs::exists(study / "recordings" / model / "walk-seed1.zip"));
  }
}

TEST(Recording, BadRecordingsAreRefusedPrecisely) {
  const auto text = scratch("not-a-zip.zip");
  std::ofstream(text) << "hello\n";
  auto r = run("replay " + text.string());
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.out, HasSubstr("not-a-zip.zip: not a recording"));
  // A recording of a newer format: refused, naming both versions.
  const auto rec = scratch("newer.zip");
  ASSERT_EQ(run("simulate --mission stop --duration 1 --record " + rec.string()).code, 0);
  r = habanero::test::run_shell("cd " + rec.parent_path().string() +
                                " && unzip -o -q newer.zip recording.json && sed -i "
                                "'s/\"version\": 1/\"version\": 99/' recording.json && zip -q "
                                "newer.zip recording.json");
  if (r.code == 0) {
    r = run("replay " + rec.string());
    EXPECT_EQ(r.code, 2);
    EXPECT_THAT(r.out, HasSubstr("recording format version 99"));
  } else {
    GTEST_SKIP() << "zip/unzip not installed: " << r.out;
  }
}

}  // namespace
