#include "apps/design.h"

#include <chrono>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <thread>

#include "apps/journal.h"
#include "apps/model_draws.h"
#include "apps/progress.h"
#include "apps/threads.h"
#include "automode/evopheromone.h"
#include "automode/fsm_string.h"
#include "core/atomic_file.h"
#include "core/error.h"
#include "core/format.h"
#include "core/model.h"
#include "design/evostick.h"
#include "design/iterated_race.h"
#include "design/param_space.h"

namespace habanero::app {

namespace {

namespace fs = std::filesystem;

nlohmann::json options_json(const DesignOptions& o, const ModelSet& models) {
  nlohmann::json j;
  j["method"] = o.method;
  j["mission"] = o.sources.mission;
  j["profile"] = o.sources.profile;
  j["overrides"] = o.sources.overrides;
  j["budget"] = o.budget;
  j["seed"] = o.seed;
  j["noise"] = o.run.noise;
  if (o.run.robots) j["robots"] = *o.run.robots;
  if (o.run.duration) j["duration"] = *o.run.duration;
  j["models_dir"] = o.sources.models_dir.string();
  j["robot"] = o.sources.robot_file.string();
  j["physics"] = o.sources.physics_file.string();
  j["material"] = o.sources.material_file.string();
  j["model_hash"] = models.hash;
  if (!o.perturb.empty()) {
    j["perturb"] = fs::absolute(o.perturb).lexically_normal().string();
    j["perturb_hash"] = study::load_perturbations(o.perturb).hash;
    j["perturb_seed"] = std::to_string(o.perturb_seed);
  }
  nlohmann::json files = nlohmann::json::array();
  for (const auto& f : models.files) {
    files.push_back({{"model", f.model}, {"file", f.file}, {"hash", f.hash}});
  }
  j["models"] = files;
  return j;
}

std::string read_text(const fs::path& path) { return core::read_file(path).value_or(""); }

void write_text(const fs::path& path, const std::string& text) {
  core::AtomicFile f(path);
  f.stream() << text;
  f.commit();
}

std::string shortest(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

std::string quoted(const std::string& s) { return "'" + s + "'"; }

std::string listed(const std::vector<std::string>& v) {
  std::string out = "[";
  for (std::size_t i = 0; i < v.size(); ++i) out += (i ? ", " : "") + quoted(v[i]);
  return out + "]";
}

// --resume with design flags: each must say what design.json says.
void check_given_flags(const DesignOptions& recorded, const DesignOptions& asked) {
  const auto differ = [](const std::string& what, const std::string& in_json,
                         const std::string& given) {
    throw core::UsageError("--resume: design.json says " + what + " " + in_json + ", this run " +
                           given + " (a resumed design keeps its options; only -j may differ)");
  };
  const auto optional_text = [](const auto& v) {
    if (!v) return std::string("the mission's");
    std::ostringstream s;
    s << *v;
    return s.str();
  };
  for (const std::string& flag : asked.given) {
    const auto& r = recorded.sources;
    const auto& a = asked.sources;
    if (flag == "--mission") {
      const auto m = normalised_mission(a.mission);
      if (m != r.mission) differ("mission", quoted(r.mission), quoted(m));
    } else if (flag == "--method") {
      if (asked.method != recorded.method) {
        differ("method", quoted(recorded.method), quoted(asked.method));
      }
    } else if (flag == "--budget") {
      if (asked.budget != recorded.budget) {
        differ("budget", std::to_string(recorded.budget), std::to_string(asked.budget));
      }
    } else if (flag == "--seed") {
      if (asked.seed != recorded.seed) {
        differ("seed", std::to_string(recorded.seed), std::to_string(asked.seed));
      }
    } else if (flag == "--profile") {
      const auto p = normalised_profile(a.profile);
      if (p != r.profile) differ("profile", quoted(r.profile), quoted(p));
    } else if (flag == "--noise") {
      if (asked.run.noise != recorded.run.noise) {
        differ("noise", recorded.run.noise ? "on" : "off", asked.run.noise ? "on" : "off");
      }
    } else if (flag == "--robots") {
      if (asked.run.robots != recorded.run.robots) {
        differ("robots", optional_text(recorded.run.robots), optional_text(asked.run.robots));
      }
    } else if (flag == "--duration") {
      if (asked.run.duration != recorded.run.duration) {
        differ("duration", optional_text(recorded.run.duration), optional_text(asked.run.duration));
      }
    } else if (flag == "--set") {
      if (a.overrides != r.overrides) differ("--set", listed(r.overrides), listed(a.overrides));
    } else if (flag == "--models") {
      const auto d = absolute_path(a.models_dir.string());
      if (d != r.models_dir.string()) differ("--models", quoted(r.models_dir), quoted(d));
    } else if (flag == "--robot" || flag == "--physics" || flag == "--material") {
      const auto& rf = flag == "--robot"     ? r.robot_file
                       : flag == "--physics" ? r.physics_file
                                             : r.material_file;
      const auto& af = flag == "--robot"     ? a.robot_file
                       : flag == "--physics" ? a.physics_file
                                             : a.material_file;
      const auto f = absolute_path(af.string());
      if (f != rf.string()) {
        differ(flag, rf.empty() ? "the default" : quoted(rf.string()), quoted(f));
      }
    } else if (flag == "--perturb") {
      const auto f = absolute_path(asked.perturb.string());
      if (f != recorded.perturb.string()) {
        differ("--perturb", recorded.perturb.empty() ? "none" : quoted(recorded.perturb.string()),
               quoted(f));
      }
    } else if (flag == "--perturb-seed") {
      if (asked.perturb_seed != recorded.perturb_seed) {
        differ("--perturb-seed", std::to_string(recorded.perturb_seed),
               std::to_string(asked.perturb_seed));
      }
    } else {
      throw core::UsageError("--resume: " + flag + " cannot be changed on a resumed design");
    }
  }
}

// The models a resumed design resolves now must be the ones it started with, file by file.
void check_resumed_models(const DesignOptions& o, const ModelSet& models) {
  const std::string where = "--resume: " + (o.out / "design.json").string() + ": ";
  for (std::size_t i = 0; i < o.recorded_models.size(); ++i) {
    const ModelFile& was = o.recorded_models[i];
    if (i >= models.files.size() || models.files[i].model != was.model ||
        models.files[i].file != was.file) {
      throw core::UsageError(
          where + "the " + was.model + " model was '" + was.file + "', now it is " +
          (i < models.files.size() ? "'" + models.files[i].file + "'" : "not used") +
          " (a resumed design uses the models it started with)");
    }
    if (models.files[i].hash != was.hash) {
      throw core::UsageError("--resume: model file '" + was.file + "' (" + was.model +
                             ") has changed since the design started: hash " +
                             models.files[i].hash + ", design.json says " + was.hash +
                             " (restore the file, or start a new design)");
    }
  }
  if (models.files.size() != o.recorded_models.size() || models.hash != o.recorded_model_hash) {
    throw core::UsageError(where + "the models now resolved (model_hash " + models.hash +
                           ") are not the design's (" + o.recorded_model_hash + ")");
  }
}

}  // namespace

DesignOptions resolved_for_resume(const DesignOptions& given) {
  DesignOptions o = given;
  const fs::path json_path = o.out / "design.json";
  if (!fs::exists(json_path)) {
    throw core::UsageError("--resume: no design.json in '" + o.out.string() + "'");
  }
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(read_text(json_path));
    o.method = j.at("method");
    o.sources.mission = j.at("mission");
    o.sources.profile = j.at("profile");
    o.sources.overrides = j.at("overrides").get<std::vector<std::string>>();
    o.budget = j.at("budget");
    o.seed = j.at("seed");
    o.run.noise = j.at("noise");
    o.run.robots.reset();
    o.run.duration.reset();
    if (j.contains("robots")) o.run.robots = j["robots"].get<int>();
    if (j.contains("duration")) o.run.duration = j["duration"].get<double>();
    if (!j.contains("models")) {
      throw core::UsageError(
          "no record of its model files (written by an older habanero): "
          "start the design again in a new folder");
    }
    o.sources.models_dir = j.at("models_dir").get<std::string>();
    o.sources.robot_file = j.at("robot").get<std::string>();
    o.sources.physics_file = j.at("physics").get<std::string>();
    o.sources.material_file = j.at("material").get<std::string>();
    o.recorded_model_hash = j.at("model_hash");
    o.perturb.clear();
    o.recorded_perturb_hash.clear();
    if (j.contains("perturb")) {
      o.perturb = j.at("perturb").get<std::string>();
      o.recorded_perturb_hash = j.at("perturb_hash");
      o.perturb_seed = std::stoull(j.at("perturb_seed").get<std::string>());
    }
    o.recorded_models.clear();
    for (const auto& f : j.at("models")) {
      o.recorded_models.push_back({f.at("model"), f.at("file"), f.at("hash")});
    }
  } catch (const std::exception& e) {
    throw core::UsageError("--resume: " + json_path.string() + ": " + e.what());
  }
  check_given_flags(o, given);
  return o;
}

void serve_design(const DesignOptions& given, MpiSession& mpi) {
  const DesignOptions o = given.resume ? resolved_for_resume(given) : given;
  ModelDraws draws(o.sources, o.perturb, o.perturb_seed, o.run.robots);
  mpi.serve(
      [&](const MpiTask& t) { return evaluate_controller(*draws.for_instance(t.seed), o.run, t); });
}

std::string network_text(const automode::NeuralNetwork& network) {
  std::ostringstream s;
  s << automode::kNetworkFileHeader << ' ' << automode::kNetworkFileVersion << '\n';
  for (double w : network.weights) s << shortest(w) << '\n';
  return s.str();
}

double evaluate_controller(const ModelSet& models, const RunSetup& base, const MpiTask& task,
                           const std::atomic<bool>* stop) {
  ControllerChoice c;
  if (task.fsm.rfind(automode::kNetworkFileHeader, 0) == 0) {
    c.kind = ControllerChoice::Kind::kNetwork;
    c.network = automode::parse_network(task.fsm, "network");
  } else {
    c.kind = ControllerChoice::Kind::kFsm;
    c.fsm = automode::parse_fsm(task.fsm);
  }
  RunSetup setup = base;
  setup.seed = task.seed;
  auto run = prepare_run(models, setup, c.needs_camera());
  return automode::run_mission(*run.sim, models.mission.objective, run.events,
                               controller_factory(c, models), task.seed, run.steps, {}, stop)
      .cost;
}

namespace {

// One `habanero design`: the checks of its options and folder, the journal it appends to, the
// backend that evaluates a batch of runs (threads or MPI ranks), the progress bar, and the
// outputs of either method. The constructor does every check before a run is simulated;
// run() designs and writes the outputs.
class DesignRun {
 public:
  explicit DesignRun(const DesignOptions& given);
  DesignOutcome run();

 private:
  using Key = std::pair<int, std::uint64_t>;  // (configuration or individual id, instance seed)

  void prepare_folder();
  void check_models_and_record_options();
  void check_method_and_budget();
  void open_journal();
  std::vector<double> evaluate_tasks(const std::vector<std::pair<int, MpiTask>>& batch);
  void refuse_unasked(const std::vector<Key>& keys, int sampled, const char* what);
  void show_progress(long used, long budget, const std::string& where, double best);
  std::string run_habanero(DesignOutcome& out);  // returns evaluations.csv
  std::string run_evopheromone(DesignOutcome& out);
  void write_draws(const std::string& evaluations_csv, std::size_t seed_column) const;

  DesignOptions o_;
  fs::path journal_path_, json_path_;
  Journal journal_;
  std::string journal_text_, json_hash_;
  std::unique_ptr<ModelDraws> draws_;
  bool evo_ = false;
  automode::ParamSpace space_ = automode::habanero_param_space();
  automode::IteratedRaceOptions race_;
  automode::EvoStickOptions evostick_;
  std::ofstream journal_out_;
  std::map<Key, int> journal_line_;
  std::mutex journal_mutex_;
  std::chrono::steady_clock::time_point started_;
  std::atomic<long> done_{0};
  double evaluating_ = 0.0;
  int jobs_ = 1;
  ProgressLine line_;
};

DesignRun::DesignRun(const DesignOptions& given) : o_(given) {
  if (o_.method != "habanero" && o_.method != "evopheromone") {
    throw core::UsageError("--method: '" + o_.method +
                           "' is not a method (habanero, evopheromone)");
  }
  check_jobs(o_.jobs);
  if (o_.out.empty()) throw core::UsageError("--out: a folder is required");
  journal_path_ = o_.out / "journal.csv";
  json_path_ = o_.out / "design.json";
  // Every check before the folder and design.json are made: a refused design leaves nothing.
  prepare_folder();
  check_method_and_budget();
  draws_ = std::make_unique<ModelDraws>(o_.sources, o_.perturb, o_.perturb_seed, o_.run.robots);
  check_models_and_record_options();
  open_journal();
  started_ = std::chrono::steady_clock::now();
  jobs_ = o_.jobs;
}

// A new design gets a new folder; a resumed one reads its design.json and journal.
void DesignRun::prepare_folder() {
  if (o_.resume) {
    o_ = resolved_for_resume(o_);
    json_hash_ = content_hash(read_text(json_path_));
    if (fs::exists(journal_path_)) {
      journal_text_ = read_text(journal_path_);
      journal_ = parse_journal(journal_text_, journal_path_.string());
      if (!journal_.design_hash.empty() && journal_.design_hash != json_hash_) {
        throw core::UsageError("--resume: " + json_path_.string() +
                               " is not the design.json this design started "
                               "with (its fnv1a64 is " +
                               json_hash_ + ", " + journal_path_.string() + ":1 says " +
                               journal_.design_hash +
                               "): it was edited; restore it, or start a new design");
      }
    }
    return;
  }
  o_.sources = with_absolute_paths(o_.sources);
  std::error_code ec;
  if (fs::exists(o_.out, ec) && !fs::is_directory(o_.out, ec)) {
    throw core::UsageError("--out: '" + o_.out.string() + "' is a file, not a folder");
  }
  if (fs::exists(journal_path_)) {
    throw core::UsageError("--out: '" + o_.out.string() +
                           "' holds a design already (journal.csv): use --resume, or another "
                           "folder");
  }
}

void DesignRun::check_models_and_record_options() {
  const ModelSet& models = draws_->base();
  if (o_.resume) {
    check_resumed_models(o_, models);
    if (draws_->perturbation_hash() != o_.recorded_perturb_hash) {
      throw core::UsageError("--resume: perturbation file '" + o_.perturb.string() +
                             "' has changed since the design started: hash " +
                             draws_->perturbation_hash() + ", design.json says " +
                             o_.recorded_perturb_hash + " (restore it, or start a new design)");
    }
  } else {
    std::error_code ec;
    fs::create_directories(o_.out, ec);
    if (ec || !fs::is_directory(o_.out)) {
      throw core::UsageError("--out: cannot create folder '" + o_.out.string() + "'");
    }
    const std::string json_text = options_json(o_, models).dump(2) + "\n";
    write_text(json_path_, json_text);
    json_hash_ = content_hash(json_text);
  }
}

void DesignRun::check_method_and_budget() {
  evo_ = o_.method == "evopheromone";
  race_.max_experiments = o_.budget;
  race_.seed = o_.seed;
  evostick_.max_evaluations = o_.budget;
  evostick_.seed = o_.seed;
  if (evo_) {
    const long generation =
        static_cast<long>(evostick_.population) * evostick_.seeds_per_generation;
    if (o_.budget < generation) {
      throw core::UsageError("--budget: " + std::to_string(o_.budget) +
                             " runs is below one EvoStick generation (" +
                             std::to_string(generation) + " = 100 individuals x 10 seeds)");
    }
    automode::validate(evostick_);
  } else {
    automode::validate(race_);
    const auto minimum = automode::minimum_budget(race_, space_.variable_count());
    if (o_.budget < minimum) {
      throw core::UsageError("--budget: " + std::to_string(o_.budget) +
                             " runs is below irace's minimum for the Habanero space (" +
                             std::to_string(minimum) + ")");
    }
  }
}

// Every check passed: repair the journal (an incomplete last line, or a header cut short, is
// cut off) and append to it.
void DesignRun::open_journal() {
  if (journal_.dropped_line > 2) {
    std::cerr << "habanero: warning: " << journal_path_.string() << ":" << journal_.dropped_line
              << ": incomplete last line (the design was stopped while writing it): dropped; "
                 "that run is simulated again\n";
  }
  if (fs::exists(journal_path_) && journal_.complete_bytes < journal_text_.size()) {
    std::error_code ec;
    fs::resize_file(journal_path_, journal_.complete_bytes, ec);
    if (ec) throw core::UsageError("--resume: cannot repair " + journal_path_.string());
  }
  journal_out_.open(journal_path_, std::ios::app | std::ios::binary);
  if (!journal_out_) throw core::UsageError("--out: cannot write " + journal_path_.string());
  if (!journal_.has_header) journal_out_ << journal_preamble(json_hash_) << std::flush;
  for (const auto& r : journal_.rows) journal_line_[{r.config_id, r.instance_seed}] = r.line;
}

// One backend for both methods: a batch of (journal key, task) evaluated on `jobs` threads or
// on the MPI worker ranks, costs by index (so neither the thread count nor the number of ranks
// changes anything), every finished run appended to the journal.
std::vector<double> DesignRun::evaluate_tasks(const std::vector<std::pair<int, MpiTask>>& batch) {
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<double> costs(batch.size());
  auto log = [&](std::size_t k) {
    journal_out_ << journal_row(batch[k].first, batch[k].second.seed, costs[k]);
    ++done_;
  };
  if (o_.mpi) {
    if (o_.stop && o_.stop->load()) throw core::Interrupted();
    std::vector<MpiTask> tasks;
    for (const auto& b : batch) tasks.push_back(b.second);
    costs = o_.mpi->evaluate(tasks);
    std::lock_guard<std::mutex> lock(journal_mutex_);
    for (std::size_t k = 0; k < batch.size(); ++k) log(k);
    journal_out_ << std::flush;
  } else {
    std::atomic<std::size_t> next{0};
    std::exception_ptr error;
    std::mutex error_mutex;
    auto worker = [&] {
      for (std::size_t k; (k = next.fetch_add(1)) < batch.size();) {
        try {
          if (o_.stop && o_.stop->load()) throw core::Interrupted();
          costs[k] = evaluate_controller(*draws_->for_instance(batch[k].second.seed), o_.run,
                                         batch[k].second, o_.stop);
          std::lock_guard<std::mutex> lock(journal_mutex_);
          log(k);
          journal_out_ << std::flush;
        } catch (...) {
          std::lock_guard<std::mutex> lock(error_mutex);
          if (!error) error = std::current_exception();
          next = batch.size();
        }
      }
    };
    std::string problem;
    const int ran = run_on_threads(jobs_, worker, &problem);
    if (!problem.empty()) {
      // Fewer threads give the same design; later batches do not try again.
      std::cerr << "design: warning: " << problem << "\n";
      jobs_ = ran;
    }
    if (error) std::rethrow_exception(error);
  }
  evaluating_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return costs;
}

// A journal row the design never asks for is not one of its runs: by the time the design needs
// its first new run (or ends), every logged run must have been asked for. `keys` are the
// logged evaluations not asked for, `sampled` the highest id the design has asked about.
void DesignRun::refuse_unasked(const std::vector<Key>& keys, int sampled, const char* what) {
  if (keys.empty()) return;
  Key first = keys.front();
  for (const auto& k : keys) {
    if (journal_line_[k] < journal_line_[first]) first = k;
  }
  const std::string at = journal_path_.string() + ":" + std::to_string(journal_line_[first]) + ": ";
  const std::string rule =
      " (a journal holds only runs its design asks for; this one belongs to another design or "
      "was edited)";
  if (first.first > sampled) {
    throw core::UsageError(at + "unknown " + what + " id " + std::to_string(first.first) +
                           ": the design has made " + what + "s 1.." + std::to_string(sampled) +
                           rule);
  }
  throw core::UsageError(at + what + " " + std::to_string(first.first) + " on instance seed " +
                         std::to_string(first.second) + " is not a run this design asked for" +
                         rule);
}

void DesignRun::show_progress(long used, long budget, const std::string& where, double best) {
  if (!o_.progress) return;
  const double el =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started_).count();
  const long live_done = done_.load();
  const double eta = live_done > 0 ? el / static_cast<double>(live_done) *
                                         static_cast<double>(std::max(0L, budget - used))
                                   : 0.0;
  const int width = 30;
  const int filled = static_cast<int>(width * static_cast<double>(used) /
                                      static_cast<double>(std::max(1L, budget)));
  char text[512];
  std::snprintf(text, sizeof text, "design [%-*s] %ld/%ld runs, %s, best cost %.4g, ETA %.0f s",
                width, std::string(static_cast<std::size_t>(filled), '#').c_str(), used, budget,
                where.c_str(), best, eta);
  line_.show(text);
}

std::string DesignRun::run_habanero(DesignOutcome& out) {
  std::vector<automode::EvaluationRecord> logged;
  for (const auto& r : journal_.rows)
    logged.push_back({0, r.config_id, 0, r.instance_seed, r.cost});
  automode::ReplayEvaluator* replaying = nullptr;
  int sampled = 0;
  const automode::Evaluator live = [&](const std::vector<automode::Evaluation>& batch) {
    refuse_unasked(replaying->unused_keys(), sampled, "configuration");
    std::vector<std::pair<int, MpiTask>> tasks;
    for (const auto& e : batch) {
      tasks.push_back(
          {e.config_id, {e.instance_seed, automode::to_fsm_string(space_, *e.configuration)}});
    }
    return evaluate_tasks(tasks);
  };
  automode::ReplayEvaluator replay(logged, live);
  replaying = &replay;
  const automode::Evaluator asking = [&](const std::vector<automode::Evaluation>& batch) {
    for (const auto& e : batch) sampled = std::max(sampled, e.config_id);
    return replay(batch);
  };
  const auto progress = [&](const automode::Progress& p) {
    show_progress(
        static_cast<long>(p.evaluations_used), static_cast<long>(p.budget),
        "iteration " + std::to_string(p.iteration) + ", " + std::to_string(p.alive) + " alive",
        p.best_mean_cost);
    return true;
  };
  const auto result = automode::iterated_race(space_, race_, asking, progress);
  if (o_.progress) line_.finish();
  refuse_unasked(replay.unused_keys(), sampled, "configuration");
  out.replayed = static_cast<long>(replay.replayed());
  out.best_fsm = automode::to_fsm_string(space_, result.best);
  out.best_mean_cost = result.best_mean_cost;
  out.evaluations = static_cast<long>(result.evaluations_used);
  out.brief = result.brief_report();
  write_text(o_.out / "best.txt", "# " + out.brief + "\n" + out.best_fsm + "\n");
  std::ostringstream it;
  it << "iteration,budget,configurations,elites_in,new,soft_restart,instances,evaluations,"
        "evaluations_total,alive,best_id,best_mean_cost,best_instances,race_stop\n";
  for (const auto& s : result.iterations) {
    it << s.iteration << ',' << s.budget << ',' << s.configurations << ',' << s.elites_in << ','
       << s.new_configurations << ',' << s.soft_restart << ',' << s.instances << ','
       << s.evaluations << ',' << s.evaluations_total << ',' << s.alive << ',' << s.best_id << ','
       << shortest(s.best_mean_cost) << ',' << s.best_instances << ",\"" << s.race_stop << "\"\n";
  }
  write_text(o_.out / "iterations.csv", it.str());
  std::ostringstream ca;
  ca << "id,parent_id,iteration,fsm\n";
  for (const auto& c : result.candidates) {
    ca << c.id << ',' << c.parent_id << ',' << c.iteration << ",\""
       << automode::to_fsm_string(space_, c.configuration) << "\"\n";
  }
  write_text(o_.out / "candidates.csv", ca.str());
  // The last race's elites, best first (what `habanero serve` offers beside the best).
  std::ostringstream el;
  el << "rank,id,fsm\n";
  for (std::size_t k = 0; k < result.elite_ids.size(); ++k) {
    for (const auto& c : result.candidates) {
      if (c.id != result.elite_ids[k]) continue;
      el << k + 1 << ',' << c.id << ",\"" << automode::to_fsm_string(space_, c.configuration)
         << "\"\n";
    }
  }
  write_text(o_.out / "elites.csv", el.str());
  out.report = result.full_report();
  std::ostringstream ev;
  ev << "iteration,config_id,instance,instance_seed,cost\n";
  for (const auto& r : result.log) {
    ev << r.iteration << ',' << r.config_id << ',' << r.instance << ',' << r.instance_seed << ','
       << shortest(r.cost) << '\n';
  }
  return ev.str();
}

std::string DesignRun::run_evopheromone(DesignOutcome& out) {
  std::vector<automode::NetworkEvaluationRecord> logged;
  for (const auto& r : journal_.rows) logged.push_back({0, r.config_id, r.instance_seed, r.cost});
  automode::NetworkReplayEvaluator* replaying = nullptr;
  int sampled = 0;
  const automode::NetworkEvaluator live = [&](const std::vector<automode::NetworkEvaluation>& b) {
    refuse_unasked(replaying->unused_keys(), sampled, "individual");
    std::vector<std::pair<int, MpiTask>> tasks;
    for (const auto& e : b) tasks.push_back({e.individual_id, {e.seed, network_text(*e.network)}});
    return evaluate_tasks(tasks);
  };
  automode::NetworkReplayEvaluator replay(logged, live);
  replaying = &replay;
  const automode::NetworkEvaluator asking =
      [&](const std::vector<automode::NetworkEvaluation>& batch) {
        for (const auto& e : batch) sampled = std::max(sampled, e.individual_id);
        return replay(batch);
      };
  const auto progress = [&](const automode::GenerationSummary& g) {
    show_progress(static_cast<long>(g.evaluations_total), static_cast<long>(g.budget),
                  "generation " + std::to_string(g.generation), g.best_mean_cost);
    return true;
  };
  const auto result = automode::evostick(evostick_, asking, progress);
  if (o_.progress) line_.finish();
  refuse_unasked(replay.unused_keys(), sampled, "individual");
  out.replayed = static_cast<long>(replay.replayed());
  automode::save_network(o_.out / "best.nn", result.best);
  out.best_fsm = (o_.out / "best.nn").string();
  out.best_mean_cost = result.best_mean_cost;
  out.evaluations = static_cast<long>(result.evaluations_used);
  out.brief = result.brief_report();
  std::ostringstream ge;
  ge << "generation,best_id,best_mean_cost,mean_cost,worst_mean_cost,evaluations,"
        "evaluations_total\n";
  for (const auto& g : result.summaries) {
    ge << g.generation << ',' << g.best_id << ',' << shortest(g.best_mean_cost) << ','
       << shortest(g.mean_cost) << ',' << shortest(g.worst_mean_cost) << ',' << g.evaluations << ','
       << g.evaluations_total << '\n';
  }
  write_text(o_.out / "generations.csv", ge.str());
  out.report = result.full_report();
  std::ostringstream ev;
  ev << "generation,individual_id,seed,cost\n";
  for (const auto& r : result.log) {
    ev << r.generation << ',' << r.individual_id << ',' << r.seed << ',' << shortest(r.cost)
       << '\n';
  }
  return ev.str();
}

// draws.csv: every instance's model, in the order the design first ran it (the instance seed
// is column `seed_column` of evaluations.csv).
void DesignRun::write_draws(const std::string& evaluations_csv, std::size_t seed_column) const {
  std::istringstream rows(evaluations_csv);
  std::string row;
  std::getline(rows, row);
  std::vector<std::uint64_t> instances;
  std::set<std::uint64_t> seen;
  while (std::getline(rows, row)) {
    std::istringstream fields(row);
    std::string f;
    for (std::size_t k = 0; k <= seed_column; ++k) std::getline(fields, f, ',');
    const std::uint64_t seed = std::stoull(f);
    if (seen.insert(seed).second) instances.push_back(seed);
  }
  std::ostringstream dr;
  dr << "# perturbation " << fs::absolute(o_.perturb).string() << " " << draws_->perturbation_hash()
     << ", perturb_seed " << o_.perturb_seed << "\ninstance_seed,path,robot,value\n";
  for (const auto seed : instances) {
    for (const auto& v : draws_->draws(seed)) {
      dr << seed << ',' << v.path << ',' << (v.robot < 0 ? std::string() : std::to_string(v.robot))
         << ',' << core::csv_field(v.value) << '\n';
    }
  }
  write_text(o_.out / "draws.csv", dr.str());
}

DesignOutcome DesignRun::run() {
  DesignOutcome out;
  const std::string evaluations = evo_ ? run_evopheromone(out) : run_habanero(out);
  write_text(o_.out / "evaluations.csv", evaluations);
  if (draws_->perturbed()) write_draws(evaluations, evo_ ? 2 : 3);
  out.simulated = done_.load();
  out.wall_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started_).count();
  out.evaluating_seconds = evaluating_;
  char timing[200];
  std::snprintf(timing, sizeof timing,
                "\nwall %.3f s, simulating %.3f s, racing and sampling overhead %.3f %%\n",
                out.wall_seconds, out.evaluating_seconds,
                100.0 * (1.0 - out.evaluating_seconds / std::max(out.wall_seconds, 1e-9)));
  write_text(o_.out / "summary.txt", out.report + timing + "best: " + out.best_fsm + "\n");
  return out;
}

}  // namespace

DesignOutcome run_design(const DesignOptions& given) { return DesignRun(given).run(); }

}  // namespace habanero::app
