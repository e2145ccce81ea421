#include "apps/evaluate.h"

#include <cctype>
#include <charconv>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <mutex>
#include <sstream>
#include <system_error>
#include <thread>

#include "apps/model_draws.h"
#include "apps/progress.h"
#include "apps/recording.h"
#include "apps/threads.h"
#include "automode/evopheromone.h"
#include "automode/fsm_string.h"
#include "core/error.h"
#include "core/format.h"
#include "core/model.h"

namespace habanero::app {

using core::csv_field;

const char* const kEvaluationHeader =
    "label,controller,seed,score,cost,warnings,mission,profile,model_hash,wall_seconds";

namespace {

// "LABEL: rest" with LABEL of [A-Za-z0-9_.-]+; "nn: FILE" stays a network line.
bool split_label(const std::string& text, std::string& label, std::string& rest) {
  const auto colon = text.find(':');
  if (colon == std::string::npos || colon == 0 || colon + 1 >= text.size() ||
      text[colon + 1] != ' ') {
    return false;
  }
  for (std::size_t i = 0; i < colon; ++i) {
    const char c = text[i];
    const bool ok = (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') ||
                    c == '_' || c == '.' || c == '-';
    if (!ok) return false;
  }
  if (text.compare(0, colon, "nn") == 0) return false;
  label = text.substr(0, colon);
  const auto first = text.find_first_not_of(" \t", colon + 1);
  rest = first == std::string::npos ? "" : text.substr(first);
  return true;
}

}  // namespace

std::vector<ControllerLine> read_controllers(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw core::UsageError("--controllers: cannot read '" + path + "'");
  std::vector<ControllerLine> out;
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) {
    const auto hash = line.find('#');
    if (hash != std::string::npos) line.erase(hash);
    const auto first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos) continue;
    const auto last = line.find_last_not_of(" \t\r");
    ControllerLine c;
    c.line = n;
    c.text = line.substr(first, last - first + 1);
    c.label = "line" + std::to_string(n);
    if (std::string label, rest; split_label(c.text, label, rest)) {
      if (rest.empty()) {
        throw core::UsageError(path + ":" + std::to_string(n) + ": label '" + label +
                               "' names no controller (LABEL: <controller>)");
      }
      c.label = label;
      c.text = rest;
    }
    for (const auto& other : out) {
      if (other.label == c.label) {
        throw core::UsageError(path + ":" + std::to_string(n) + ": label '" + c.label +
                               "' is already the label of line " + std::to_string(other.line) +
                               " (each controller's label is unique: it names its rows)");
      }
    }
    if (c.text == "random-walk") {
      c.choice.kind = ControllerChoice::Kind::kRandomWalk;
    } else if (c.text.rfind("nn:", 0) == 0) {
      // An EvoPheromone network file (e.g. a design's best.nn), relative to the controllers file.
      const auto start = c.text.find_first_not_of(" \t", 3);
      const std::string name = start == std::string::npos ? "" : c.text.substr(start);
      if (name.empty()) {
        throw core::UsageError(path + ":" + std::to_string(n) + ": nn: needs a network file");
      }
      std::filesystem::path file = name;
      if (file.is_relative()) file = std::filesystem::path(path).parent_path() / file;
      try {
        c.choice.kind = ControllerChoice::Kind::kNetwork;
        c.choice.network = automode::load_network(file);
      } catch (const std::exception& e) {
        throw core::UsageError(path + ":" + std::to_string(n) + ": " + e.what());
      }
    } else if (c.text.rfind("--", 0) != 0) {
      // Not an FSM string (which starts with --nstates): most likely a misspelt keyword.
      std::string letters;
      for (char ch : c.text)
        if (std::isalnum(static_cast<unsigned char>(ch)))
          letters += static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
      const bool walk = letters == "randomwalk" || letters == "rw" || letters == "random";
      throw core::UsageError(
          path + ":" + std::to_string(n) + ": '" + core::printable(c.text, 60) +
          "' is not a controller" +
          (walk ? "; did you mean 'random-walk'?"
                : " (one per line: an FSM string --nstates ..., random-walk or nn:FILE, each "
                  "optionally after 'LABEL: ')"));
    } else {
      try {
        c.choice.kind = ControllerChoice::Kind::kFsm;
        std::vector<std::string> ignored;
        c.choice.fsm = automode::parse_fsm(c.text, {}, &ignored);
        for (const std::string& w : ignored) {
          std::cerr << "habanero: warning: " << path << ":" << n << ": " << w << "\n";
        }
      } catch (const core::UsageError& e) {
        throw core::UsageError(path + ":" + std::to_string(n) + ": " + e.what());
      }
    }
    out.push_back(std::move(c));
  }
  if (out.empty()) {
    throw core::UsageError(path +
                           ": no controller (one per line: an FSM string, random-walk or nn:FILE)");
  }
  return out;
}

std::pair<std::uint64_t, std::uint64_t> parse_seed_range(const std::string& text,
                                                         const std::string& flag) {
  // Integers, not doubles: design instances are 64-bit seeds, and a double keeps only 53 bits
  // (2890028028148083096 became ...200, another run).
  auto number = [&](const std::string& raw) {
    const auto first = raw.find_first_not_of(' ');
    const auto last = raw.find_last_not_of(' ');
    const std::string s = first == std::string::npos ? "" : raw.substr(first, last - first + 1);
    std::uint64_t v = 0;
    const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
    if (s.empty() || ec != std::errc() || end != s.data() + s.size()) {
      throw core::UsageError(flag + " '" + text + "': '" + raw +
                             "' is not an integer in 0 .. 18446744073709551615 (expected A..B)");
    }
    return v;
  };
  const auto dots = text.find("..");
  const std::uint64_t a = number(text.substr(0, dots));
  const std::uint64_t b = dots == std::string::npos ? a : number(text.substr(dots + 2));
  if (b < a) throw core::UsageError(flag + " '" + text + "': the range is empty (B < A)");
  constexpr std::uint64_t kMaxSeeds = 100000000;  // a hundred million runs per controller
  if (b - a >= kMaxSeeds) {
    throw core::UsageError(flag + " '" + text + "': " + std::to_string(b - a) +
                           " + 1 seeds; at most " + std::to_string(kMaxSeeds) + " per run");
  }
  return {a, b};
}

std::filesystem::path recording_file(const std::filesystem::path& dir, const std::string& label,
                                     std::uint64_t seed) {
  // Labels are letters, digits, '_', '.' and '-' (split_label), unique in a file: file names.
  return dir / (label + "-seed" + std::to_string(seed) + ".zip");
}

EvaluationRow evaluate_one(const ModelSet& models, const RunSetup& base, const ControllerLine& line,
                           int controller, std::uint64_t seed, const std::atomic<bool>* stop,
                           const ModelSources* sources, const std::filesystem::path& record_file) {
  RunSetup setup = base;
  setup.seed = seed;
  const auto t0 = std::chrono::steady_clock::now();
  auto run = prepare_run(models, setup, line.choice.needs_camera());
  std::unique_ptr<RecordingWriter> recording;
  if (!record_file.empty()) {
    recording = std::make_unique<RecordingWriter>(record_file.string());
    recording->start(*run.sim);
  }
  const auto r = automode::run_mission(
      *run.sim, models.mission.objective, run.events, controller_factory(line.choice, models),
      setup.seed, run.steps, recording ? recording_observer(*recording) : nullptr, stop);
  if (recording) {
    ModelSources recorded = sources ? *sources : ModelSources{};
    recording->finish(recording_header(models, recorded, setup, run, line.choice, r,
                                       run_provenance("evaluate", models, run, setup)),
                      run.sim->arena());
    recording->commit();
  }
  EvaluationRow row;
  row.label = line.label;
  row.controller = controller;
  row.mission = models.scenario.name;
  row.profile = run.profile;
  row.model_hash = models.hash;
  row.seed = setup.seed;
  row.score = r.score;
  row.cost = r.cost;
  // As simulate's --json counts them: the run's numerical and health warnings, the models'
  // unusual values and the set-up's (a run ending before the mission's event).
  row.warnings = r.warnings + static_cast<int>(models.warnings.size() + run.warnings.size());
  row.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return row;
}

std::vector<EvaluationRow> run_evaluate(const EvaluateOptions& o) {
  check_jobs(o.jobs);
  const auto controllers = read_controllers(o.controllers_file);
  if (!o.record_dir.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(o.record_dir, ec);
    if (ec || !std::filesystem::is_directory(o.record_dir)) {
      throw core::UsageError("--record '" + o.record_dir.string() + "': cannot create the folder");
    }
  }
  ModelDraws draws(o.sources, o.perturb, o.perturb_seed, o.run.robots);
  const ModelSet& models = draws.base();
  for (const auto& w : models.warnings) std::cerr << "evaluate: warning: " << w << "\n";
  const std::uint64_t seeds = o.last_seed - o.first_seed + 1;
  const std::size_t total = controllers.size() * seeds;
  std::vector<EvaluationRow> rows(total);
  std::atomic<std::size_t> next{0}, done{0};
  std::mutex error_mutex;
  std::exception_ptr error;
  const auto started = std::chrono::steady_clock::now();
  ProgressLine line;

  auto worker = [&] {
    while (true) {
      const std::size_t k = next.fetch_add(1);
      if (k >= total) return;
      {
        std::lock_guard<std::mutex> lock(error_mutex);
        if (error) return;
      }
      try {
        if (o.stop && o.stop->load()) throw core::Interrupted();
        const std::uint64_t seed = o.first_seed + k % seeds;
        const std::string& label = controllers[k / seeds].label;
        const bool record =
            !o.record_dir.empty() && seed >= o.record_first && seed <= o.record_last;
        rows[k] = evaluate_one(
            *draws.for_instance(seed), o.run, controllers[k / seeds], static_cast<int>(k / seeds),
            seed, o.stop, &o.sources,
            record ? recording_file(o.record_dir, label, seed) : std::filesystem::path());
        const std::size_t d = done.fetch_add(1) + 1;
        if (o.progress) {
          const double el =
              std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
          const double eta = el / static_cast<double>(d) * static_cast<double>(total - d);
          std::lock_guard<std::mutex> lock(error_mutex);
          char text[160];
          std::snprintf(text, sizeof text, "evaluate: %zu/%zu runs, %.0f s elapsed, ETA %.0f s", d,
                        total, el, eta);
          line.show(text, d == total);
        }
      } catch (...) {
        std::lock_guard<std::mutex> lock(error_mutex);
        if (!error) error = std::current_exception();
        return;
      }
    }
  };
  std::string problem;
  run_on_threads(o.jobs, worker, &problem);
  if (!problem.empty()) std::cerr << "evaluate: warning: " << problem << "\n";
  if (error) std::rethrow_exception(error);
  return rows;
}

std::string evaluation_csv(const std::vector<EvaluationRow>& rows) {
  std::ostringstream out;
  out << kEvaluationHeader << '\n';
  out.precision(17);
  for (const auto& r : rows) {
    out << csv_field(r.label) << ',' << r.controller << ',' << r.seed << ',' << r.score << ','
        << r.cost << ',' << r.warnings << ',' << csv_field(r.mission) << ',' << csv_field(r.profile)
        << ',' << r.model_hash << ',' << r.wall_seconds << '\n';
  }
  return out.str();
}

}  // namespace habanero::app
