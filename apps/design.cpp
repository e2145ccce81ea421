#include "apps/design.h"
#include "apps/progress.h"

#include <chrono>
#include <cstdio>
#include <fstream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "automode/fsm_string.h"
#include "automode/evopheromone.h"
#include "automode/iterated_race.h"
#include "automode/param_space.h"
#include "core/atomic_file.h"
#include "core/error.h"
#include "core/model.h"

namespace habanero::app {

namespace {

namespace fs = std::filesystem;

nlohmann::json options_json(const DesignOptions& o) {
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
  return j;
}

void write_text(const fs::path& path, const std::string& text) {
  core::AtomicFile f(path);
  f.stream() << text;
  f.commit();
}

// The journal: one line per completed evaluation, "config_id,instance_seed,cost", appended and
// flushed as each finishes (completion order, any thread).
std::vector<automode::EvaluationRecord> read_journal(const fs::path& path) {
  std::vector<automode::EvaluationRecord> log;
  std::ifstream in(path);
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) {
    if (n == 1 || line.empty()) continue;  // header
    std::istringstream s(line);
    std::string a, b, c;
    if (!std::getline(s, a, ',') || !std::getline(s, b, ',') || !std::getline(s, c)) {
      // A line cut by a kill mid-write is the only damage a journal can take: drop it.
      continue;
    }
    const auto id = core::parse_number(a), seed = core::parse_number(b),
               cost = core::parse_number(c);
    if (!id || !seed || !cost) continue;
    automode::EvaluationRecord r;
    r.config_id = static_cast<int>(*id);
    r.instance_seed = static_cast<std::uint64_t>(*seed);
    r.cost = *cost;
    log.push_back(r);
  }
  return log;
}

std::string shortest(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

}  // namespace

DesignOptions resolved_for_resume(const DesignOptions& given) {
  DesignOptions o = given;
  std::ifstream in(o.out / "design.json");
  if (!in) throw core::UsageError("--resume: no design.json in '" + o.out.string() + "'");
  nlohmann::json j;
  try {
    in >> j;
    o.method = j.at("method");
    o.sources.mission = j.at("mission");
    o.sources.profile = j.at("profile");
    o.sources.overrides = j.at("overrides").get<std::vector<std::string>>();
    o.budget = j.at("budget");
    o.seed = j.at("seed");
    o.run.noise = j.at("noise");
    if (j.contains("robots")) o.run.robots = j["robots"].get<int>();
    if (j.contains("duration")) o.run.duration = j["duration"].get<double>();
  } catch (const std::exception& e) {
    throw core::UsageError("--resume: " + (o.out / "design.json").string() + ": " + e.what());
  }
  return o;
}

void serve_design(const DesignOptions& given, MpiSession& mpi) {
  const DesignOptions o = given.resume ? resolved_for_resume(given) : given;
  const ModelSet models = load_model_set(o.sources);
  mpi.serve([&](const MpiTask& t) { return evaluate_controller(models, o.run, t); });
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
                               controller_factory(c, models.modules), task.seed, run.steps, {}, stop)
      .cost;
}

DesignOutcome run_design(const DesignOptions& given) {
  DesignOptions o = given;
  if (o.method != "habanero" && o.method != "evopheromone") {
    throw core::UsageError("--method: '" + o.method + "' is not a method (habanero, evopheromone)");
  }
  if (o.jobs < 1) throw core::UsageError("-j: must be at least 1");
  if (o.out.empty()) throw core::UsageError("--out: a folder is required");
  std::error_code ec;
  const fs::path journal_path = o.out / "journal.csv";
  std::vector<automode::EvaluationRecord> journal;
  if (o.resume) {
    o = resolved_for_resume(o);
    journal = read_journal(journal_path);
  } else {
    fs::create_directories(o.out, ec);
    if (ec || !fs::is_directory(o.out)) {
      throw core::UsageError("--out: cannot create folder '" + o.out.string() + "'");
    }
    if (fs::exists(journal_path)) {
      throw core::UsageError("--out: '" + o.out.string() +
                             "' holds a design already (journal.csv): use --resume, or another "
                             "folder");
    }
    write_text(o.out / "design.json", options_json(o).dump(2) + "\n");
  }

  const ModelSet models = load_model_set(o.sources);
  const bool evo = o.method == "evopheromone";
  const auto space = automode::habanero_param_space();
  automode::IteratedRaceOptions race;
  race.max_experiments = o.budget;
  race.seed = o.seed;
  automode::EvoStickOptions evostick;
  evostick.max_evaluations = o.budget;
  evostick.seed = o.seed;
  if (evo) {
    const long generation = static_cast<long>(evostick.population) * evostick.seeds_per_generation;
    if (o.budget < generation) {
      throw core::UsageError("--budget: " + std::to_string(o.budget) +
                             " runs is below one EvoStick generation (" +
                             std::to_string(generation) + " = 100 individuals x 10 seeds)");
    }
    automode::validate(evostick);
  } else {
    automode::validate(race);
    const auto minimum = automode::minimum_budget(race, space.variable_count());
    if (o.budget < minimum) {
      throw core::UsageError("--budget: " + std::to_string(o.budget) +
                             " runs is below irace's minimum for the Habanero space (" +
                             std::to_string(minimum) + ")");
    }
  }

  std::ofstream journal_out(journal_path, std::ios::app);
  if (!journal_out) throw core::UsageError("--out: cannot write " + journal_path.string());
  if (journal.empty() && fs::file_size(journal_path, ec) == 0) {
    journal_out << "config_id,instance_seed,cost\n" << std::flush;
  }
  std::mutex journal_mutex;
  const auto started = std::chrono::steady_clock::now();
  std::atomic<long> done{0};
  double evaluating = 0.0;

  // One backend for both methods: a batch of (journal key, task) evaluated on `jobs` threads or
  // on the MPI worker ranks, costs by index (so neither the thread count nor the number of ranks
  // changes anything), every finished run appended to the journal.
  const auto evaluate_tasks = [&](const std::vector<std::pair<int, MpiTask>>& batch) {
    const auto t0 = std::chrono::steady_clock::now();
    std::vector<double> costs(batch.size());
    auto log = [&](std::size_t k) {
      journal_out << batch[k].first << ',' << batch[k].second.seed << ',' << shortest(costs[k])
                  << '\n';
      ++done;
    };
    if (o.mpi) {
      if (o.stop && o.stop->load()) throw core::Interrupted();
      std::vector<MpiTask> tasks;
      for (const auto& b : batch) tasks.push_back(b.second);
      costs = o.mpi->evaluate(tasks);
      std::lock_guard<std::mutex> lock(journal_mutex);
      for (std::size_t k = 0; k < batch.size(); ++k) log(k);
      journal_out << std::flush;
    } else {
      std::atomic<std::size_t> next{0};
      std::exception_ptr error;
      std::mutex error_mutex;
      auto worker = [&] {
        for (std::size_t k; (k = next.fetch_add(1)) < batch.size();) {
          try {
            if (o.stop && o.stop->load()) throw core::Interrupted();
            costs[k] = evaluate_controller(models, o.run, batch[k].second, o.stop);
            std::lock_guard<std::mutex> lock(journal_mutex);
            log(k);
            journal_out << std::flush;
          } catch (...) {
            std::lock_guard<std::mutex> lock(error_mutex);
            if (!error) error = std::current_exception();
            next = batch.size();
          }
        }
      };
      std::vector<std::thread> threads;
      for (int t = 1; t < o.jobs; ++t) threads.emplace_back(worker);
      worker();
      for (auto& t : threads) t.join();
      if (error) std::rethrow_exception(error);
    }
    evaluating += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return costs;
  };
  ProgressLine line;
  const auto bar = [&](long used, long budget, const std::string& where, double best) {
    if (!o.progress) return;
    const double el =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    const long live_done = done.load();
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
    line.show(text);
  };

  DesignOutcome out;
  const long replayable = static_cast<long>(journal.size());
  std::ostringstream ev;
  if (!evo) {
    const automode::Evaluator live = [&](const std::vector<automode::Evaluation>& batch) {
      std::vector<std::pair<int, MpiTask>> tasks;
      for (const auto& e : batch) {
        tasks.push_back({e.config_id,
                         {e.instance_seed, automode::to_fsm_string(space, *e.configuration)}});
      }
      return evaluate_tasks(tasks);
    };
    automode::ReplayEvaluator replay(journal, live);
    const auto progress = [&](const automode::Progress& p) {
      bar(static_cast<long>(p.evaluations_used), static_cast<long>(p.budget),
          "iteration " + std::to_string(p.iteration) + ", " + std::to_string(p.alive) + " alive",
          p.best_mean_cost);
      return true;
    };
    const auto result = automode::iterated_race(space, race, replay.evaluator(), progress);
    if (o.progress) line.finish();
    out.best_fsm = automode::to_fsm_string(space, result.best);
    out.best_mean_cost = result.best_mean_cost;
    out.evaluations = static_cast<long>(result.evaluations_used);
    out.brief = result.brief_report();
    write_text(o.out / "best.txt", "# " + out.brief + "\n" + out.best_fsm + "\n");
    std::ostringstream it;
    it << "iteration,budget,configurations,elites_in,new,soft_restart,instances,evaluations,"
          "evaluations_total,alive,best_id,best_mean_cost,best_instances,race_stop\n";
    for (const auto& s : result.iterations) {
      it << s.iteration << ',' << s.budget << ',' << s.configurations << ',' << s.elites_in
         << ',' << s.new_configurations << ',' << s.soft_restart << ',' << s.instances << ','
         << s.evaluations << ',' << s.evaluations_total << ',' << s.alive << ',' << s.best_id
         << ',' << shortest(s.best_mean_cost) << ',' << s.best_instances << ",\""
         << s.race_stop << "\"\n";
    }
    write_text(o.out / "iterations.csv", it.str());
    ev << "iteration,config_id,instance,instance_seed,cost\n";
    for (const auto& r : result.log) {
      ev << r.iteration << ',' << r.config_id << ',' << r.instance << ',' << r.instance_seed
         << ',' << shortest(r.cost) << '\n';
    }
    std::ostringstream ca;
    ca << "id,parent_id,iteration,fsm\n";
    for (const auto& c : result.candidates) {
      ca << c.id << ',' << c.parent_id << ',' << c.iteration << ",\""
         << automode::to_fsm_string(space, c.configuration) << "\"\n";
    }
    write_text(o.out / "candidates.csv", ca.str());
    out.report = result.full_report();
  } else {
    std::vector<automode::NetworkEvaluationRecord> logged;
    for (const auto& r : journal) logged.push_back({0, r.config_id, r.instance_seed, r.cost});
    const automode::NetworkEvaluator live = [&](const std::vector<automode::NetworkEvaluation>& b) {
      std::vector<std::pair<int, MpiTask>> tasks;
      for (const auto& e : b) tasks.push_back({e.individual_id, {e.seed, network_text(*e.network)}});
      return evaluate_tasks(tasks);
    };
    automode::NetworkReplayEvaluator replay(logged, live);
    const auto progress = [&](const automode::GenerationSummary& g) {
      bar(static_cast<long>(g.evaluations_total), static_cast<long>(g.budget),
          "generation " + std::to_string(g.generation), g.best_mean_cost);
      return true;
    };
    const auto result = automode::evostick(evostick, replay.evaluator(), progress);
    if (o.progress) line.finish();
    automode::save_network(o.out / "best.nn", result.best);
    out.best_fsm = (o.out / "best.nn").string();
    out.best_mean_cost = result.best_mean_cost;
    out.evaluations = static_cast<long>(result.evaluations_used);
    out.brief = result.brief_report();
    std::ostringstream ge;
    ge << "generation,best_id,best_mean_cost,mean_cost,worst_mean_cost,evaluations,"
          "evaluations_total\n";
    for (const auto& g : result.summaries) {
      ge << g.generation << ',' << g.best_id << ',' << shortest(g.best_mean_cost) << ','
         << shortest(g.mean_cost) << ',' << shortest(g.worst_mean_cost) << ',' << g.evaluations
         << ',' << g.evaluations_total << '\n';
    }
    write_text(o.out / "generations.csv", ge.str());
    ev << "generation,individual_id,seed,cost\n";
    for (const auto& r : result.log) {
      ev << r.generation << ',' << r.individual_id << ',' << r.seed << ',' << shortest(r.cost)
         << '\n';
    }
    out.report = result.full_report();
  }
  write_text(o.out / "evaluations.csv", ev.str());
  out.replayed = std::min(replayable, out.evaluations);
  out.wall_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  out.evaluating_seconds = evaluating;
  char timing[200];
  std::snprintf(timing, sizeof timing,
                "\nwall %.3f s, simulating %.3f s, racing and sampling overhead %.3f %%\n",
                out.wall_seconds, out.evaluating_seconds,
                100.0 * (1.0 - out.evaluating_seconds / std::max(out.wall_seconds, 1e-9)));
  write_text(o.out / "summary.txt", out.report + timing + "best: " + out.best_fsm + "\n");
  return out;
}

}  // namespace habanero::app
