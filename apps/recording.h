#pragma once
// Recordings of a run (docs/recordings.md): every control step's poses, FSM states, wheel
// commands, UV states, the arena's lights, the score so far and, for the physics profile, the
// paths the UV footprint was swept along, written as a ZIP archive of CSV tables and a JSON
// header that Python (zipfile) and R (unz) read without this program.
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "apps/mission_run.h"
#include "core/atomic_file.h"
#include "core/pose.h"
#include "sim/model_set.h"
#include "sim/run.h"
#include "sim/simulation.h"
#include "world/arena.h"

namespace habanero::app {

/// The recording format's version (recording.json "version"); readers refuse a newer one.
inline constexpr int kRecordingVersion = 1;

/// The tables of a recording (names in the archive).
inline constexpr const char* kRecordingHeader = "recording.json";
inline constexpr const char* kRecordingSteps = "steps.csv";
inline constexpr const char* kRecordingLights = "lights.csv";
inline constexpr const char* kRecordingScore = "score.csv";
inline constexpr const char* kRecordingUvPaths = "uv_paths.csv";

/// Collects a run a control step at a time and writes the archive at finish(). The output file
/// is opened at construction, so a path that cannot be written fails before the run; an
/// interrupted run leaves none.
class RecordingWriter {
 public:
  explicit RecordingWriter(const std::string& path);
  /// The state at t = 0, before the first control step.
  void start(const automode::SwarmSimulation& sim);
  /// After every control step: the controllers' states and the objective's value so far;
  /// `uv_paths` the sub-step poses of the step (physics profile, empty when nobody laid).
  void step(const automode::SwarmSimulation& sim, const std::vector<int>& states, double score,
            const std::vector<std::vector<core::Pose2>>& uv_paths);
  /// Makes the archive: recording.json is `header` with the format, the version and the
  /// arena added. commit() then renames it into place.
  void finish(nlohmann::json header, const world::ArenaModel& arena);
  void commit();

 private:
  void rows(const automode::SwarmSimulation& sim, const std::vector<int>* states);
  void lights(const automode::SwarmSimulation& sim);

  std::string path_;
  std::unique_ptr<core::AtomicFile> file_;
  std::ostringstream steps_, lights_, score_, uv_paths_;
  std::vector<world::LedColour> colour_;  // each block's colour last written
  long step_ = 0;
};

/// The provenance comment lines of a run's outputs: "# habanero COMMAND: mission ..., profile
/// ..., seed ..., noise ..., robots ..., model_hash ..." and "# model KIND HASH FILE" per file.
std::string run_provenance(const std::string& command, const ModelSet& models,
                           const PreparedRun& run, const RunSetup& setup);

/// What a recording's header says of a run (recording.json's keys but the format, the
/// version, the arena and the step count, which the writer adds): the models and where they
/// came from, the set-up, the controller, the result.
nlohmann::json recording_header(const ModelSet& models, const ModelSources& sources,
                                const RunSetup& setup, const PreparedRun& run,
                                const ControllerChoice& controller,
                                const automode::RunResult& result, const std::string& provenance);

/// The step observer that records the simulation it observes into `writer` (with the physics
/// profile's UV paths).
automode::StepObserver recording_observer(RecordingWriter& writer);

/// A recording read back: the header and the tables' text.
struct Recording {
  nlohmann::json header;
  std::string steps, lights, score, uv_paths;
};

/// Reads a recording; throws core::UsageError naming the file and what is wrong (not a ZIP
/// archive, a table missing, a newer version).
Recording read_recording(const std::string& path);

}  // namespace habanero::app
