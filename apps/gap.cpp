#include "apps/gap.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iostream>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <numeric>
#include <sstream>
#include <stdexcept>

#include "apps/numbers.h"
#include "apps/score.h"
#include "calibration/csv.h"
#include "core/atomic_file.h"
#include "core/error.h"
#include "core/format.h"
#include "core/random.h"
#include "design/race_stats.h"

namespace habanero::app {

namespace fs = std::filesystem;
using core::UsageError;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// A number for JSON: NaN and infinities as null (JSON has no NaN).

double mean(const std::vector<double>& v) {
  return v.empty() ? kNaN
                   : std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
}

// R's median (type 7 quantile at 0.5).
double median(std::vector<double> v) {
  if (v.empty()) return kNaN;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// The evaluate CSV a model's runs were kept in, read back exactly (17 significant digits).
std::vector<EvaluationRow> read_runs(const fs::path& file) {
  std::ifstream in(file);
  std::string line;
  std::vector<EvaluationRow> rows;
  if (!std::getline(in, line) || line != kEvaluationHeader) {
    throw UsageError(file.string() + ":1: not an evaluate CSV (header '" + core::printable(line) +
                     "'): remove it to run that model again");
  }
  int n = 1;
  while (std::getline(in, line)) {
    ++n;
    // label may be quoted (RFC 4180); the other fields never are.
    std::vector<std::string> f;
    std::string cur;
    bool quoted = false;
    for (std::size_t i = 0; i < line.size(); ++i) {
      const char c = line[i];
      if (quoted) {
        if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
          cur += '"';
          ++i;
        } else if (c == '"') {
          quoted = false;
        } else {
          cur += c;
        }
      } else if (c == '"') {
        quoted = true;
      } else if (c == ',') {
        f.push_back(cur);
        cur.clear();
      } else {
        cur += c;
      }
    }
    f.push_back(cur);
    EvaluationRow r;
    const auto score = f.size() == 10 ? core::parse_number(f[3]) : std::nullopt;
    const auto cost = f.size() == 10 ? core::parse_number(f[4]) : std::nullopt;
    const auto seed = f.size() == 10 ? core::parse_number(f[2]) : std::nullopt;
    if (!score || !cost || !seed) {
      throw UsageError(file.string() + ":" + std::to_string(n) + ": damaged row '" +
                       core::printable(line) + "': remove the file to run that model again");
    }
    r.label = f[0];
    r.controller = std::atoi(f[1].c_str());
    r.seed = std::stoull(f[2]);
    r.score = *score;
    r.cost = *cost;
    r.warnings = std::atoi(f[5].c_str());
    r.mission = f[6];
    r.profile = f[7];
    r.model_hash = f[8];
    r.wall_seconds = core::parse_number(f[9]).value_or(0.0);
    rows.push_back(std::move(r));
  }
  return rows;
}

struct ModelRuns {
  std::string name;  // "design", "reality-001", ...
  int reality = 0;
  fs::path models_dir;
};

// The design model and every reality of the study, in order.
std::vector<ModelRuns> study_models(const GapOptions& o, const fs::path& realities) {
  if (realities.empty()) return {{"design", 0, o.sources.models_dir}};  // real runs only
  nlohmann::json index;
  try {
    index = nlohmann::json::parse(core::read_file(realities / "realities.json").value_or(""));
  } catch (const std::exception& e) {
    throw UsageError((realities / "realities.json").string() + ": damaged (" + e.what() + ")");
  }
  std::vector<ModelRuns> models = {{"design", 0, o.sources.models_dir}};
  for (const auto& r : index["realities"]) {
    models.push_back({r["folder"].get<std::string>(), r["reality"].get<int>(),
                      realities / r["folder"].get<std::string>()});
  }
  return models;
}

fs::path realities_of(const GapOptions& o) {
  return o.perturb.empty() ? o.realities_dir : o.out / "realities";
}

// One scored real run.
struct RealRun {
  std::size_t controller = 0;
  std::uint64_t seed = 0;
  double score = 0.0, cost = 0.0;
  std::string hash;  // the tracking log's FNV-1a
};

// Reads the real-runs file and scores every run (habanero score), in the file's order.
std::vector<RealRun> score_real_runs(const GapOptions& o,
                                     const std::vector<ControllerLine>& controllers) {
  using namespace calibration;
  const CsvTable table = read_csv(o.real_runs);
  const std::vector<ColumnSpec> specs = {{"label", {{"", 1.0}}, true},
                                         {"seed", {{"", 1.0}}, true},
                                         {"tracking", {{"", 1.0}}, true},
                                         {"events", {{"", 1.0}}, false}};
  ProblemList problems;
  const auto m = match_columns(table, specs, problems);
  problems.throw_if_any();
  std::vector<RealRun> runs;
  std::map<std::pair<std::size_t, std::uint64_t>, int> seen;
  const fs::path base = o.real_runs.parent_path();
  for (const CsvRow& row : table.rows) {
    const std::string& label = row.cells[static_cast<std::size_t>(m[0].index)];
    const std::string& seed_text = row.cells[static_cast<std::size_t>(m[1].index)];
    std::size_t c = controllers.size();
    for (std::size_t k = 0; k < controllers.size(); ++k) {
      if (controllers[k].label == label) c = k;
    }
    if (c == controllers.size()) {
      problems.add(table.at(row.line) + "label '" + core::printable(label) +
                   "' is not a controller of " + o.controllers_file);
      continue;
    }
    const auto seed = core::parse_number(seed_text);
    if (!seed || *seed < static_cast<double>(o.first_seed) ||
        *seed > static_cast<double>(o.last_seed) || *seed != std::floor(*seed)) {
      problems.add(table.at(row.line) + "seed '" + core::printable(seed_text) +
                   "' is not one of "
                   "the study's seeds " +
                   std::to_string(o.first_seed) + ".." + std::to_string(o.last_seed) +
                   " (a real run is paired with the design "
                   "model's run on its seed)");
      continue;
    }
    const auto s = static_cast<std::uint64_t>(*seed);
    if (const auto [it, fresh] = seen.try_emplace({c, s}, row.line); !fresh) {
      problems.add(table.at(row.line) + "a second real run of '" + label + "' on seed " +
                   seed_text + " (the first at line " + std::to_string(it->second) + ")");
      continue;
    }
    ScoreOptions so;
    so.sources = o.sources;
    so.tracking = base / row.cells[static_cast<std::size_t>(m[2].index)];
    if (m[3].index >= 0 && !row.cells[static_cast<std::size_t>(m[3].index)].empty()) {
      so.events = base / row.cells[static_cast<std::size_t>(m[3].index)];
    }
    so.duration = o.run.duration;
    for (const auto& f : {so.tracking, so.events}) {
      if (!f.empty() && !fs::is_regular_file(f)) {
        problems.add(table.at(row.line) + "no file '" + f.string() + "'");
      }
    }
    if (!problems.empty()) continue;
    try {
      const auto j = run_score(so);
      runs.push_back({c, s, j["score"].get<double>(), j["cost"].get<double>(),
                      j["tracking"]["hash"].get<std::string>()});
    } catch (const std::exception& e) {
      problems.add(table.at(row.line) + e.what());
    }
  }
  problems.throw_if_any();
  return runs;
}

void check_sources_of_realities(const GapOptions& o) {
  const bool from_file = !o.perturb.empty();
  if (from_file && !o.realities_dir.empty()) {
    throw UsageError("gap: give either --realities DIR or --perturb FILE --count N, not both");
  }
  if (!from_file && o.realities_dir.empty() && o.real_runs.empty()) {
    throw UsageError("gap: give --realities DIR, --perturb FILE --count N or --real FILE");
  }
  if (from_file && o.count < 1) throw UsageError("gap: --perturb needs --count N (N >= 1)");
}

// The study's options, as design.json keeps a design's: a resumed study must be the same one.
nlohmann::json study_options(const GapOptions& o) {
  nlohmann::json options = {
      {"mission", o.sources.mission},
      {"profile", o.sources.profile},
      {"models", fs::absolute(o.sources.models_dir).lexically_normal().string()},
      {"set", o.sources.overrides},
      {"controllers", fs::absolute(o.controllers_file).string()},
      {"controllers_hash",
       core::hex64(core::fnv1a64(core::read_file(o.controllers_file).value_or("")))},
      {"seeds", std::to_string(o.first_seed) + ".." + std::to_string(o.last_seed)},
      {"noise", o.run.noise},
      {"robots", o.run.robots ? nlohmann::json(*o.run.robots) : nlohmann::json()},
      {"duration", o.run.duration ? nlohmann::json(*o.run.duration) : nlohmann::json()},
  };
  if (!o.perturb.empty()) {
    options["perturb"] = fs::absolute(o.perturb).string();
    options["perturb_hash"] = study::load_perturbations(o.perturb).hash;
    options["count"] = o.count;
    options["realities_seed"] = std::to_string(o.realities_seed);
  } else if (!o.realities_dir.empty()) {
    options["realities"] = fs::absolute(o.realities_dir).lexically_normal().string();
    const fs::path index = o.realities_dir / "realities.json";
    if (!fs::is_regular_file(index)) {
      throw UsageError("--realities '" + o.realities_dir.string() +
                       "': no realities.json (write the folder with `habanero realities`)");
    }
    options["realities_hash"] = core::hex64(core::fnv1a64(core::read_file(index).value_or("")));
  }
  if (!o.real_runs.empty()) {
    options["real"] = fs::absolute(o.real_runs).lexically_normal().string();
    options["real_hash"] = core::hex64(core::fnv1a64(core::read_file(o.real_runs).value_or("")));
  }
  return options;
}

// A new study gets a new folder with its gap.json; a resumed one must have the same options.
void open_study_folder(const GapOptions& o, const nlohmann::json& options) {
  const fs::path& out = o.out;
  std::error_code ec;
  if (!o.resume) {
    if (fs::exists(fs::symlink_status(out, ec))) {
      throw UsageError("--out '" + out.string() +
                       "' exists: continue it with --resume, or "
                       "choose another folder");
    }
    if (!fs::create_directories(out / "runs", ec)) {
      throw UsageError("--out '" + out.string() + "': cannot create it: " + ec.message());
    }
    core::AtomicFile f((out / "gap.json").string());
    f.stream() << options.dump(2) << "\n";
    f.commit();
    return;
  }
  const fs::path saved = out / "gap.json";
  if (!fs::is_regular_file(saved)) {
    throw UsageError("--resume '" + out.string() + "': no gap.json: not a gap study folder");
  }
  nlohmann::json before;
  try {
    before = nlohmann::json::parse(core::read_file(saved).value_or(""));
  } catch (const std::exception& e) {
    throw UsageError(saved.string() + ": damaged (" + std::string(e.what()) + ")");
  }
  for (const auto& [key, value] : options.items()) {
    if (!before.contains(key) || before[key] != value) {
      throw UsageError("--resume " + out.string() + ": " + key + " differs: the study ran with " +
                       (before.contains(key) ? before[key].dump() : std::string("none")) +
                       ", now " + value.dump() + " (a resumed study keeps its options)");
    }
  }
  for (const auto& [key, value] : before.items()) {
    if (!options.contains(key)) {
      throw UsageError("--resume " + out.string() + ": the study ran with " + key + " " +
                       value.dump() + ", now without it");
    }
  }
  fs::create_directories(out / "runs", ec);
}

// The realities' folder: drawn into OUT/realities with --perturb (once), else --realities.
fs::path prepare_realities(const GapOptions& o) {
  const bool from_file = !o.perturb.empty();
  fs::path realities = o.realities_dir;
  if (from_file) {
    realities = o.out / "realities";
    if (!fs::exists(realities / "realities.json")) {
      RealitiesOptions r;
      r.perturb = o.perturb;
      r.count = o.count;
      r.seed = o.realities_seed;
      r.out = realities;
      r.models_dir = o.sources.models_dir;
      r.stop = o.stop;
      write_realities(r);
    }
  }
  const nlohmann::json index =
      realities.empty()
          ? nlohmann::json()
          : nlohmann::json::parse(core::read_file(realities / "realities.json").value_or(""),
                                  nullptr, false);
  if (!from_file && index.is_object() && index.contains("models") &&
      fs::path(index["models"].get<std::string>()).lexically_normal() !=
          fs::absolute(o.sources.models_dir).lexically_normal()) {
    std::cerr << "gap: warning: the realities perturb " << index["models"].get<std::string>()
              << ", the design model is " << o.sources.models_dir.string() << "\n";
  }
  return realities;
}

void write_model_runs(const fs::path& file, const std::vector<EvaluationRow>& rows) {
  core::AtomicFile f(file.string());
  f.stream() << evaluation_csv(rows);
  f.commit();
}

// Every missing model's runs at once over the MPI ranks; rows as evaluate writes them.
void run_models_on_ranks(const GapOptions& o, const std::vector<ControllerLine>& controllers,
                         const std::vector<ModelRuns>& models,
                         const std::vector<std::size_t>& missing,
                         std::vector<std::vector<EvaluationRow>>& runs, GapResult& result) {
  std::vector<MpiTask> tasks;
  for (std::size_t m : missing) {
    for (std::size_t c = 0; c < controllers.size(); ++c) {
      for (std::uint64_t s = o.first_seed; s <= o.last_seed; ++s) {
        tasks.push_back({s, std::to_string(m) + " " + std::to_string(c)});
      }
    }
  }
  if (o.progress) {
    std::cerr << "gap: " << missing.size() << " models, " << tasks.size() << " runs on "
              << o.mpi->size() - 1 << " MPI ranks\n";
  }
  const auto answers = o.mpi->evaluate_values(tasks);
  std::size_t k = 0;
  for (std::size_t m : missing) {
    ModelSources s = o.sources;
    s.models_dir = models[m].models_dir;
    const ModelSet set = load_model_set(s);
    for (std::size_t c = 0; c < controllers.size(); ++c) {
      for (std::uint64_t seed = o.first_seed; seed <= o.last_seed; ++seed, ++k) {
        const auto& a = answers[k];
        if (a.size() != 4) throw UsageError("gap: a malformed answer from an MPI worker");
        EvaluationRow row;
        row.label = controllers[c].label;
        row.controller = static_cast<int>(c);
        row.seed = seed;
        row.score = a[0];
        row.cost = a[1];
        row.warnings = static_cast<int>(a[2]);
        row.wall_seconds = a[3];
        row.mission = set.scenario.name;
        row.profile = profile_name(set.profile_kind);
        row.model_hash = set.hash;
        runs[m].push_back(row);
      }
    }
    write_model_runs(o.out / "runs" / (models[m].name + ".csv"), runs[m]);
    ++result.simulated;
  }
}

// Each model's runs: evaluate, kept in runs/MODEL.csv (the unit of --resume); the files
// already there are read back.
std::vector<std::vector<EvaluationRow>> run_models(const GapOptions& o,
                                                   const std::vector<ControllerLine>& controllers,
                                                   const std::vector<ModelRuns>& models,
                                                   GapResult& result) {
  std::vector<std::vector<EvaluationRow>> runs(models.size());
  const std::size_t expected = controllers.size() * (o.last_seed - o.first_seed + 1);
  std::vector<std::size_t> missing;
  for (std::size_t m = 0; m < models.size(); ++m) {
    const fs::path file = o.out / "runs" / (models[m].name + ".csv");
    if (fs::exists(file)) {
      runs[m] = read_runs(file);
      if (runs[m].size() != expected) {
        throw UsageError(file.string() + ": " + std::to_string(runs[m].size()) + " rows, " +
                         std::to_string(expected) +
                         " expected: remove the file to run that model again");
      }
    } else {
      missing.push_back(m);
    }
  }
  if (o.mpi && !missing.empty()) {
    if (o.record) {
      throw UsageError("gap: --record-seeds is not available under mpirun (the ranks return "
                       "scores only): record with a run without MPI, or with evaluate --record");
    }
    run_models_on_ranks(o, controllers, models, missing, runs, result);
    return runs;
  }
  for (std::size_t m : missing) {
    if (o.stop && o.stop->load()) throw core::Interrupted();
    if (o.progress) {
      std::cerr << "gap: model " << m + 1 << "/" << models.size() << " (" << models[m].name
                << "): " << expected << " runs\n";
    }
    EvaluateOptions e;
    e.sources = o.sources;
    e.sources.models_dir = models[m].models_dir;
    e.run = o.run;
    e.controllers_file = o.controllers_file;
    e.first_seed = o.first_seed;
    e.last_seed = o.last_seed;
    e.jobs = o.jobs;
    e.progress = o.progress;
    e.stop = o.stop;
    if (o.record) {
      e.record_dir = o.out / "recordings" / models[m].name;
      e.record_first = o.record_first;
      e.record_last = o.record_last;
    }
    runs[m] = run_evaluate(e);
    write_model_runs(o.out / "runs" / (models[m].name + ".csv"), runs[m]);
    ++result.simulated;
  }
  return runs;
}

// What the report is made from. cost of at(m, c, s): model m, controller c, seed index s
// (lower is better).
struct Study {
  const GapOptions& o;
  const std::vector<ControllerLine>& controllers;
  const std::vector<ModelRuns>& models;
  const std::vector<std::vector<EvaluationRow>>& runs;
  const std::vector<RealRun>& real;
  std::size_t nc = 0, ns = 0;
  std::vector<double> design_means;  // per controller, mean cost in the design model

  const EvaluationRow& at(std::size_t m, std::size_t c, std::size_t s) const {
    return runs[m][c * ns + s];
  }
  bool pseudo() const { return models.size() > 1; }
};

// gap.csv: one row per run, in (model, controller, seed) order, then the real runs: model
// "real", reality -1, the tracking log's hash for a model hash.
std::string gap_csv(const Study& st, GapResult& result) {
  std::ostringstream csv;
  csv.precision(17);
  csv << "label,model,reality,seed,score,cost,model_hash\n";
  for (std::size_t m = 0; m < st.models.size(); ++m) {
    for (const auto& r : st.runs[m]) {
      result.rows.push_back({r.label, st.models[m].name, st.models[m].reality, r.seed, r.score,
                             r.cost, r.model_hash, r.wall_seconds});
      csv << core::csv_field(r.label) << ',' << st.models[m].name << ',' << st.models[m].reality
          << ',' << r.seed << ',' << r.score << ',' << r.cost << ',' << r.model_hash << '\n';
    }
  }
  for (const auto& r : st.real) {
    const std::string& label = st.controllers[r.controller].label;
    result.rows.push_back({label, "real", -1, r.seed, r.score, r.cost, r.hash, 0.0});
    csv << core::csv_field(label) << ",real,-1," << r.seed << ',' << r.score << ',' << r.cost << ','
        << r.hash << '\n';
  }
  return csv.str();
}

// The report's heading and its table of the design model against the pooled realities.
void report_realities(const Study& st, bool maximise, nlohmann::json& report,
                      std::ostringstream& md) {
  const GapOptions& o = st.o;
  const bool from_file = !o.perturb.empty();
  md << "# Reality gap: " << o.sources.mission << ", profile " << o.sources.profile << "\n\n"
     << st.models.size() - 1 << " pseudo-realities"
     << (st.pseudo()
             ? " (" +
                   (from_file ? o.perturb.string() + ", seed " + std::to_string(o.realities_seed)
                              : o.realities_dir.string()) +
                   ")"
             : std::string())
     << (st.real.empty()
             ? std::string()
             : ", " + std::to_string(st.real.size()) + " real runs (" + o.real_runs.string() + ")")
     << ", seeds " << o.first_seed << ".." << o.last_seed << ". The objective is "
     << (maximise ? "maximised (higher scores are better)" : "minimised (lower scores are better)")
     << ". Drop: how much worse in the realities (positive: worse), in score units and "
        "relative to the design model's mean. Wilcoxon: paired over seeds, the design model's "
        "score against the mean of the realities' scores on the same seed.\n\n"
     << "| controller | design mean | design median | realities mean | realities median | drop | "
        "relative drop | Wilcoxon V | p |\n|---|---|---|---|---|---|---|---|---|\n";
  for (std::size_t c = 0; c < st.nc && st.pseudo(); ++c) {
    std::vector<double> design, pooled, design_cost, reality_cost;
    for (std::size_t s = 0; s < st.ns; ++s) {
      design.push_back(st.at(0, c, s).score);
      design_cost.push_back(st.at(0, c, s).cost);
      double sum_cost = 0;
      for (std::size_t m = 1; m < st.models.size(); ++m) {
        pooled.push_back(st.at(m, c, s).score);
        sum_cost += st.at(m, c, s).cost;
      }
      reality_cost.push_back(sum_cost / static_cast<double>(st.models.size() - 1));
    }
    const double drop = mean(reality_cost) - mean(design_cost);
    const double relative = drop / std::abs(mean(design));
    automode::WilcoxonResult w{kNaN, kNaN, 0, false, kNaN};
    bool any_difference = false;
    for (std::size_t s = 0; s < st.ns; ++s) any_difference |= design_cost[s] != reality_cost[s];
    if (any_difference) w = automode::wilcoxon_signed_rank(design_cost, reality_cost);
    nlohmann::json per_reality = nlohmann::json::array();
    for (std::size_t m = 1; m < st.models.size(); ++m) {
      std::vector<double> x;
      for (std::size_t s = 0; s < st.ns; ++s) x.push_back(st.at(m, c, s).score);
      per_reality.push_back({{"model", st.models[m].name},
                             {"mean", json_number(mean(x))},
                             {"median", json_number(median(x))}});
    }
    report["controllers"].push_back({{"label", st.controllers[c].label},
                                     {"design_mean", json_number(mean(design))},
                                     {"design_median", json_number(median(design))},
                                     {"realities_mean", json_number(mean(pooled))},
                                     {"realities_median", json_number(median(pooled))},
                                     {"drop", json_number(drop)},
                                     {"relative_drop", json_number(relative)},
                                     {"wilcoxon_v", json_number(w.statistic)},
                                     {"wilcoxon_p", json_number(w.p_value)},
                                     {"wilcoxon_exact", w.exact},
                                     {"realities", per_reality}});
    md << "| " << st.controllers[c].label << " | " << table_number(mean(design)) << " | "
       << table_number(median(design)) << " | " << table_number(mean(pooled)) << " | "
       << table_number(median(pooled)) << " | " << table_number(drop) << " | "
       << table_number(100 * relative, 3) << " % | " << table_number(w.statistic) << " | "
       << table_number(w.p_value, 3) << " |\n";
  }
  if (!st.pseudo()) md << "(no pseudo-realities)\n";
}

// Real runs: each against the design model's run on its seed. Returns each controller's mean
// real cost (NaN for a controller without real runs).
std::vector<double> report_real_runs(const Study& st, nlohmann::json& report,
                                     std::ostringstream& md) {
  std::vector<double> real_means(st.nc, kNaN);
  if (st.real.empty()) return real_means;
  md << "\n## Real runs\n\nEach real run is paired with the design model's run on its seed "
        "(the seed's start poses, if the arena was set up from them). Drop: mean real cost "
        "minus mean design cost on those seeds.\n\n"
     << "| controller | runs | real mean | real median | design mean (same seeds) | drop | "
        "Wilcoxon V | p |\n|---|---|---|---|---|---|---|---|\n";
  report["real"] = nlohmann::json::array();
  for (std::size_t c = 0; c < st.nc; ++c) {
    std::vector<double> scores_real, cost_real, cost_design, scores_design;
    for (const auto& r : st.real) {
      if (r.controller != c) continue;
      const auto& d = st.at(0, c, static_cast<std::size_t>(r.seed - st.o.first_seed));
      scores_real.push_back(r.score);
      cost_real.push_back(r.cost);
      cost_design.push_back(d.cost);
      scores_design.push_back(d.score);
    }
    if (cost_real.empty()) continue;
    real_means[c] = mean(cost_real);
    const double drop = mean(cost_real) - mean(cost_design);
    automode::WilcoxonResult w{kNaN, kNaN, 0, false, kNaN};
    if (cost_real != cost_design) w = automode::wilcoxon_signed_rank(cost_design, cost_real);
    report["real"].push_back({{"label", st.controllers[c].label},
                              {"runs", cost_real.size()},
                              {"real_mean", json_number(mean(scores_real))},
                              {"real_median", json_number(median(scores_real))},
                              {"design_mean", json_number(mean(scores_design))},
                              {"drop", json_number(drop)},
                              {"wilcoxon_v", json_number(w.statistic)},
                              {"wilcoxon_p", json_number(w.p_value)}});
    md << "| " << st.controllers[c].label << " | " << cost_real.size() << " | "
       << table_number(mean(scores_real)) << " | " << table_number(median(scores_real)) << " | "
       << table_number(mean(scores_design)) << " | " << table_number(drop) << " | "
       << table_number(w.statistic) << " | " << table_number(w.p_value, 3) << " |\n";
  }
  return real_means;
}

// The pairs of controllers another model orders the other way round from the design model
// (both orders strict), as JSON and as text.
std::pair<nlohmann::json, std::string> swapped_pairs(const Study& st,
                                                     const std::vector<double>& means) {
  nlohmann::json list = nlohmann::json::array();
  std::string text;
  for (std::size_t i = 0; i < st.nc; ++i) {
    for (std::size_t j = i + 1; j < st.nc; ++j) {
      const double d = st.design_means[i] - st.design_means[j], r = means[i] - means[j];
      if (d != 0 && r != 0 && (d > 0) != (r > 0)) {
        list.push_back({st.controllers[i].label, st.controllers[j].label});
        text +=
            (text.empty() ? "" : ", ") + st.controllers[i].label + " / " + st.controllers[j].label;
      }
    }
  }
  return {list, text};
}

// Rankings: each model orders the controllers by mean cost (rank 1 best, ties averaged).
void report_rankings(const Study& st, const std::vector<double>& real_means, nlohmann::json& report,
                     std::ostringstream& md) {
  if (st.nc < 2) return;
  md << "\n## Rankings\n\nRank 1 is the best mean in that model. Kendall's tau-b between the "
        "design model's order and each reality's (1: the same order).\n\n"
     << "| model | tau | pairs that swap |\n|---|---|---|\n";
  const auto design_ranks = automode::average_ranks(st.design_means);
  std::vector<double> taus;
  for (std::size_t m = 1; m < st.models.size(); ++m) {
    std::vector<double> means(st.nc);
    for (std::size_t c = 0; c < st.nc; ++c) {
      std::vector<double> x;
      for (std::size_t s = 0; s < st.ns; ++s) x.push_back(st.at(m, c, s).cost);
      means[c] = mean(x);
    }
    const double tau = kendall_tau_b(st.design_means, means);
    taus.push_back(tau);
    const auto [swaps, swapped] = swapped_pairs(st, means);
    const auto ranks = automode::average_ranks(means);
    report["rankings"].push_back({{"model", st.models[m].name},
                                  {"ranks", ranks},
                                  {"kendall_tau", json_number(tau)},
                                  {"swapped_pairs", swaps}});
    md << "| " << st.models[m].name << " | " << table_number(tau, 3) << " | "
       << (swapped.empty() ? "none" : swapped) << " |\n";
  }
  report["design_ranks"] = design_ranks;
  report["mean_kendall_tau"] = json_number(mean(taus));
  if (st.pseudo()) {
    md << "\nMean tau over the pseudo-realities: " << table_number(mean(taus), 3) << ".\n";
  }
  // The real runs' order, when every controller ran at least once.
  if (std::none_of(real_means.begin(), real_means.end(), [](double v) { return std::isnan(v); })) {
    const double tau = kendall_tau_b(st.design_means, real_means);
    const auto [swaps, swapped] = swapped_pairs(st, real_means);
    report["real_ranking"] = {{"ranks", automode::average_ranks(real_means)},
                              {"kendall_tau", json_number(tau)},
                              {"swapped_pairs", swaps}};
    md << "\nReal runs against the design model: tau " << table_number(tau, 3)
       << ", pairs that swap: " << (swapped.empty() ? "none" : swapped) << ".\n";
  }
}

}  // namespace

void serve_gap(const GapOptions& o, MpiSession& mpi) {
  const auto controllers = read_controllers(o.controllers_file);
  std::vector<ModelRuns> models;  // read when the first task comes: rank 0 draws them first
  // Built in place: a ModelSet is not moved (load_model_set's result initialises it).
  std::map<std::size_t, std::unique_ptr<ModelSet>> loaded;
  mpi.serve_values([&](const MpiTask& t) {
    if (models.empty()) models = study_models(o, realities_of(o));
    std::size_t m = 0, c = 0;
    std::istringstream(t.fsm) >> m >> c;
    if (m >= models.size() || c >= controllers.size()) {
      throw UsageError("gap worker: no model " + std::to_string(m) + " or controller " +
                       std::to_string(c));
    }
    auto it = loaded.find(m);
    if (it == loaded.end()) {
      ModelSources s = o.sources;
      s.models_dir = models[m].models_dir;
      it = loaded.emplace(m, std::unique_ptr<ModelSet>(new ModelSet(load_model_set(s)))).first;
    }
    const auto row = evaluate_one(*it->second, o.run, controllers[c], static_cast<int>(c), t.seed);
    return std::vector<double>{row.score, row.cost, static_cast<double>(row.warnings),
                               row.wall_seconds};
  });
}

double kendall_tau_b(const std::vector<double>& x, const std::vector<double>& y) {
  if (x.size() != y.size() || x.size() < 2) {
    throw std::invalid_argument("kendall_tau_b: two vectors of the same size >= 2");
  }
  double concordant = 0, discordant = 0, tied_x = 0, tied_y = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    for (std::size_t j = i + 1; j < x.size(); ++j) {
      const double dx = x[i] - x[j], dy = y[i] - y[j];
      if (dx == 0 && dy == 0) continue;
      if (dx == 0) {
        ++tied_x;
      } else if (dy == 0) {
        ++tied_y;
      } else if ((dx > 0) == (dy > 0)) {
        ++concordant;
      } else {
        ++discordant;
      }
    }
  }
  const double denominator =
      std::sqrt((concordant + discordant + tied_x) * (concordant + discordant + tied_y));
  return denominator == 0 ? kNaN : (concordant - discordant) / denominator;
}

GapResult run_gap(const GapOptions& o) {
  check_sources_of_realities(o);
  const auto controllers = read_controllers(o.controllers_file);
  // The design model is checked before anything is written (and says the objective's sense).
  const ModelSet design_model = load_model_set(o.sources);
  const nlohmann::json options = study_options(o);
  // Real runs are scored (and their files checked) before anything is written.
  const std::vector<RealRun> real =
      o.real_runs.empty() ? std::vector<RealRun>{} : score_real_runs(o, controllers);
  open_study_folder(o, options);
  const std::vector<ModelRuns> models = study_models(o, prepare_realities(o));
  GapResult result;
  result.models = static_cast<int>(models.size());
  const auto runs = run_models(o, controllers, models, result);

  Study st{o, controllers, models, runs, real, controllers.size(), o.last_seed - o.first_seed + 1,
           {}};
  st.design_means.resize(st.nc);
  for (std::size_t c = 0; c < st.nc; ++c) {
    std::vector<double> x;
    for (std::size_t s = 0; s < st.ns; ++s) x.push_back(st.at(0, c, s).cost);
    st.design_means[c] = mean(x);
  }
  const std::string csv = gap_csv(st, result);
  const bool maximise = design_model.mission.objective.sense == automode::Sense::kMaximise;
  nlohmann::json report = {{"options", options},
                           {"controllers", nlohmann::json::array()},
                           {"rankings", nlohmann::json::array()}};
  std::ostringstream md;
  report_realities(st, maximise, report, md);
  const std::vector<double> real_means = report_real_runs(st, report, md);
  report_rankings(st, real_means, report, md);

  core::AtomicFile gap_file((o.out / "gap.csv").string());
  gap_file.stream() << csv;
  core::AtomicFile report_json((o.out / "report.json").string());
  report_json.stream() << report.dump(2) << "\n";
  core::AtomicFile report_md((o.out / "report.md").string());
  report_md.stream() << md.str();
  gap_file.commit();
  report_json.commit();
  report_md.commit();
  return result;
}

}  // namespace habanero::app
