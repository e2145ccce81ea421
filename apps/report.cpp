#include "apps/report.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "apps/media.h"
#include "apps/numbers.h"
#include "design/race_stats.h"
#include "calibration/csv.h"
#include "core/atomic_file.h"
#include "core/error.h"
#include "core/format.h"
#include "study/plots.h"
#include "study/statistics.h"

namespace habanero::app {

namespace fs = std::filesystem;
using core::UsageError;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// One run's value: its score and its cost (lower is better).
struct Value {
  double score = 0.0, cost = 0.0;
};

// mission -> label -> seed -> value, for the design model and for reality.
using Runs = std::map<std::string, std::map<std::string, std::map<std::uint64_t, Value>>>;

struct Table {
  Runs design, reality;
  std::map<std::string, bool> maximise;  // per mission
  std::vector<std::string> label_order;  // first seen first
  std::vector<std::string> sources;
  std::map<std::pair<std::string, std::uint64_t>, Value> real_gap;  // a gap.csv's real rows
};

std::optional<std::uint64_t> parse_seed(const std::string& s) {
  std::uint64_t v = 0;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || end != s.data() + s.size() || s.empty()) return std::nullopt;
  return v;
}

void note_label(Table& t, const std::string& label) {
  if (std::find(t.label_order.begin(), t.label_order.end(), label) == t.label_order.end()) {
    t.label_order.push_back(label);
  }
}

// Reads an evaluate CSV (or, with `model_column`, a gap.csv whose mission is `mission`).
void read_runs(const fs::path& file, bool gap, const std::string& gap_mission, Table& t,
               Runs* into) {
  using namespace calibration;
  const CsvTable table = read_csv(file);
  // evaluate's columns, or gap's; the ones a report does not read are optional. model_hash
  // before model: the matcher would take it for a "model" with a unit.
  std::vector<ColumnSpec> specs = {
      {"label", {{"", 1.0}}, true},       {"seed", {{"", 1.0}}, true},
      {"score", {{"", 1.0}}, true},       {"cost", {{"", 1.0}}, true},
      {"model_hash", {{"", 1.0}}, false}, {gap ? "model" : "mission", {{"", 1.0}}, true},
      {"controller", {{"", 1.0}}, false}, {"warnings", {{"", 1.0}}, false},
      {"profile", {{"", 1.0}}, false},    {"wall_seconds", {{"", 1.0}}, false},
      {"reality", {{"", 1.0}}, false},
  };
  ProblemList problems;
  const auto m = match_columns(table, specs, problems);
  problems.throw_if_any();
  // gap: per (label, seed) the reality values, averaged over the realities afterwards.
  std::map<std::pair<std::string, std::uint64_t>, std::pair<Value, int>> sums;
  for (const CsvRow& row : table.rows) {
    const auto label = cell_label(table, row, m[0], problems);
    const auto score = cell_number(table, row, m[2], problems);
    const auto cost = cell_number(table, row, m[3], problems);
    const auto key = cell_label(table, row, m[5], problems);
    const std::string seed_text = row.cells[static_cast<std::size_t>(m[1].index)];
    const auto seed = parse_seed(seed_text);
    if (!seed) {
      problems.add(table.at(row.line) + "column 'seed': '" + core::printable(seed_text) +
                   "' is not a seed (an integer 0 .. 2^64-1)");
    }
    if (!label || !score || !cost || !key || !seed) continue;
    if (std::abs(*cost) != std::abs(*score)) {
      problems.add(table.at(row.line) + "cost " + core::shortest_number(*cost) +
                   " is neither the score nor minus the score (" + core::shortest_number(*score) +
                   ")");
      continue;
    }
    const std::string mission = gap ? gap_mission : *key;
    if (*score != 0) {
      const bool max = *cost == -*score;
      const auto [it, fresh] = t.maximise.try_emplace(mission, max);
      if (!fresh && it->second != max) {
        problems.add(table.at(row.line) + "mission '" + mission + "' is " +
                     (max ? "maximised" : "minimised") + " here but not in other rows");
        continue;
      }
    }
    note_label(t, *label);
    const Value v{*score, *cost};
    if (gap && *key == "real") {
      auto& slot = t.real_gap[{*label, *seed}];
      slot = v;
      continue;
    }
    if (gap && *key != "design") {
      auto& s = sums[{*label, *seed}];
      s.first.score += v.score;
      s.first.cost += v.cost;
      ++s.second;
      continue;
    }
    auto& slot = (gap ? t.design : *into)[mission][*label];
    if (!slot.emplace(*seed, v).second) {
      problems.add(table.at(row.line) + "a second run of '" + *label + "' on seed " + seed_text +
                   " in mission '" + mission + "'");
    }
  }
  problems.throw_if_any();
  // A study with real runs: reality is the real runs (the pseudo-realities are its own report).
  if (!t.real_gap.empty()) {
    sums.clear();
    for (const auto& [k, v] : t.real_gap) sums[k] = {v, 1};
    t.real_gap.clear();
  }
  for (const auto& [k, s] : sums) {
    auto& slot = t.reality[gap_mission][k.first];
    if (!slot.emplace(k.second, Value{s.first.score / s.second, s.first.cost / s.second}).second) {
      throw core::ModelError(file.string() + ": reality values of '" + k.first + "' on seed " +
                             std::to_string(k.second) + " in mission '" + gap_mission +
                             "' were already given by another file");
    }
  }
  t.sources.push_back(fs::absolute(file).lexically_normal().string());
}

// Paired values of a and b on their common seeds, as costs.
std::pair<std::vector<double>, std::vector<double>> paired(
    const std::map<std::uint64_t, Value>& a, const std::map<std::uint64_t, Value>& b) {
  std::pair<std::vector<double>, std::vector<double>> out;
  for (const auto& [seed, v] : a) {
    if (const auto it = b.find(seed); it != b.end()) {
      out.first.push_back(v.cost);
      out.second.push_back(it->second.cost);
    }
  }
  return out;
}

std::vector<double> scores(const std::map<std::uint64_t, Value>& runs) {
  std::vector<double> v;
  for (const auto& [seed, r] : runs) v.push_back(r.score);
  return v;
}

}  // namespace

nlohmann::json run_report(const ReportOptions& o) {
  if (o.design.empty() && o.reality.empty() && o.gaps.empty()) {
    throw UsageError("report: nothing to report: give --design, --reality or --gap files");
  }
  // The output folder: new, or replaced file by file with --force.
  std::error_code ec;
  if (fs::exists(o.out / "report.json", ec) && !o.force) {
    throw UsageError("--out '" + o.out.string() +
                     "' already holds a report: give --force to "
                     "replace it");
  }
  Table t;
  for (const auto& f : o.design) read_runs(f, false, "", t, &t.design);
  for (const auto& f : o.reality) read_runs(f, false, "", t, &t.reality);
  for (const auto& g : o.gaps) {
    const fs::path dir = fs::is_directory(g, ec) ? g : g.parent_path();
    const fs::path csv = fs::is_directory(g, ec) ? g / "gap.csv" : g;
    nlohmann::json options;
    try {
      options = nlohmann::json::parse(core::read_file(dir / "gap.json").value_or(""));
    } catch (const std::exception& e) {
      throw UsageError("--gap '" + g.string() + "': " + (dir / "gap.json").string() +
                       " is missing or damaged (" + e.what() + ")");
    }
    read_runs(csv, true, fs::path(options.value("mission", std::string("?"))).stem().string(), t,
              nullptr);
  }
  std::set<std::string> missions;
  for (const auto& [m, runs] : t.design) missions.insert(m);
  for (const auto& [m, runs] : t.reality) missions.insert(m);
  if (missions.empty()) throw UsageError("report: the files hold no runs");
  fs::create_directories(o.out, ec);
  if (!fs::is_directory(o.out, ec)) {
    throw UsageError("--out '" + o.out.string() + "': cannot create the folder");
  }

  nlohmann::json report = {{"sources", t.sources}, {"missions", nlohmann::json::array()}};
  std::ostringstream md, tests;
  tests.precision(17);
  tests << "mission,comparison,n,statistic,p_value,exact\n";
  md << "# Report\n\nSources: " << t.sources.size() << " files (report.json lists them). Boxes: "
     << "thin for the design model, thick for reality; notches: median ± 1.58 IQR/√n; whiskers "
        "to the extremes. Drop: mean cost in reality minus in the design model (positive: worse "
        "in reality; in score units, the sign flipped for a maximised mission). Tests: paired "
        "Wilcoxon signed-rank (R: wilcox.test(paired = TRUE)) on "
        "the seeds both sides ran, on costs.\n";
  // Everything is produced, then every file is committed.
  std::vector<std::unique_ptr<core::AtomicFile>> files;
  const auto put = [&](const std::string& name, const std::string& bytes) {
    files.push_back(std::make_unique<core::AtomicFile>((o.out / name).string()));
    files.back()->stream() << bytes;
  };
  const auto put_png = [&](const std::string& name, const cv::Mat& image,
                           const std::string& comment) {
    const auto png = encode_png(image, comment);
    put(name, std::string(png.begin(), png.end()));
  };
  const std::string comment = "habanero report: " + std::to_string(t.sources.size()) + " sources";

  for (const auto& mission : missions) {
    const bool max = t.maximise.count(mission) ? t.maximise[mission] : false;
    study::BoxPlot plot;
    plot.title = mission;
    plot.y_label = std::string("score (") + (max ? "higher" : "lower") + " is better)";
    nlohmann::json jm = {{"mission", mission},
                         {"sense", max ? "maximise" : "minimise"},
                         {"methods", nlohmann::json::array()},
                         {"tests", nlohmann::json::array()}};
    md << "\n## " << mission << " (" << (max ? "maximised" : "minimised") << ")\n\n"
       << "| method | design n | design median | reality n | reality median | drop | "
          "design vs reality: V | p |\n"
       << "|---|---|---|---|---|---|---|---|\n";
    const auto& d = t.design[mission];
    const auto& r = t.reality[mission];
    std::vector<std::string> labels;
    for (const auto& l : t.label_order) {
      if (d.count(l) || r.count(l)) labels.push_back(l);
    }
    for (const auto& l : labels) {
      study::BoxGroup g;
      g.label = l;
      if (d.count(l)) g.design = scores(d.at(l));
      if (r.count(l)) g.reality = scores(r.at(l));
      const auto median = [](const std::vector<double>& v) {
        return v.empty() ? kNaN : study::box_stats(v).median;
      };
      automode::WilcoxonResult w{kNaN, kNaN, 0, false, kNaN};
      std::size_t n = 0;
      if (d.count(l) && r.count(l)) {
        const auto [x, y] = paired(d.at(l), r.at(l));
        n = x.size();
        if (n > 0 && x != y) w = automode::wilcoxon_signed_rank(x, y);
        tests << core::csv_field(mission) << "," << core::csv_field(l + ": design vs reality")
              << "," << n << ","
              << (std::isfinite(w.statistic) ? core::shortest_number(w.statistic) : "NA") << ","
              << (std::isfinite(w.p_value) ? core::shortest_number(w.p_value) : "NA") << ","
              << (w.exact ? "true" : "false") << "\n";
      }
      // The drop: mean cost in reality minus in the design model (positive: worse in reality).
      const auto mean_cost = [](const std::map<std::uint64_t, Value>* runs) {
        if (!runs || runs->empty()) return kNaN;
        double sum = 0;
        for (const auto& [seed, v] : *runs) sum += v.cost;
        return sum / static_cast<double>(runs->size());
      };
      const double drop =
          mean_cost(r.count(l) ? &r.at(l) : nullptr) - mean_cost(d.count(l) ? &d.at(l) : nullptr);
      jm["methods"].push_back({{"label", l},
                               {"drop", json_number(drop)},
                               {"design_n", g.design.size()},
                               {"design_median", json_number(median(g.design))},
                               {"reality_n", g.reality.size()},
                               {"reality_median", json_number(median(g.reality))},
                               {"wilcoxon_v", json_number(w.statistic)},
                               {"wilcoxon_p", json_number(w.p_value)}});
      md << "| " << l << " | " << g.design.size() << " | " << table_number(median(g.design))
         << " | " << g.reality.size() << " | " << table_number(median(g.reality)) << " | "
         << table_number(drop) << " | " << table_number(w.statistic) << " | "
         << table_number(w.p_value, 3) << " |\n";
      plot.groups.push_back(std::move(g));
    }
    // Method against method, in reality when there is one, else in the design model.
    const auto& side = r.empty() ? d : r;
    const std::string where = r.empty() ? "design model" : "reality";
    md << "\nPaired Wilcoxon tests between methods (" << where << "):\n\n"
       << "| pair | n | V | p |\n|---|---|---|---|\n";
    for (std::size_t a = 0; a < labels.size(); ++a) {
      for (std::size_t b = a + 1; b < labels.size(); ++b) {
        if (!side.count(labels[a]) || !side.count(labels[b])) continue;
        const auto [x, y] = paired(side.at(labels[a]), side.at(labels[b]));
        automode::WilcoxonResult w{kNaN, kNaN, 0, false, kNaN};
        if (!x.empty() && x != y) w = automode::wilcoxon_signed_rank(x, y);
        const std::string name = labels[a] + " vs " + labels[b] + " (" + where + ")";
        tests << core::csv_field(mission) << "," << core::csv_field(name) << "," << x.size() << ","
              << (std::isfinite(w.statistic) ? core::shortest_number(w.statistic) : "NA") << ","
              << (std::isfinite(w.p_value) ? core::shortest_number(w.p_value) : "NA") << ","
              << (w.exact ? "true" : "false") << "\n";
        jm["tests"].push_back({{"pair", name},
                               {"n", x.size()},
                               {"v", json_number(w.statistic)},
                               {"p", json_number(w.p_value)}});
        md << "| " << name << " | " << x.size() << " | " << table_number(w.statistic) << " | "
           << table_number(w.p_value, 3) << " |\n";
      }
    }
    put(mission + ".svg", study::to_svg(plot));
    put_png(mission + ".png", study::to_image(plot), comment + ", mission " + mission);
    md << "\n![" << mission << "](" << mission << ".png)\n";
    report["missions"].push_back(jm);
  }

  // Friedman across missions: blocks are (mission, seed) where every method has a value, on
  // reality's values if every mission has them, else the design model's.
  bool all_reality = true;
  for (const auto& m : missions) all_reality = all_reality && !t.reality[m].empty();
  Runs& side = all_reality ? t.reality : t.design;
  std::vector<std::string> methods;
  for (const auto& l : t.label_order) {
    bool everywhere = true;
    for (const auto& m : missions) everywhere = everywhere && side[m].count(l) > 0;
    if (everywhere) methods.push_back(l);
  }
  std::vector<std::vector<double>> blocks;
  for (const auto& m : missions) {
    if (methods.empty()) break;
    for (const auto& [seed, v] : side[m][methods.front()]) {
      std::vector<double> block;
      for (const auto& l : methods) {
        const auto it = side[m][l].find(seed);
        if (it == side[m][l].end()) break;
        block.push_back(it->second.cost);
      }
      if (block.size() == methods.size()) blocks.push_back(std::move(block));
    }
  }
  if (methods.size() >= 2 && blocks.size() >= 2) {
    const auto s = study::friedman_ranks(blocks, 0.95);
    study::RankPlot rp;
    rp.title = std::string("Friedman ranks over ") + std::to_string(missions.size()) +
               " missions (" + (all_reality ? "reality" : "design model") + ")";
    rp.methods = methods;
    rp.summary = s;
    put("ranks.svg", study::to_svg(rp));
    put_png("ranks.png", study::to_image(rp), comment + ", Friedman ranks");
    nlohmann::json jr = {{"on", all_reality ? "reality" : "design model"},
                         {"blocks", s.blocks},
                         {"statistic", json_number(s.statistic)},
                         {"df", s.df},
                         {"p_value", json_number(s.p_value)},
                         {"critical_difference", json_number(s.critical_difference)},
                         {"methods", nlohmann::json::array()}};
    md << "\n## Friedman rank-sum test across missions (" << jr["on"].get<std::string>()
       << ")\n\nBlocks: (mission, seed) pairs where every method ran, " << s.blocks
       << " of them; chi-squared " << table_number(s.statistic) << ", df " << s.df << ", p "
       << table_number(s.p_value, 3)
       << ". Intervals: average rank ± half Conover's critical difference "
          "(95 %): two methods whose intervals do not overlap differ significantly.\n\n"
       << "| method | average rank | 95 % interval |\n|---|---|---|\n";
    for (std::size_t k = 0; k < methods.size(); ++k) {
      jr["methods"].push_back({{"label", methods[k]},
                               {"average_rank", json_number(s.average_ranks[k])},
                               {"ci_low", json_number(s.ci_low[k])},
                               {"ci_high", json_number(s.ci_high[k])}});
      md << "| " << methods[k] << " | " << table_number(s.average_ranks[k]) << " | ["
         << table_number(s.ci_low[k]) << ", " << table_number(s.ci_high[k]) << "] |\n";
    }
    md << "\n![ranks](ranks.png)\n";
    report["friedman"] = jr;
  } else {
    md << "\nNo Friedman test: it needs two methods or more present in every mission, and two "
          "blocks or more.\n";
  }
  put("tests.csv", tests.str());
  put("report.md", md.str());
  put("report.json", report.dump(2) + "\n");
  for (auto& f : files) f->commit();
  return report;
}

}  // namespace habanero::app
