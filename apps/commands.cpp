// The `habanero` subcommands, one class each: the constructor declares the options (into the
// class's members), run() checks what CLI11 cannot and calls the command's implementation in
// apps/<command>.cpp. Results go to stdout (JSON with --json), logs to stderr.
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <tuple>

#include "apps/cli.h"
#include "apps/design.h"
#include "apps/evaluate.h"
#include "apps/gap.h"
#include "apps/irace.h"
#include "apps/mission_run.h"
#include "apps/model_draws.h"
#include "apps/physics_plugin.h"
#include "apps/realities.h"
#include "apps/replay.h"
#include "apps/report.h"
#include "apps/score.h"
#include "apps/simulate.h"
#include "apps/validate.h"
#include "automode/fsm_string.h"
#include "core/atomic_file.h"
#include "core/error.h"
#include "core/format.h"
#include "sim/model_set.h"

namespace habanero::cli {

using core::UsageError;

namespace {

// simulate
class SimulateCommand final : public Command {
 public:
  explicit SimulateCommand(CLI::App& app) {
    s = app.add_subcommand("simulate", "Run one simulation");
    s->add_option("--mission", sim.sources.mission, "Mission name or file (open, octagon, ...)")
        ->capture_default_str();
    add_model_options(s, sim.sources);
    robots_opt = s->add_option("--robots", robots, "Number of robots (default: the mission's)")
                     ->check(count_in(1, 1000));
    duration_opt =
        s->add_option("--duration", duration, "Run length in seconds (default: the mission's)")
            ->check(duration_check());
    s->add_option("--seed", seed, "Master seed of all random streams (0 .. 2^64-1)")
        ->capture_default_str();
    s->add_option("--noise", noise, "Sensor and actuator noise")
        ->check(CLI::IsMember({"on", "off"}))
        ->capture_default_str();
    wheels_opt =
        s->add_option("--wheels", wheels, "Built-in controller: constant wheel speeds L,R in m/s")
            ->capture_default_str();
    s->add_option("--pose", pose, "Start pose of robot 0: x,y,yaw (m, m, rad)");
    s->add_option("--trace", sim.trace_file,
                  "Write a CSV trace (t,robot,x,y,z,yaw,pitch,roll,"
                  "v_left,v_right) per robot per control step");
    uv_opt = s->add_option("--uv", uv, "Built-in controller: UV module none|thin|thick")
                 ->check(CLI::IsMember({"none", "thin", "thick"}))
                 ->capture_default_str();
    uv_for_opt =
        s->add_option("--uv-for", uv_for, "Keep the UV module on for the first SEC seconds only")
            ->check(number_in(habanero::core::Range::non_negative()));
    s->add_option("--tracking-out", sim.tracking_out,
                  "Write the run as a tracking log (time_s,robot,x_m,y_m,yaw_rad,v_left_m_s,"
                  "v_right_m_s), as `score` and `calibrate motion` read it");
    s->add_option("--events-out", sim.events_out,
                  "Write the mission's events as `score --events` reads them (STOP's light)");
    s->add_option("--video", sim.video,
                  "Write a top-down MP4 of the run (H.264 where OpenCV has it, else mp4v; 30 "
                  "frames/s, 3x real time; a legend on the right)");
    s->add_flag("--quiet", quiet, "No progress line while a video is written");
    s->add_option("--record", sim.record,
                  "Write a recording of the run (ZIP of CSV tables and a JSON header: poses, FSM "
                  "states, wheels, UV, lights, score; docs/recordings.md)");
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
    fsm_opt = s->add_option("--fsm", fsm, "Control software: an AutoMoDe FSM string (quote it)");
    nn_opt = s->add_option("--nn", nn, "Control software: an EvoPheromone network file")
                 ->check(CLI::ExistingFile);
    controller_opt =
        s->add_option("--controller", controller, "Built-in controller: wheels or random-walk")
            ->check(CLI::IsMember({"wheels", "random-walk"}));
    s->add_option("--profile", profile, "Fidelity profile: physics or abstract")
        ->capture_default_str();
    s->add_flag("--legacy-waggle", legacy_waggle,
                "Waggle spins for ever as in the original code (default: the paper's random "
                "periods)");
  }
  bool selected() const override { return static_cast<bool>(*s); }
  int run() override {
    sim.stop = stop;
    auto& c = sim.controller;
    const auto w = parse_list("--wheels", wheels, 2, "L,R in m/s");
    c.left = w[0];
    c.right = w[1];
    c.uv_leds = uv == "thick" ? 9 : uv == "thin" ? 3 : 0;
    if (uv_for >= 0) c.uv_for = uv_for;
    if (static_cast<int>(static_cast<bool>(*fsm_opt)) +
            static_cast<int>(static_cast<bool>(*nn_opt)) +
            static_cast<int>(static_cast<bool>(*controller_opt)) >
        1) {
      throw UsageError("--fsm, --nn and --controller exclude each other");
    }
    if (*fsm_opt && fsm.find_first_not_of(" \t\n") == std::string::npos) {
      throw UsageError("--fsm '" + fsm +
                       "': empty FSM string (expected e.g. \"--nstates 1 "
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
      for (const std::string& message : ignored)
        std::cerr << "habanero: warning: " << message << "\n";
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
    sim.progress = !quiet;
    const auto result = habanero::app::run_simulate(sim);
    if (json) {
      std::cout << result.dump() << "\n";
    } else {
      std::cout << "mission " << result["mission"].get<std::string>() << ", seed " << result["seed"]
                << ", " << result["robots"] << " robots, " << result["steps"] << " steps in "
                << result["wall_seconds"].get<double>() << " s, score " << result["score"] << " ("
                << result["objective"].get<std::string>() << ", "
                << result["sense"].get<std::string>() << "), warnings " << result["warnings"]
                << "\n";
    }
    return 0;
  }

 private:
  habanero::app::SimulateOptions sim;
  std::string wheels = "0,0", pose, noise = "on";
  bool json = false, quiet = false;
  int robots = 0;
  double duration = 0;
  CLI::App* s = nullptr;
  CLI::Option* robots_opt = nullptr;
  CLI::Option* duration_opt = nullptr;
  std::string seed = "1";
  CLI::Option* wheels_opt = nullptr;
  std::string uv = "none";
  double uv_for = -1;
  CLI::Option* uv_opt = nullptr;
  CLI::Option* uv_for_opt = nullptr;
  std::string fsm, controller = "wheels", profile = "physics";
  bool legacy_waggle = false;
  CLI::Option* fsm_opt = nullptr;
  std::string nn;
  CLI::Option* nn_opt = nullptr;
  CLI::Option* controller_opt = nullptr;
};

// evaluate
class EvaluateCommand final : public Command {
 public:
  explicit EvaluateCommand(CLI::App& app) {
    ev_cmd = app.add_subcommand("evaluate", "Run controllers of a file on a range of seeds");
    ev_cmd->add_option("--mission", ev.sources.mission, "Mission name or file")->required();
    ev_cmd
        ->add_option("--controllers", ev.controllers_file,
                     "File with one controller per line: an FSM string, random-walk, or nn:FILE "
                     "(an EvoPheromone network, relative to this file); # comments")
        ->required();
    ev_cmd->add_option("--seeds", ev_seeds, "Seed range A..B (inclusive)")->capture_default_str();
    ev_cmd->add_option("-j,--jobs", ev.jobs, "Parallel runs (threads), 1 .. 256")
        ->capture_default_str();
    ev_cmd->add_option("--out", ev.out, "CSV file (default: stdout)");
    ev_run.add(ev_cmd, "Fidelity profile: physics, abstract or a file");
    ev_cmd->add_flag("--quiet", ev_quiet, "No progress on stderr");
    ev_cmd
        ->add_option("--perturb", ev.perturb,
                     "Draw every run's model from this perturbation file (keyed by the run's seed)")
        ->check(CLI::ExistingFile);
    ev_cmd->add_option("--perturb-seed", ev_perturb_seed, "Seed of the model draws")
        ->capture_default_str();
    ev_record_opt = ev_cmd->add_option("--record", ev.record_dir,
                                       "Write recordings of the runs on --record-seeds into this "
                                       "folder, LABEL-seedN.zip (docs/recordings.md)");
    ev_cmd->add_option("--record-seeds", ev_record_seeds,
                       "Seeds A..B recorded with --record (default: the first of --seeds)");
    add_model_options(ev_cmd, ev.sources);
  }
  bool selected() const override { return static_cast<bool>(*ev_cmd); }
  int run() override {
    ev.stop = stop;
    std::tie(ev.first_seed, ev.last_seed) = habanero::app::parse_seed_range(ev_seeds);
    ev_run.apply(ev.sources, ev.run);
    ev.progress = !ev_quiet;
    ev.perturb_seed = parse_seed(ev_perturb_seed);
    if (!ev_record_seeds.empty() && !*ev_record_opt) {
      throw UsageError("--record-seeds needs --record DIR");
    }
    if (*ev_record_opt) {
      std::tie(ev.record_first, ev.record_last) =
          ev_record_seeds.empty() ? std::pair{ev.first_seed, ev.first_seed}
                                  : habanero::app::parse_seed_range(ev_record_seeds, "--record-seeds");
    }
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

 private:
  habanero::app::EvaluateOptions ev;
  std::string ev_seeds = "1..10";
  RunFlags ev_run;
  CLI::App* ev_cmd = nullptr;
  bool ev_quiet = false;
  std::string ev_perturb_seed = "1";
  std::string ev_record_seeds;
  CLI::Option* ev_record_opt = nullptr;
};

// design
class DesignCommand final : public Command {
 public:
  explicit DesignCommand(CLI::App& app) {
    d = app.add_subcommand("design", "Design control software automatically (Iterated F-race)");
    de_mission_opt = d->add_option("--mission", de.sources.mission, "Mission name or file");
    d->add_option("--method", de.method,
                  "habanero (Iterated F-race over the AutoMoDe space) or evopheromone (EvoStick)")
        ->capture_default_str();
    d->add_option("--budget", de.budget, "Simulation runs, never exceeded (1 .. 10^9)")
        ->check(count_in(1, 1000000000))
        ->capture_default_str();
    d->add_option("--seed", de_seed, "Seed of the design (0 .. 2^64-1)")->capture_default_str();
    d->add_option("-j,--jobs", de.jobs, "Parallel runs (threads), 1 .. 256")->capture_default_str();
    de_out_opt = d->add_option("--out", de.out, "Output folder");
    d->add_option("--resume", de_resume,
                  "Continue the design in this folder (with its design.json's options; other "
                  "design flags must agree with it, only -j may differ)");
    de_run.add(d);
    d->add_flag("--quiet", de_quiet, "No progress bar");
    d->add_option("--perturb", de.perturb,
                  "Noise injection: draw every simulation's model from this perturbation file "
                  "(the instance fixes the seed and the model)")
        ->check(CLI::ExistingFile);
    d->add_option("--perturb-seed", de_perturb_seed, "Seed of the model draws (0 .. 2^64-1)")
        ->capture_default_str();
    add_model_options(d, de.sources);
  }
  bool selected() const override { return static_cast<bool>(*d); }
  int run() override {
    de.seed = parse_seed(de_seed);
    de.perturb_seed = parse_seed(de_perturb_seed);
    de.stop = stop;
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
                               "--noise", "--robots", "--duration", "--set", "--models", "--robot",
                               "--physics", "--material", "--perturb", "--perturb-seed"}) {
        if (d->count(flag) > 0) de.given.push_back(flag);
      }
    } else if (!*de_mission_opt || de.out.empty()) {
      throw UsageError("design: --mission and --out are required (or --resume DIR)");
    }
    de_run.apply(de.sources, de.run);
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

 private:
  habanero::app::DesignOptions de;
  std::string de_resume;
  RunFlags de_run;
  bool de_quiet = false;
  CLI::App* d = nullptr;
  CLI::Option* de_mission_opt = nullptr;
  std::string de_seed = "1";
  CLI::Option* de_out_opt = nullptr;
  std::string de_perturb_seed = "1";
};

// target-runner and irace-setup
class TargetRunnerCommand final : public Command {
 public:
  explicit TargetRunnerCommand(CLI::App& app) {
    tr = app.add_subcommand(
        "target-runner",
        "irace's target runner: [mission options] -- <config id> <instance id> <seed> "
        "<instance> <switches...>; prints only the cost (to minimise)");
    tr->add_option("--mission", tr_sources.mission, "Mission (when the instance is '-')");
    tr_run.add(tr);
    add_model_options(tr, tr_sources);
    tr->add_option("--perturb", tr_perturb, "Draw the run's model from this perturbation file")
        ->check(CLI::ExistingFile);
    tr->add_option("--perturb-seed", tr_perturb_seed, "Seed of the model draws");
    tr->add_option("args", tr_args, "irace's arguments, after --");
  }
  bool selected() const override { return static_cast<bool>(*tr); }
  int run() override {
    tr_run.apply(tr_sources, tr_setup);
    const double cost = habanero::app::run_target(tr_sources, tr_setup, tr_args, tr_perturb,
                                                  parse_seed(tr_perturb_seed));
    std::printf("%.17g\n", cost);
    return 0;
  }

 private:
  habanero::app::ModelSources tr_sources;
  habanero::app::RunSetup tr_setup;
  RunFlags tr_run;
  std::vector<std::string> tr_args;
  CLI::App* tr = nullptr;
  std::filesystem::path tr_perturb;
  std::string tr_perturb_seed = "1";
};

class IraceSetupCommand final : public Command {
 public:
  explicit IraceSetupCommand(CLI::App& app) {
    irs = app.add_subcommand("irace-setup",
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
    is_run.add(irs);
    add_model_options(irs, is_sources);
    irs->add_option("--perturb", is_perturb,
                    "Noise injection: the target runner draws every run's "
                    "model from this perturbation file")
        ->check(CLI::ExistingFile);
    irs->add_option("--perturb-seed", is_perturb_seed, "Seed of the model draws");
  }
  bool selected() const override { return static_cast<bool>(*irs); }
  int run() override {
    std::error_code ec;
    is.executable = std::filesystem::canonical("/proc/self/exe", ec);
    if (ec) is.executable = argv0;
    is.out = std::filesystem::absolute(is.out);
    is.seed = parse_seed(is_seed);
    // irace runs the target runner from the scenario's folder: every path it is given must
    // be absolute. A mission or profile that names an existing file is a path, else a name.
    const auto absolute_if_file = [](const std::string& text) {
      std::error_code fe;
      return std::filesystem::is_regular_file(text, fe) ? std::filesystem::absolute(text).string()
                                                        : text;
    };
    is.mission = absolute_if_file(is.mission);
    is_run.profile = absolute_if_file(is_run.profile);
    // The models are checked now, not at irace's first run.
    is_sources.mission = is.mission;
    is_sources.profile = is_run.profile;
    habanero::app::load_model_set(is_sources);
    auto& a = is.runner_arguments;
    a = {"--mission", is.mission, "--profile", is_run.profile, "--noise", is_run.noise};
    if (*is_run.robots_opt) a.insert(a.end(), {"--robots", std::to_string(is_run.robots)});
    if (*is_run.duration_opt)
      a.insert(a.end(), {"--duration", habanero::core::format_number(is_run.duration, 17)});
    const auto abs = [](const std::filesystem::path& p) {
      return std::filesystem::absolute(p).string();
    };
    if (irs->count("--models") > 0) a.insert(a.end(), {"--models", abs(is_sources.models_dir)});
    if (!is_sources.robot_file.empty()) a.insert(a.end(), {"--robot", abs(is_sources.robot_file)});
    if (!is_sources.physics_file.empty())
      a.insert(a.end(), {"--physics", abs(is_sources.physics_file)});
    if (!is_sources.material_file.empty())
      a.insert(a.end(), {"--material", abs(is_sources.material_file)});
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

 private:
  habanero::app::IraceSetupOptions is;
  RunFlags is_run;
  std::string is_seed = "1";
  habanero::app::ModelSources is_sources;
  CLI::App* irs = nullptr;
  std::filesystem::path is_perturb;
  std::string is_perturb_seed = "1";
};

// A subcommand that is a program of its own (calibrate, serve: their libraries stay out of
// habanero's start): runs `name` beside this executable (else `built`, where the build put it)
// with `arguments`; returns only by throwing.
[[noreturn]] void exec_program(const char* command, const char* name, const char* built,
                               std::vector<std::string> arguments) {
  std::error_code ec;
  const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  std::string program = ec ? std::string(built) : (exe.parent_path() / name).string();
  if (!std::filesystem::exists(program)) program = built;
  std::vector<char*> args;
  args.push_back(program.data());
  for (auto& a : arguments) args.push_back(a.data());
  args.push_back(nullptr);
  ::execv(program.c_str(), args.data());
  throw UsageError(std::string(command) + ": cannot run " + program + ": " + std::strerror(errno));
}

// calibrate: a separate program (apps/calibrate_main.cpp says why), executed with the rest of
// the command line.
class CalibrateCommand final : public Command {
 public:
  explicit CalibrateCommand(CLI::App& app) {
    cal = app.add_subcommand(
        "calibrate",
        "Fit the floor (photochromic) or the e-puck's motion (motion) to recorded "
        "data: habanero calibrate photochromic|motion --data FILE --out MODEL.xml "
        "[--report DIR] (--help after the kind for all options)");
    cal->prefix_command();
    cal->set_help_flag();
  }
  bool selected() const override { return static_cast<bool>(*cal); }
  int run() override {
    exec_program("calibrate", "habanero-calibrate", HABANERO_CALIBRATE_BINARY, cal->remaining());
  }

 private:
  CLI::App* cal = nullptr;
};

// realities
class RealitiesCommand final : public Command {
 public:
  explicit RealitiesCommand(CLI::App& app) {
    rea = app.add_subcommand(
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
  }
  bool selected() const override { return static_cast<bool>(*rea); }
  int run() override {
    re.seed = parse_seed(re_seed);
    re.stop = stop;
    const auto r = habanero::app::write_realities(re);
    std::cerr << "realities: " << r.folders.size() << " model folders, " << r.draws
              << " values drawn, in " << re.out.string() << " (draws.csv, realities.json); "
              << "run in one with --models " << (re.out / "reality-…").string() << "\n";
    return 0;
  }

 private:
  habanero::app::RealitiesOptions re;
  std::string re_seed = "1";
  CLI::App* rea = nullptr;
};

// gap
class GapCommand final : public Command {
 public:
  explicit GapCommand(CLI::App& app) {
    gap = app.add_subcommand(
        "gap", "Run controllers in the design model and in pseudo-realities; report the gap");
    gap->add_option("--mission", ga.sources.mission, "Mission name or file")->required();
    gap->add_option("--controllers", ga.controllers_file,
                    "Controllers file (as evaluate's: 'label: <controller>' lines)")
        ->required()
        ->check(CLI::ExistingFile);
    ga_realities_opt =
        gap->add_option("--realities", ga.realities_dir, "Folder written by `habanero realities`")
            ->check(CLI::ExistingDirectory);
    ga_perturb_opt = gap->add_option("--perturb", ga.perturb,
                                     "Perturbation file: draw the realities into OUT/realities")
                         ->check(CLI::ExistingFile);
    gap->add_option("--count", ga.count, "Realities to draw with --perturb")
        ->check(count_in(1, 100000));
    gap->add_option("--real", ga.real_runs,
                    "Scored real runs: a CSV label,seed,tracking[,events] (the model 'real')")
        ->check(CLI::ExistingFile);
    gap->add_option("--realities-seed", ga_realities_seed, "Seed of the draws with --perturb")
        ->capture_default_str();
    gap->add_option("--seeds", ga_seeds, "Run seeds A..B, the same in every model")
        ->capture_default_str();
    gap->add_option("-j,--jobs", ga.jobs, "Parallel runs (threads), 1 .. 256")
        ->capture_default_str();
    gap->add_option("--out", ga.out, "Output folder")->required();
    gap->add_flag("--resume", ga.resume, "Continue the study in --out (same options)");
    ga_run.add(gap, "Fidelity profile of every model");
    gap->add_flag("--quiet", ga_quiet, "No progress on stderr");
    gap->add_option("--record-seeds", ga_record_seeds,
                    "Write recordings of the runs on seeds A..B in every model, "
                    "OUT/recordings/MODEL/LABEL-seedN.zip (docs/recordings.md)");
    add_model_options(gap, ga.sources);
    ga_realities_opt->excludes(ga_perturb_opt);
  }
  bool selected() const override { return static_cast<bool>(*gap); }
  int run() override {
    // A file or an override given here would replace the perturbed one in every reality.
    for (const char* flag : {"--robot", "--physics", "--material", "--set"}) {
      if (gap->count(flag) > 0) {
        throw UsageError(std::string("gap: ") + flag +
                         " would apply to every reality too, "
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
    ga.stop = stop;
    std::tie(ga.first_seed, ga.last_seed) = habanero::app::parse_seed_range(ga_seeds);
    ga.realities_seed = parse_seed(ga_realities_seed);
    ga_run.apply(ga.sources, ga.run);
    ga.progress = !ga_quiet;
    if (!ga_record_seeds.empty()) {
      std::tie(ga.record_first, ga.record_last) = habanero::app::parse_seed_range(ga_record_seeds, "--record-seeds");
      ga.record = true;
    }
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
                << (ga.out / "report.md").string() << ", " << (ga.out / "gap.csv").string() << "\n";
    } catch (const habanero::core::Interrupted&) {
      std::cerr << "\nhabanero: interrupted; every finished model is in "
                << (ga.out / "runs").string() << ": continue with the same command and --resume\n";
      return 130;
    }
    return 0;
  }

 private:
  habanero::app::GapOptions ga;
  std::string ga_seeds = "1..10", ga_realities_seed = "1";
  RunFlags ga_run;
  bool ga_quiet = false;
  std::string ga_record_seeds;
  CLI::App* gap = nullptr;
  CLI::Option* ga_realities_opt = nullptr;
  CLI::Option* ga_perturb_opt = nullptr;
};

// score
class ScoreCommand final : public Command {
 public:
  explicit ScoreCommand(CLI::App& app) {
    score = app.add_subcommand("score",
                               "Score a recorded run (a tracking log) with a mission's objective");
    score->add_option("--mission", sc.sources.mission, "Mission name or file")->required();
    score->add_option("--tracking", sc.tracking, "Tracking log (docs/calibration.md, section 1.3)")
        ->required()
        ->check(CLI::ExistingFile);
    score->add_option("--events", sc.events, "What the arena logged (event,time_s[,block]: stop)")
        ->check(CLI::ExistingFile);
    sc_duration_opt =
        score->add_option("--duration", sc_duration, "Run length, s (default: the mission's)")
            ->check(duration_check());
    sc_start_opt = score->add_option("--start", sc_start,
                                     "The log's time of the run's start, s (default: its first)");
    score->add_flag("--json", sc_json, "Print the result as one JSON object");
    add_model_options(score, sc.sources);
  }
  bool selected() const override { return static_cast<bool>(*score); }
  int run() override {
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

 private:
  habanero::app::ScoreOptions sc;
  double sc_duration = 0, sc_start = 0;
  bool sc_json = false;
  CLI::App* score = nullptr;
  CLI::Option* sc_duration_opt = nullptr;
  CLI::Option* sc_start_opt = nullptr;
};

// report
class ReportCommand final : public Command {
 public:
  explicit ReportCommand(CLI::App& app) {
    report = app.add_subcommand(
        "report", "Box plots, paired Wilcoxon tests and Friedman ranks from evaluate and gap CSVs");
    report->add_option("--design", rp.design, "evaluate CSV of the design model (repeatable)")
        ->check(CLI::ExistingFile);
    report
        ->add_option(
            "--reality", rp.reality,
            "evaluate CSV of reality: another profile, a pseudo-reality, real runs (repeatable)")
        ->check(CLI::ExistingFile);
    report->add_option("--gap", rp.gaps, "gap study folder (repeatable)")->check(CLI::ExistingPath);
    report->add_option("--out", rp.out, "Output folder")->required();
    report->add_flag("--force", rp.force, "Replace an existing report in --out");
  }
  bool selected() const override { return static_cast<bool>(*report); }
  int run() override {
    const auto r = habanero::app::physics_plugin().run_report(rp);
    std::cerr << "report: " << r["missions"].size() << " missions"
              << (r.contains("friedman") ? ", Friedman ranks" : "") << "; "
              << (rp.out / "report.md").string() << "\n";
    return 0;
  }

 private:
  habanero::app::ReportOptions rp;
  CLI::App* report = nullptr;
};

// validate
class ValidateCommand final : public Command {
 public:
  explicit ValidateCommand(CLI::App& app) {
    v = app.add_subcommand("validate", "Check model files and report every problem found");
    v->add_option("files", validate_files,
                  "Model files (physics, epuck, material, uv_module, camera, profile, arena, "
                  "mission) or perturbation files")
        ->required();
  }
  bool selected() const override { return static_cast<bool>(*v); }
  int run() override {
    int bad = 0;
    for (const auto& f : validate_files) {
      const auto problems = habanero::app::validate_model_file(f);
      if (problems.empty()) {
        std::cout << f << ": ok\n";
      } else {
        ++bad;
        for (const auto& p : problems) std::cout << p << "\n";
        std::cout << f << ": " << problems.size() << " problem" << (problems.size() == 1 ? "" : "s")
                  << "\n";
      }
    }
    return bad ? 2 : 0;
  }

 private:
  std::vector<std::string> validate_files;
  CLI::App* v = nullptr;
};

// replay
class ReplayCommand final : public Command {
 public:
  explicit ReplayCommand(CLI::App& app) {
    cmd = app.add_subcommand("replay",
                             "What a recording (simulate --record) gives without simulating again: "
                             "the trace, the video, the snapshot (docs/recordings.md)");
    cmd->add_option("recording", rp.recording, "Recording file")
        ->required()
        ->check(CLI::ExistingFile);
    cmd->add_option("--trace", rp.trace_file,
                    "Write the run's CSV trace, byte for byte as simulate --trace wrote it");
    cmd->add_option("--video", rp.video,
                    "Write the run's top-down MP4, as simulate --video wrote it (the same models "
                    "needed: model_hash is checked)");
    cmd->add_option("--snapshot", rp.snapshot, "Write the top-down PNG of the run's end");
    cmd->add_flag("--quiet", quiet, "No progress line while a video is written");
    cmd->add_flag("--json", json, "Print the recording's summary as one JSON object");
  }
  bool selected() const override { return static_cast<bool>(*cmd); }
  int run() override {
    rp.progress = !quiet;
    const auto j = habanero::app::physics_plugin().run_replay(rp);
    if (json) {
      std::cout << j.dump() << "\n";
    } else {
      std::cout << "recording of mission " << j.value("mission", "?") << ", profile "
                << j.value("profile", "?") << ", seed " << j.value("seed", "?") << ", "
                << j.value("robots", 0) << " robots, " << j.value("steps", 0) << " steps, score "
                << j.value("score", 0.0) << "\n";
    }
    return 0;
  }

 private:
  habanero::app::ReplayOptions rp;
  bool json = false, quiet = false;
  CLI::App* cmd = nullptr;
};

// serve: a program of its own (apps/serve_main.cpp), which this one executes
class ServeCommand final : public Command {
 public:
  explicit ServeCommand(CLI::App& app) {
    cmd = app.add_subcommand("serve",
                             "A local web server: the FSM editor and the run viewer in a browser "
                             "(docs/serve.md; --help after serve for its options)");
    cmd->prefix_command();
    cmd->set_help_flag();
  }
  bool selected() const override { return static_cast<bool>(*cmd); }
  int run() override {
    exec_program("serve", "habanero-serve", HABANERO_SERVE_BINARY, cmd->remaining());
  }

 private:
  CLI::App* cmd = nullptr;
};

}  // namespace

std::vector<std::unique_ptr<Command>> make_commands(CLI::App& app) {
  std::vector<std::unique_ptr<Command>> commands;
  commands.push_back(std::make_unique<SimulateCommand>(app));
  commands.push_back(std::make_unique<EvaluateCommand>(app));
  commands.push_back(std::make_unique<DesignCommand>(app));
  commands.push_back(std::make_unique<TargetRunnerCommand>(app));
  commands.push_back(std::make_unique<IraceSetupCommand>(app));
  commands.push_back(std::make_unique<CalibrateCommand>(app));
  commands.push_back(std::make_unique<RealitiesCommand>(app));
  commands.push_back(std::make_unique<GapCommand>(app));
  commands.push_back(std::make_unique<ScoreCommand>(app));
  commands.push_back(std::make_unique<ReportCommand>(app));
  commands.push_back(std::make_unique<ValidateCommand>(app));
  commands.push_back(std::make_unique<ReplayCommand>(app));
  commands.push_back(std::make_unique<ServeCommand>(app));
  return commands;
}

}  // namespace habanero::cli
