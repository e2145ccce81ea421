// The `habanero` command line. Results go to stdout (JSON with --json), logs to stderr.
// Exit codes: 0 success, 2 bad input (flags, model files, overrides), 1 internal error.
#include <CLI/CLI.hpp>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <thread>
#include <cerrno>
#include <cstring>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <charconv>
#include <cmath>
#include <csignal>
#include <iostream>
#include <memory>
#include <optional>
#include <tuple>

#include "core/allocator.h"
#include "apps/design.h"
#include "apps/evaluate.h"
#include "apps/gap.h"
#include "apps/irace.h"
#include "apps/mission_run.h"
#include "apps/model_draws.h"
#include "sim/model_set.h"
#include "apps/validate.h"
#include "apps/realities.h"
#include "apps/report.h"
#include "apps/score.h"
#include "core/atomic_file.h"
#include "core/simd.h"
#include "apps/simulate.h"
#include "automode/fsm_string.h"
#include "core/error.h"
#include "core/format.h"

namespace {

using habanero::core::UsageError;

// Set by SIGINT/SIGTERM; long runs poll it and unwind so no output is left half-written.
std::atomic<bool> g_stop{false};
extern "C" void on_signal(int) { g_stop.store(true); }

// Runs poll g_stop once per control step, but not every phase polls it (building a world,
// loading, a long single step). A signal must stop every command within a second: if the
// command has not unwound 0.8 s after it, this thread removes the live temporaries and exits
// with the same code 130.
void start_stop_watchdog() {
  std::thread([] {
    while (!g_stop.load()) std::this_thread::sleep_for(std::chrono::milliseconds(20));
    std::this_thread::sleep_for(std::chrono::milliseconds(800));
    habanero::core::remove_live_temporaries();
    static const char message[] = "habanero: interrupted; partial outputs removed\n";
    (void)!::write(2, message, sizeof message - 1);
    ::_exit(130);
  }).detach();
}

/// Parses "a,b[,c...]" into exactly n finite numbers; throws UsageError naming the flag.
std::vector<double> parse_list(const std::string& flag, const std::string& text, std::size_t n,
                               const char* shape) {
  std::vector<double> out;
  std::size_t start = 0;
  while (true) {
    const auto comma = text.find(',', start);
    const auto item = text.substr(start, comma == std::string::npos ? comma : comma - start);
    const auto v = habanero::core::parse_number(item);
    if (!v) {
      throw UsageError(flag + " '" + text + "': '" + item + "' is not a number (expected " +
                       shape + ")");
    }
    out.push_back(*v);
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  if (out.size() != n) {
    throw UsageError(flag + " '" + text + "': expected " + std::to_string(n) + " numbers (" +
                     shape + "), got " + std::to_string(out.size()));
  }
  return out;
}

std::uint64_t parse_seed(const std::string& text) {
  std::uint64_t v = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (text.empty() || ec != std::errc() || end != text.data() + text.size()) {
    throw UsageError("--seed '" + text + "': expected an integer in 0 .. 18446744073709551615");
  }
  return v;
}

// A CLI11 check of a number in `range` (finite; a whole number when `integer`), run on the
// text before conversion, so "nan", "inf" and "1e400" are refused; the message states the rule
// in words ("'0' must be >= 1"), not CLI11's 300-digit bounds.
CLI::Validator number_in(const habanero::core::Range& range, bool integer = false) {
  std::string rule = range.describe();
  if (rule.starts_with("must be ")) rule = rule.substr(8);
  return CLI::Validator(
      [range, integer](std::string& text) -> std::string {
        const auto v = habanero::core::parse_number(text);
        if (!v) return "'" + text + "' is not a finite number";
        if (integer && *v != std::floor(*v)) return "'" + text + "' is not a whole number";
        if (!range.contains(*v)) return "'" + text + "' " + range.describe();
        return {};
      },
      (integer ? "INTEGER " : "NUMBER ") + rule);
}
CLI::Validator count_in(int lo, int hi) {
  return number_in(habanero::core::Range::between(lo, hi), true);
}
// Run lengths: (0, kMaxDuration] of simulated time.
CLI::Validator duration_check() {
  return number_in({0.0, habanero::app::kMaxDuration, true, false});
}

// Levenshtein distance, for "did you mean" hints.
std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] != b[j - 1] ? 1u : 0u)});
      diagonal = up;
    }
  }
  return row[b.size()];
}

// The closest of `names` to `word` when close enough to be a typo (at most 2 edits, and fewer
// than half the word), else empty.
std::string closest(const std::string& word, const std::vector<std::string>& names) {
  std::string best;
  std::size_t best_distance = std::max<std::size_t>(1, std::min<std::size_t>(2, word.size() / 2));
  for (const auto& n : names) {
    const std::size_t d = edit_distance(word, n);
    if (d <= best_distance && (best.empty() || d < best_distance)) {
      best = n;
      best_distance = d;
    }
  }
  return best;
}

// "did you mean" for a misspelt subcommand or flag of the command line that failed to parse.
std::vector<std::string> suggestions(CLI::App& app, int argc, char** argv) {
  std::vector<std::string> commands;
  for (const auto* sub : app.get_subcommands({})) commands.push_back(sub->get_name());
  std::vector<std::string> out;
  if (argc < 2) return out;
  const std::string first = argv[1];
  CLI::App* sub = nullptr;
  for (auto* c : app.get_subcommands({})) {
    if (c->get_name() == first) sub = c;
  }
  if (sub == nullptr) {
    if (!first.starts_with("-")) {
      if (const auto c = closest(first, commands); !c.empty()) {
        out.push_back("'" + first + "': did you mean '" + c + "'?");
      }
    }
    return out;
  }
  if (sub->get_prefix_command()) return out;  // calibrate: its own program checks the rest
  std::vector<std::string> flags = {"--help"};
  for (const auto* o : sub->get_options()) {
    for (const auto& l : o->get_lnames()) flags.push_back("--" + l);
  }
  for (int i = 2; i < argc; ++i) {
    std::string a = argv[i];
    if (a == "--") break;
    if (!a.starts_with("--")) continue;
    if (const auto eq = a.find('='); eq != std::string::npos) a.resize(eq);
    if (std::find(flags.begin(), flags.end(), a) != flags.end()) continue;
    if (const auto c = closest(a, flags); !c.empty()) {
      out.push_back("'" + a + "': did you mean '" + c + "'?");
    }
  }
  return out;
}

// The run flags of evaluate, design, target-runner, irace-setup and gap: one definition.
struct RunFlagOptions {
  CLI::Option* robots = nullptr;
  CLI::Option* duration = nullptr;
};
RunFlagOptions add_run_flags(CLI::App* cmd, std::string& profile, std::string& noise, int& robots,
                             double& duration, const char* profile_help = "Fidelity profile") {
  cmd->add_option("--profile", profile, profile_help)->capture_default_str();
  cmd->add_option("--noise", noise, "Sensor and actuator noise")
      ->check(CLI::IsMember({"on", "off"}))
      ->capture_default_str();
  RunFlagOptions o;
  o.robots = cmd->add_option("--robots", robots, "Number of robots (default: the mission's)")
                 ->check(count_in(1, 1000));
  o.duration = cmd->add_option("--duration", duration, "Run length, s (default: the mission's)")
                   ->check(duration_check());
  return o;
}

void add_model_options(CLI::App* cmd, habanero::app::ModelSources& src) {
  cmd->add_option("--models", src.models_dir, "Folder of model files")->check(CLI::ExistingDirectory);
  cmd->add_option("--robot", src.robot_file, "Robot model file (default models/epuck.xml)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--physics", src.physics_file, "Physics model file (default models/physics.xml)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--material", src.material_file,
                  "Photochromic floor material file (default models/floor/phormica.xml)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--set", src.overrides,
                  "Override a model parameter, PATH=VALUE (e.g. epuck.wheels.radius=0.0205); "
                  "repeatable")
      ->type_name("PATH=VALUE");
}

}  // namespace

int main(int argc, char** argv) {
  habanero::core::keep_freed_memory();  // core/allocator.h: campaigns run many simulations
  if (const std::string problem = habanero::core::simd::environment_problem(); !problem.empty()) {
    std::fprintf(stderr, "habanero: %s\n", problem.c_str());
    return 2;
  }
  CLI::App app{"Habanero: physics-accurate simulation and automatic design of pheromone-laying "
               "e-puck swarms"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "habanero 0.1.0");

  // simulate
  habanero::app::SimulateOptions sim;
  std::string wheels = "0,0", pose, noise = "on";
  bool json = false;
  int robots = 0;
  double duration = 0;
  auto* s = app.add_subcommand("simulate", "Run one simulation");
  s->add_option("--mission", sim.sources.mission, "Mission name or file (open, octagon, ...)")
      ->capture_default_str();
  add_model_options(s, sim.sources);
  auto* robots_opt = s->add_option("--robots", robots, "Number of robots (default: the mission's)")
                         ->check(count_in(1, 1000));
  auto* duration_opt =
      s->add_option("--duration", duration, "Run length in seconds (default: the mission's)")
          ->check(duration_check());
  std::string seed = "1";
  s->add_option("--seed", seed, "Master seed of all random streams (0 .. 2^64-1)")
      ->capture_default_str();
  s->add_option("--noise", noise, "Sensor and actuator noise")
      ->check(CLI::IsMember({"on", "off"}))
      ->capture_default_str();
  auto* wheels_opt =
      s->add_option("--wheels", wheels, "Built-in controller: constant wheel speeds L,R in m/s")
          ->capture_default_str();
  s->add_option("--pose", pose, "Start pose of robot 0: x,y,yaw (m, m, rad)");
  s->add_option("--trace", sim.trace_file, "Write a CSV trace (t,robot,x,y,z,yaw,pitch,roll,"
                                           "v_left,v_right) per robot per control step");
  std::string uv = "none";
  double uv_for = -1;
  auto* uv_opt = s->add_option("--uv", uv, "Built-in controller: UV module none|thin|thick")
      ->check(CLI::IsMember({"none", "thin", "thick"}))
      ->capture_default_str();
  auto* uv_for_opt =
      s->add_option("--uv-for", uv_for, "Keep the UV module on for the first SEC seconds only")
          ->check(number_in(habanero::core::Range::non_negative()));
  s->add_option("--tracking-out", sim.tracking_out,
                "Write the run as a tracking log (time_s,robot,x_m,y_m,yaw_rad,v_left_m_s,"
                "v_right_m_s), as `score` and `calibrate motion` read it");
  s->add_option("--events-out", sim.events_out,
                "Write the mission's events as `score --events` reads them (STOP's light)");
  s->add_option("--video", sim.video, "Write a top-down MP4 of the run (30 frames/s, 3x real time)");
  s->add_option("--snapshot", sim.snapshot, "Write a top-down PNG of the end of the run");
  s->add_option("--floor-out", sim.floor_out,
                "Write the floor's coloured fraction at the end as a 16-bit PNG, a pixel a cell");
  s->add_option("--camera-dump", sim.camera_dump, "Write camera images into this folder");
  s->add_option("--camera-robot", sim.camera_robot, "Robot whose camera is dumped")
      ->check(count_in(0, 999))
      ->capture_default_str();
  s->add_option("--camera-every", sim.camera_every, "Dump every N control steps")
      ->check(count_in(1, 100000))
      ->capture_default_str();
  s->add_flag("--json", json, "Print the result as one JSON object on stdout");
  std::string fsm, controller = "wheels", profile = "physics";
  bool legacy_waggle = false;
  auto* fsm_opt =
      s->add_option("--fsm", fsm, "Control software: an AutoMoDe FSM string (quote it)");
  std::string nn;
  auto* nn_opt = s->add_option("--nn", nn, "Control software: an EvoPheromone network file")
      ->check(CLI::ExistingFile);
  auto* controller_opt =
      s->add_option("--controller", controller, "Built-in controller: wheels or random-walk")
          ->check(CLI::IsMember({"wheels", "random-walk"}));
  s->add_option("--profile", profile, "Fidelity profile: physics or abstract")
      ->capture_default_str();
  s->add_flag("--legacy-waggle", legacy_waggle,
              "Waggle spins for ever as in the original code (default: the paper's random "
              "periods)");

  // evaluate
  habanero::app::EvaluateOptions ev;
  std::string ev_seeds = "1..10", ev_noise = "on", ev_profile = "physics";
  int ev_robots = 0;
  double ev_duration = 0;
  auto* ev_cmd = app.add_subcommand("evaluate", "Run controllers of a file on a range of seeds");
  ev_cmd->add_option("--mission", ev.sources.mission, "Mission name or file")->required();
  ev_cmd->add_option("--controllers", ev.controllers_file,
                "File with one controller per line: an FSM string, random-walk, or nn:FILE (an EvoPheromone network, relative to this file); # comments")
      ->required();
  ev_cmd->add_option("--seeds", ev_seeds, "Seed range A..B (inclusive)")->capture_default_str();
  ev_cmd->add_option("-j,--jobs", ev.jobs, "Parallel runs (threads), 1 .. 256")
      ->capture_default_str();
  ev_cmd->add_option("--out", ev.out, "CSV file (default: stdout)");
  const auto ev_run = add_run_flags(ev_cmd, ev_profile, ev_noise, ev_robots, ev_duration,
                                    "Fidelity profile: physics, abstract or a file");
  auto* ev_robots_opt = ev_run.robots;
  auto* ev_duration_opt = ev_run.duration;
  bool ev_quiet = false;
  ev_cmd->add_flag("--quiet", ev_quiet, "No progress on stderr");
  ev_cmd->add_option("--perturb", ev.perturb,
                     "Draw every run's model from this perturbation file (keyed by the run's seed)")
      ->check(CLI::ExistingFile);
  std::string ev_perturb_seed = "1";
  ev_cmd->add_option("--perturb-seed", ev_perturb_seed, "Seed of the model draws")
      ->capture_default_str();
  add_model_options(ev_cmd, ev.sources);

  // design
  habanero::app::DesignOptions de;
  std::string de_profile = "physics", de_noise = "on", de_resume;
  int de_robots = 0;
  double de_duration = 0;
  bool de_quiet = false;
  auto* d = app.add_subcommand("design", "Design control software automatically (Iterated F-race)");
  auto* de_mission_opt = d->add_option("--mission", de.sources.mission, "Mission name or file");
  d->add_option("--method", de.method,
                "habanero (Iterated F-race over the AutoMoDe space) or evopheromone (EvoStick)")
      ->capture_default_str();
  d->add_option("--budget", de.budget, "Simulation runs, never exceeded (1 .. 10^9)")
      ->check(count_in(1, 1000000000))
      ->capture_default_str();
  std::string de_seed = "1";
  d->add_option("--seed", de_seed, "Seed of the design (0 .. 2^64-1)")->capture_default_str();
  d->add_option("-j,--jobs", de.jobs, "Parallel runs (threads), 1 .. 256")
      ->capture_default_str();
  auto* de_out_opt = d->add_option("--out", de.out, "Output folder");
  d->add_option("--resume", de_resume,
                "Continue the design in this folder (with its design.json's options; other "
                "design flags must agree with it, only -j may differ)");
  const auto de_run = add_run_flags(d, de_profile, de_noise, de_robots, de_duration);
  auto* de_robots_opt = de_run.robots;
  auto* de_duration_opt = de_run.duration;
  d->add_flag("--quiet", de_quiet, "No progress bar");
  d->add_option("--perturb", de.perturb,
                "Noise injection: draw every simulation's model from this perturbation file "
                "(the instance fixes the seed and the model)")
      ->check(CLI::ExistingFile);
  std::string de_perturb_seed = "1";
  d->add_option("--perturb-seed", de_perturb_seed, "Seed of the model draws (0 .. 2^64-1)")
      ->capture_default_str();
  add_model_options(d, de.sources);

  // target-runner and irace-setup
  habanero::app::ModelSources tr_sources;
  habanero::app::RunSetup tr_setup;
  std::string tr_noise = "on", tr_profile = "physics";
  int tr_robots = 0;
  double tr_duration = 0;
  std::vector<std::string> tr_args;
  auto* tr = app.add_subcommand(
      "target-runner",
      "irace's target runner: [mission options] -- <config id> <instance id> <seed> "
      "<instance> <switches...>; prints only the cost (to minimise)");
  tr->add_option("--mission", tr_sources.mission, "Mission (when the instance is '-')");
  const auto tr_run = add_run_flags(tr, tr_profile, tr_noise, tr_robots, tr_duration);
  auto* tr_robots_opt = tr_run.robots;
  auto* tr_duration_opt = tr_run.duration;
  add_model_options(tr, tr_sources);
  std::filesystem::path tr_perturb;
  std::string tr_perturb_seed = "1";
  tr->add_option("--perturb", tr_perturb, "Draw the run's model from this perturbation file")
      ->check(CLI::ExistingFile);
  tr->add_option("--perturb-seed", tr_perturb_seed, "Seed of the model draws");
  tr->add_option("args", tr_args, "irace's arguments, after --");

  habanero::app::IraceSetupOptions is;
  std::string is_profile = "physics", is_noise = "on";
  int is_robots = 0;
  double is_duration = 0;
  std::string is_seed = "1";
  habanero::app::ModelSources is_sources;
  auto* irs = app.add_subcommand("irace-setup",
                                 "Write an irace 3.5 scenario, parameters file and target runner");
  irs->add_option("--mission", is.mission, "Mission name or file")->required();
  irs->add_option("--out", is.out, "Folder to write")->required();
  irs->add_option("--budget", is.budget, "irace's maxExperiments (simulation runs, 1 .. 10^9)")
      ->check(count_in(1, 1000000000))
      ->capture_default_str();
  irs->add_option("--seed", is_seed, "irace's seed (0 .. 2^64-1)")->capture_default_str();
  irs->add_option("--parallel", is.parallel, "irace's parallel runs (1 .. 256)")
      ->check(count_in(1, 256))
      ->capture_default_str();
  const auto is_run = add_run_flags(irs, is_profile, is_noise, is_robots, is_duration);
  auto* is_robots_opt = is_run.robots;
  auto* is_duration_opt = is_run.duration;
  add_model_options(irs, is_sources);
  std::filesystem::path is_perturb;
  std::string is_perturb_seed = "1";
  irs->add_option("--perturb", is_perturb, "Noise injection: the target runner draws every run's "
                                           "model from this perturbation file")
      ->check(CLI::ExistingFile);
  irs->add_option("--perturb-seed", is_perturb_seed, "Seed of the model draws");

  // calibrate: a separate program (apps/calibrate_main.cpp says why), executed with the rest of
  // the command line.
  auto* cal = app.add_subcommand(
      "calibrate", "Fit the floor (photochromic) or the e-puck's motion (motion) to recorded "
                   "data: habanero calibrate photochromic|motion --data FILE --out MODEL.xml "
                   "[--report DIR] (--help after the kind for all options)");
  cal->prefix_command();
  cal->set_help_flag();

  // realities
  habanero::app::RealitiesOptions re;
  std::string re_seed = "1";
  auto* rea = app.add_subcommand(
      "realities", "Write pseudo-realities: model folders drawn from a perturbation file");
  rea->add_option("--perturb", re.perturb, "Perturbation file (docs/perturbations.md)")
      ->required()
      ->check(CLI::ExistingFile);
  rea->add_option("--count", re.count, "Number of realities, 1 .. 100000")
      ->check(count_in(1, 100000))
      ->capture_default_str();
  rea->add_option("--seed", re_seed, "Seed of the draws (0 .. 2^64-1)")->capture_default_str();
  rea->add_option("--out", re.out, "Output folder (new; --force replaces one this command wrote)")
      ->required();
  rea->add_option("--models", re.models_dir, "Folder of the model files to perturb")
      ->check(CLI::ExistingDirectory);
  rea->add_option("--robots", re.robots,
                  "With scope=\"robot\" entries: robots that get their own model (default: the "
                  "most any mission starts with)")
      ->check(count_in(1, 1000));
  rea->add_flag("--force", re.force, "Replace an existing output folder of realities");

  // gap
  habanero::app::GapOptions ga;
  std::string ga_seeds = "1..10", ga_noise = "on", ga_profile = "physics", ga_realities_seed = "1";
  int ga_robots = 0;
  double ga_duration = 0;
  bool ga_quiet = false;
  auto* gap = app.add_subcommand(
      "gap", "Run controllers in the design model and in pseudo-realities; report the gap");
  gap->add_option("--mission", ga.sources.mission, "Mission name or file")->required();
  gap->add_option("--controllers", ga.controllers_file,
                  "Controllers file (as evaluate's: 'label: <controller>' lines)")
      ->required()
      ->check(CLI::ExistingFile);
  auto* ga_realities_opt = gap->add_option("--realities", ga.realities_dir,
                                           "Folder written by `habanero realities`")
                               ->check(CLI::ExistingDirectory);
  auto* ga_perturb_opt = gap->add_option("--perturb", ga.perturb,
                                         "Perturbation file: draw the realities into OUT/realities")
                             ->check(CLI::ExistingFile);
  gap->add_option("--count", ga.count, "Realities to draw with --perturb")->check(count_in(1, 100000));
  gap->add_option("--real", ga.real_runs,
                  "Scored real runs: a CSV label,seed,tracking[,events] (the model 'real')")
      ->check(CLI::ExistingFile);
  gap->add_option("--realities-seed", ga_realities_seed, "Seed of the draws with --perturb")
      ->capture_default_str();
  gap->add_option("--seeds", ga_seeds, "Run seeds A..B, the same in every model")
      ->capture_default_str();
  gap->add_option("-j,--jobs", ga.jobs, "Parallel runs (threads), 1 .. 256")->capture_default_str();
  gap->add_option("--out", ga.out, "Output folder")->required();
  gap->add_flag("--resume", ga.resume, "Continue the study in --out (same options)");
  const auto ga_run =
      add_run_flags(gap, ga_profile, ga_noise, ga_robots, ga_duration, "Fidelity profile of every model");
  auto* ga_robots_opt = ga_run.robots;
  auto* ga_duration_opt = ga_run.duration;
  gap->add_flag("--quiet", ga_quiet, "No progress on stderr");
  add_model_options(gap, ga.sources);
  ga_realities_opt->excludes(ga_perturb_opt);

  // score
  habanero::app::ScoreOptions sc;
  double sc_duration = 0, sc_start = 0;
  bool sc_json = false;
  auto* score = app.add_subcommand("score", "Score a recorded run (a tracking log) with a mission's objective");
  score->add_option("--mission", sc.sources.mission, "Mission name or file")->required();
  score->add_option("--tracking", sc.tracking, "Tracking log (docs/calibration.md, section 1.3)")
      ->required()
      ->check(CLI::ExistingFile);
  score->add_option("--events", sc.events, "What the arena logged (event,time_s[,block]: stop)")
      ->check(CLI::ExistingFile);
  auto* sc_duration_opt = score->add_option("--duration", sc_duration,
                                            "Run length, s (default: the mission's)")
                              ->check(duration_check());
  auto* sc_start_opt = score->add_option("--start", sc_start,
                                         "The log's time of the run's start, s (default: its first)");
  score->add_flag("--json", sc_json, "Print the result as one JSON object");
  add_model_options(score, sc.sources);

  // report
  habanero::app::ReportOptions rp;
  auto* report = app.add_subcommand(
      "report", "Box plots, paired Wilcoxon tests and Friedman ranks from evaluate and gap CSVs");
  report->add_option("--design", rp.design, "evaluate CSV of the design model (repeatable)")
      ->check(CLI::ExistingFile);
  report->add_option("--reality", rp.reality,
                     "evaluate CSV of reality: another profile, a pseudo-reality, real runs (repeatable)")
      ->check(CLI::ExistingFile);
  report->add_option("--gap", rp.gaps, "gap study folder (repeatable)")->check(CLI::ExistingPath);
  report->add_option("--out", rp.out, "Output folder")->required();
  report->add_flag("--force", rp.force, "Replace an existing report in --out");

  // validate
  std::vector<std::string> validate_files;
  auto* v = app.add_subcommand("validate", "Check model files and report every problem found");
  v->add_option("files", validate_files,
                "Model files (physics, epuck, material, uv_module, camera, profile, arena, "
                "mission) or perturbation files")
      ->required();

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "habanero: " << e.what() << "\n";
    for (const auto& hint : suggestions(app, argc, argv)) std::cerr << "habanero: " << hint << "\n";
    std::cerr << "Run with --help for more information.\n";
    return 2;
  }

  // Results go to stdout: a write that fails there (--json > /dev/full) must not exit 0.
  std::atexit([] {
    std::cout.flush();
    if (!std::cout) {
      static const char message[] =
          "habanero: cannot write the result to stdout (I/O error: disk full?)\n";
      (void)!::write(2, message, sizeof message - 1);
      ::_exit(2);
    }
  });
  habanero::core::remove_temporaries_on_fatal_signals();
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  start_stop_watchdog();
  try {
    if (*s) {
      sim.stop = &g_stop;
      auto& c = sim.controller;
      const auto w = parse_list("--wheels", wheels, 2, "L,R in m/s");
      c.left = w[0];
      c.right = w[1];
      c.uv_leds = uv == "thick" ? 9 : uv == "thin" ? 3 : 0;
      if (uv_for >= 0) c.uv_for = uv_for;
      if (static_cast<int>(static_cast<bool>(*fsm_opt)) +
              static_cast<int>(static_cast<bool>(*nn_opt)) +
              static_cast<int>(static_cast<bool>(*controller_opt)) > 1) {
        throw UsageError("--fsm, --nn and --controller exclude each other");
      }
      if (*fsm_opt && fsm.find_first_not_of(" \t\n") == std::string::npos) {
        throw UsageError("--fsm '" + fsm + "': empty FSM string (expected e.g. \"--nstates 1 "
                         "--s0 0\"; --controller random-walk or --wheels L,R for the built-in "
                         "controllers)");
      }
      // --wheels, --uv and --uv-for configure the built-in wheels controller only.
      const bool wheels_controller = !*fsm_opt && !*nn_opt && controller == "wheels";
      if (!wheels_controller) {
        const char* other = *fsm_opt ? "--fsm" : *nn_opt ? "--nn" : "--controller random-walk";
        for (const auto& [given, flag] : {std::pair{static_cast<bool>(*wheels_opt), "--wheels"},
                                          std::pair{static_cast<bool>(*uv_opt), "--uv"},
                                          std::pair{static_cast<bool>(*uv_for_opt), "--uv-for"}}) {
          if (given) {
            throw UsageError(std::string(flag) + " sets the built-in wheels controller and " +
                             "cannot be combined with " + other + " (the controller decides)");
          }
        }
      }
      if (!nn.empty()) {
        c.kind = habanero::app::ControllerChoice::Kind::kNetwork;
        c.network = habanero::automode::load_network(nn);
      } else if (!fsm.empty()) {
        c.kind = habanero::app::ControllerChoice::Kind::kFsm;
        std::vector<std::string> ignored;
        c.fsm = habanero::automode::parse_fsm(fsm, {}, &ignored);
        for (const std::string& message : ignored) std::cerr << "habanero: warning: " << message << "\n";
      } else if (controller == "random-walk") {
        c.kind = habanero::app::ControllerChoice::Kind::kRandomWalk;
      }
      c.modules.legacy_waggle = legacy_waggle;
      if (!pose.empty()) {
        const auto p = parse_list("--pose", pose, 3, "x,y,yaw in m, m, rad");
        sim.run.pose = habanero::world::Pose2{p[0], p[1], p[2]};
      }
      sim.run.noise = noise == "on";
      sim.run.seed = parse_seed(seed);
      sim.sources.profile = profile;
      if (*robots_opt) sim.run.robots = robots;
      if (*duration_opt) sim.run.duration = duration;
      sim.warnings_to_stderr = !json;
      const auto result = habanero::app::run_simulate(sim);
      if (json) {
        std::cout << result.dump() << "\n";
      } else {
        std::cout << "mission " << result["mission"].get<std::string>() << ", seed "
                  << result["seed"] << ", " << result["robots"] << " robots, "
                  << result["steps"] << " steps in " << result["wall_seconds"].get<double>()
                  << " s, score " << result["score"] << " ("
                  << result["objective"].get<std::string>() << ", "
                  << result["sense"].get<std::string>() << "), warnings " << result["warnings"]
                  << "\n";
      }
      return 0;
    }
    if (*ev_cmd) {
      ev.stop = &g_stop;
      std::tie(ev.first_seed, ev.last_seed) = habanero::app::parse_seed_range(ev_seeds);
      ev.sources.profile = ev_profile;
      ev.run.noise = ev_noise == "on";
      if (*ev_robots_opt) ev.run.robots = ev_robots;
      if (*ev_duration_opt) ev.run.duration = ev_duration;
      ev.progress = !ev_quiet;
      ev.perturb_seed = parse_seed(ev_perturb_seed);
      // Open the output first so a bad path fails before hours of simulation.
      std::unique_ptr<habanero::core::AtomicFile> out;
      if (!ev.out.empty()) out = std::make_unique<habanero::core::AtomicFile>(ev.out);
      const auto rows = habanero::app::run_evaluate(ev);
      const auto csv = habanero::app::evaluation_csv(rows);
      if (out) {
        out->stream() << csv;
        out->commit();
      } else {
        std::cout << csv;
      }
      return 0;
    }
    if (*cal) {
      std::error_code ec;
      const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
      std::string program = ec ? std::string(HABANERO_CALIBRATE_BINARY)
                               : (exe.parent_path() / "habanero-calibrate").string();
      if (!std::filesystem::exists(program)) program = HABANERO_CALIBRATE_BINARY;
      std::vector<std::string> rest = cal->remaining();
      std::vector<char*> args;
      args.push_back(program.data());
      for (auto& r : rest) args.push_back(r.data());
      args.push_back(nullptr);
      ::execv(program.c_str(), args.data());
      throw UsageError("calibrate: cannot run " + program + ": " + std::strerror(errno));
    }
    if (*d) {
      de.seed = parse_seed(de_seed);
      de.perturb_seed = parse_seed(de_perturb_seed);
      de.stop = &g_stop;
      de.progress = !de_quiet;
      if (!de_resume.empty()) {
        const auto folder = [](const std::filesystem::path& p) {
          auto a = std::filesystem::absolute(p).lexically_normal();
          return a.has_filename() ? a : a.parent_path();  // "D/" is "D"
        };
        if (*de_out_opt && folder(de.out) != folder(de_resume)) {
          throw UsageError("--resume " + de_resume + " and --out " + de.out.string() +
                           " name different folders");
        }
        de.resume = true;
        de.out = de_resume;
        // Design flags given with --resume must agree with design.json (apps/design.cpp).
        for (const char* flag : {"--mission", "--method", "--budget", "--seed", "--profile",
                                 "--noise", "--robots", "--duration", "--set", "--models",
                                 "--robot", "--physics", "--material", "--perturb",
                                 "--perturb-seed"}) {
          if (d->count(flag) > 0) de.given.push_back(flag);
        }
      } else if (!*de_mission_opt || de.out.empty()) {
        throw UsageError("design: --mission and --out are required (or --resume DIR)");
      }
      de.sources.profile = de_profile;
      de.run.noise = de_noise == "on";
      if (*de_robots_opt) de.run.robots = de_robots;
      if (*de_duration_opt) de.run.duration = de_duration;
      std::unique_ptr<habanero::app::MpiSession> mpi;
      if (habanero::app::launched_by_mpirun()) {
        mpi = std::make_unique<habanero::app::MpiSession>();
        if (mpi->rank() > 0) {
          habanero::app::serve_design(de, *mpi);
          return 0;
        }
        de.mpi = mpi.get();
      }
      try {
        const auto r = habanero::app::run_design(de);
        std::cout << r.best_fsm << "\n";
        std::cerr << "design: " << r.brief << " (" << r.replayed
                  << " evaluations replayed from the journal, " << r.simulated
                  << " simulated); best in "
                  << (de.out / (de.method == "evopheromone" ? "best.nn" : "best.txt")).string()
                  << "\n";
      } catch (const habanero::core::Interrupted&) {
        std::cerr << "\nhabanero: interrupted; every finished run is in "
                  << (de.out / "journal.csv").string() << ": continue with --resume "
                  << de.out.string() << "\n";
        return 130;
      }
      return 0;
    }
    if (*tr) {
      tr_sources.profile = tr_profile;
      tr_setup.noise = tr_noise == "on";
      if (*tr_robots_opt) tr_setup.robots = tr_robots;
      if (*tr_duration_opt) tr_setup.duration = tr_duration;
      const double cost = habanero::app::run_target(tr_sources, tr_setup, tr_args, tr_perturb,
                                                    parse_seed(tr_perturb_seed));
      std::printf("%.17g\n", cost);
      return 0;
    }
    if (*irs) {
      std::error_code ec;
      is.executable = std::filesystem::canonical("/proc/self/exe", ec);
      if (ec) is.executable = argv[0];
      is.out = std::filesystem::absolute(is.out);
      is.seed = parse_seed(is_seed);
      // irace runs the target runner from the scenario's folder: every path it is given must
      // be absolute. A mission or profile that names an existing file is a path, else a name.
      const auto absolute_if_file = [](const std::string& text) {
        std::error_code fe;
        return std::filesystem::is_regular_file(text, fe) ? std::filesystem::absolute(text).string() : text;
      };
      is.mission = absolute_if_file(is.mission);
      is_profile = absolute_if_file(is_profile);
      // The models are checked now, not at irace's first run.
      is_sources.mission = is.mission;
      is_sources.profile = is_profile;
      habanero::app::load_model_set(is_sources);
      auto& a = is.runner_arguments;
      a = {"--mission", is.mission, "--profile", is_profile, "--noise", is_noise};
      if (*is_robots_opt) a.insert(a.end(), {"--robots", std::to_string(is_robots)});
      if (*is_duration_opt) a.insert(a.end(), {"--duration", habanero::core::format_number(is_duration, 17)});
      const auto abs = [](const std::filesystem::path& p) { return std::filesystem::absolute(p).string(); };
      if (irs->count("--models") > 0) a.insert(a.end(), {"--models", abs(is_sources.models_dir)});
      if (!is_sources.robot_file.empty()) a.insert(a.end(), {"--robot", abs(is_sources.robot_file)});
      if (!is_sources.physics_file.empty()) a.insert(a.end(), {"--physics", abs(is_sources.physics_file)});
      if (!is_sources.material_file.empty()) a.insert(a.end(), {"--material", abs(is_sources.material_file)});
      for (const auto& set : is_sources.overrides) a.insert(a.end(), {"--set", set});
      if (!is_perturb.empty()) {
        habanero::app::ModelDraws check(is_sources, is_perturb, parse_seed(is_perturb_seed),
                                        std::nullopt);  // refused now, not at irace's first run
        a.insert(a.end(), {"--perturb", abs(is_perturb), "--perturb-seed",
                           std::to_string(parse_seed(is_perturb_seed))});
      }
      habanero::app::write_irace_setup(is);
      std::cerr << "irace-setup: wrote " << is.out.string()
                << "/{parameters.txt,scenario.txt,instances.txt,target-runner}; run: cd "
                << is.out.string() << " && irace --scenario scenario.txt\n";
      return 0;
    }
    if (*gap) {
      // A file or an override given here would replace the perturbed one in every reality.
      for (const char* flag : {"--robot", "--physics", "--material", "--set"}) {
        if (gap->count(flag) > 0) {
          throw UsageError(std::string("gap: ") + flag + " would apply to every reality too, "
                           "undoing its perturbation: put the models in a folder, give it "
                           "to `realities --models` and to gap's --models");
        }
      }
      if (!*ga_realities_opt && !*ga_perturb_opt && ga.real_runs.empty()) {
        throw UsageError("gap: give --realities DIR, --perturb FILE --count N or --real FILE");
      }
      if (*ga_perturb_opt && gap->count("--count") == 0) {
        throw UsageError("gap: --perturb needs --count N");
      }
      ga.stop = &g_stop;
      std::tie(ga.first_seed, ga.last_seed) = habanero::app::parse_seed_range(ga_seeds);
      ga.realities_seed = parse_seed(ga_realities_seed);
      ga.sources.profile = ga_profile;
      ga.run.noise = ga_noise == "on";
      if (*ga_robots_opt) ga.run.robots = ga_robots;
      if (*ga_duration_opt) ga.run.duration = ga_duration;
      ga.progress = !ga_quiet;
      std::unique_ptr<habanero::app::MpiSession> ga_mpi;
      if (habanero::app::launched_by_mpirun()) {
        ga_mpi = std::make_unique<habanero::app::MpiSession>();
        if (ga_mpi->rank() > 0) {
          habanero::app::serve_gap(ga, *ga_mpi);
          return 0;
        }
        ga.mpi = ga_mpi.get();
      }
      try {
        const auto r = habanero::app::run_gap(ga);
        std::cerr << "gap: " << r.models << " models (" << r.simulated << " run now, "
                  << r.models - r.simulated << " read back), " << r.rows.size() << " runs; "
                  << (ga.out / "report.md").string() << ", " << (ga.out / "gap.csv").string()
                  << "\n";
      } catch (const habanero::core::Interrupted&) {
        std::cerr << "\nhabanero: interrupted; every finished model is in "
                  << (ga.out / "runs").string() << ": continue with the same command and --resume\n";
        return 130;
      }
      return 0;
    }
    if (*report) {
      const auto r = habanero::app::run_report(rp);
      std::cerr << "report: " << r["missions"].size() << " missions"
                << (r.contains("friedman") ? ", Friedman ranks" : "") << "; "
                << (rp.out / "report.md").string() << "\n";
      return 0;
    }
    if (*score) {
      if (*sc_duration_opt) sc.duration = sc_duration;
      if (*sc_start_opt) {
        if (!std::isfinite(sc_start)) throw UsageError("--start: must be a finite time in s");
        sc.start = sc_start;
      }
      const auto r = habanero::app::run_score(sc);
      if (sc_json) {
        std::cout << r.dump() << "\n";
      } else {
        for (const auto& w : r["warning_messages"]) {
          std::cerr << "score: warning: " << w.get<std::string>() << "\n";
        }
        std::cout << "mission " << r["mission"].get<std::string>() << ", " << r["robots"]
                  << " robots, " << r["steps"] << " steps, score " << r["score"] << " ("
                  << r["objective"].get<std::string>() << ", " << r["sense"].get<std::string>()
                  << "), warnings " << r["warnings"] << "\n";
      }
      return 0;
    }
    if (*rea) {
      re.seed = parse_seed(re_seed);
      re.stop = &g_stop;
      const auto r = habanero::app::write_realities(re);
      std::cerr << "realities: " << r.folders.size() << " model folders, " << r.draws
                << " values drawn, in " << re.out.string() << " (draws.csv, realities.json); "
                << "run in one with --models " << (re.out / "reality-…").string() << "\n";
      return 0;
    }
    if (*v) {
      int bad = 0;
      for (const auto& f : validate_files) {
        const auto problems = habanero::app::validate_model_file(f);
        if (problems.empty()) {
          std::cout << f << ": ok\n";
        } else {
          ++bad;
          for (const auto& p : problems) std::cout << p << "\n";
          std::cout << f << ": " << problems.size() << " problem"
                    << (problems.size() == 1 ? "" : "s") << "\n";
        }
      }
      return bad ? 2 : 0;
    }
  } catch (const habanero::core::Interrupted&) {
    std::cerr << "habanero: interrupted; partial outputs removed\n";
    return 130;
  } catch (const habanero::core::ModelError& e) {
    std::cerr << "habanero: invalid model:\n" << e.what() << "\n";
    return 2;
  } catch (const habanero::core::UsageError& e) {
    std::cerr << "habanero: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "habanero: internal error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
