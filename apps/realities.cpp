#include "apps/realities.h"

#include <unistd.h>

#include <algorithm>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "sim/model_set.h"
#include "apps/validate.h"
#include "core/atomic_file.h"
#include "core/error.h"
#include "core/format.h"
#include "core/random.h"
#include "missions/mission.h"

namespace habanero::app {

using core::csv_field;

namespace fs = std::filesystem;
using core::UsageError;

namespace {

// One file of the source models folder: its path relative to the folder, its bytes and, for
// a model file, the parsed document.
struct SourceFile {
  fs::path relative;
  std::string bytes;
  bool xml = false;
  std::string root;
};

std::string read_bytes(const fs::path& p) {
  auto bytes = core::read_file(p);
  if (!bytes) throw UsageError("realities: cannot read '" + p.string() + "'");
  return std::move(*bytes);
}

std::vector<SourceFile> read_models_folder(const fs::path& dir) {
  std::vector<SourceFile> files;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw UsageError("--models '" + dir.string() + "': not a folder");
  for (auto it = fs::recursive_directory_iterator(dir, ec); !ec && it != fs::end(it);
       it.increment(ec)) {
    if (!it->is_regular_file(ec)) continue;
    SourceFile f;
    f.relative = fs::relative(it->path(), dir);
    f.bytes = read_bytes(it->path());
    if (it->path().extension() == ".xml") {
      try {
        const auto doc = core::ModelDocument::parse(f.bytes, it->path().string());
        f.xml = true;
        f.root = doc.root_name();
      } catch (const core::ModelError&) {
        // Not a model file this study can perturb; copied as it is.
      }
    }
    files.push_back(std::move(f));
  }
  if (ec) throw UsageError("--models '" + dir.string() + "': " + ec.message());
  std::sort(files.begin(), files.end(),
            [](const SourceFile& a, const SourceFile& b) { return a.relative < b.relative; });
  return files;
}

std::string entry_where(const study::PerturbationFile& p, std::size_t e) {
  return p.file + ":" + std::to_string(p.entries[e].line) + ": <perturb path=\"" +
         p.entries[e].path + "\">";
}

// For each entry, the source files holding its parameter (an attribute present at the path).
std::vector<std::vector<std::size_t>> targets(const study::PerturbationFile& p,
                                              const std::vector<SourceFile>& files,
                                              const fs::path& dir,
                                              std::vector<std::string>* problems) {
  std::vector<std::vector<std::size_t>> out(p.entries.size());
  for (std::size_t e = 0; e < p.entries.size(); ++e) {
    const std::string& path = p.entries[e].path;
    const std::string root = path.substr(0, path.find('.'));
    std::string first_problem;
    for (std::size_t k = 0; k < files.size(); ++k) {
      if (!files[k].xml || files[k].root != root) continue;
      const auto doc = core::ModelDocument::parse(files[k].bytes, (dir / files[k].relative).string());
      try {
        if (doc.value_at(path, "path")) {
          out[e].push_back(k);
        } else if (first_problem.empty()) {
          first_problem = (dir / files[k].relative).string() + " has no attribute '" +
                          path.substr(path.rfind('.') + 1) + "' there";
        }
      } catch (const UsageError& err) {
        if (first_problem.empty()) first_problem = err.what();
      }
    }
    if (out[e].empty()) {
      problems->push_back(entry_where(p, e) + ": no model file in " + dir.string() +
                          " has this parameter" +
                          (first_problem.empty() ? " (no <" + root + "> file)"
                                                 : " (" + first_problem + ")"));
    }
  }
  return out;
}


void write_file(const fs::path& p, const std::string& bytes) {
  fs::create_directories(p.parent_path());
  std::ofstream out(p, std::ios::binary);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (!out.flush()) throw UsageError("realities: cannot write '" + p.string() + "'");
}

}  // namespace

std::vector<std::string> perturbation_problems(const study::PerturbationFile& file,
                                               const fs::path& models_dir) {
  std::vector<std::string> problems;
  const auto files = read_models_folder(models_dir);
  targets(file, files, models_dir, &problems);
  for (std::size_t e = 0; e < file.entries.size(); ++e) {
    if (file.entries[e].scope == study::Scope::robot &&
        std::none_of(files.begin(), files.end(), [](const SourceFile& f) {
          return f.xml && f.relative == "epuck.xml" && f.root == "epuck";
        })) {
      problems.push_back(entry_where(file, e) + ": scope=\"robot\" varies the folder's "
                         "epuck.xml per robot, and " + models_dir.string() + " has none");
    }
  }
  return problems;
}

RealitiesResult write_realities(const RealitiesOptions& o) {
  const auto perturbations = study::load_perturbations(o.perturb);
  if (o.count < 1) throw UsageError("--count must be >= 1");
  const auto files = read_models_folder(o.models_dir);
  std::vector<std::string> problems = perturbation_problems(perturbations, o.models_dir);
  if (!problems.empty()) {
    std::string m = "realities: the perturbation file does not fit the models:";
    for (const auto& p : problems) m += "\n  " + p;
    throw UsageError(m);
  }
  std::vector<std::string> ignored;
  auto where = targets(perturbations, files, o.models_dir, &ignored);
  // Robot-scope entries: robot k's model is the folder's epuck.xml (after the run's draws)
  // with robot k's draws, written as robots/epuck-NNN.xml; the source's own per-robot files,
  // if it is itself a reality, are replaced.
  const bool per_robot = std::any_of(perturbations.entries.begin(), perturbations.entries.end(),
                                     [](const study::Perturbation& p) { return p.scope == study::Scope::robot; });
  std::size_t robot_base = files.size();
  std::vector<char> skip(files.size(), 0);
  int robots = o.robots;
  if (per_robot) {
    for (std::size_t k = 0; k < files.size(); ++k) {
      if (files[k].relative == "epuck.xml") robot_base = k;
      if (files[k].relative.begin() != files[k].relative.end() &&
          *files[k].relative.begin() == "robots") {
        skip[k] = 1;
      }
    }
    for (auto& w : where) {
      w.erase(std::remove_if(w.begin(), w.end(), [&](std::size_t k) { return skip[k] != 0; }),
              w.end());
    }
    if (robots == 0) {
      for (const auto& f : files) {
        if (!f.xml || f.root != "mission") continue;
        try {
          robots = std::max(robots, automode::load_mission_model(core::ModelDocument::parse(
                                        f.bytes, (o.models_dir / f.relative).string()))
                                        .scenario.robots);
        } catch (const core::ModelError&) {
          // an invalid mission is reported when it is used
        }
      }
      if (robots == 0) robots = 1;
    }
  }

  // The output: a new folder, or (with --force) one an earlier `realities` wrote.
  std::error_code ec;
  const fs::path out = fs::absolute(o.out).lexically_normal();
  const fs::path out_dir = out.has_filename() ? out : out.parent_path();
  if (fs::exists(fs::symlink_status(out_dir, ec))) {
    if (!o.force) {
      throw UsageError("--out '" + o.out.string() + "' exists: give --force to replace it");
    }
    if (!fs::is_directory(out_dir, ec) || !fs::exists(out_dir / "realities.json", ec)) {
      throw UsageError("--out '" + o.out.string() + "': --force replaces only a folder that "
                       "`habanero realities` wrote (with realities.json); this is not one");
    }
  }
  if (!fs::is_directory(out_dir.parent_path(), ec)) {
    throw UsageError("--out '" + o.out.string() + "': folder '" + out_dir.parent_path().string() +
                     "' does not exist");
  }
  const fs::path staging = out_dir.string() + ".tmp-" + std::to_string(::getpid());
  fs::remove_all(staging, ec);
  if (!fs::create_directory(staging, ec)) {
    throw UsageError("--out '" + o.out.string() + "': cannot create '" + staging.string() +
                     "': " + ec.message());
  }
  struct Cleanup {
    fs::path dir;
    bool keep = false;
    ~Cleanup() {
      std::error_code e;
      if (!keep) fs::remove_all(dir, e);
    }
  } cleanup{staging};

  const int width = std::max<int>(3, static_cast<int>(std::to_string(o.count).size()));
  std::ostringstream draws_csv;
  draws_csv << "# habanero realities: perturbation " << perturbations.file << " "
            << perturbations.hash << ", seed " << o.seed << ", count " << o.count
            << ", models " << fs::absolute(o.models_dir).string() << "\n"
            << "reality,entry,line,path,scope,robot,draw,file,nominal,value\n";
  nlohmann::json index = {{"perturbation", fs::absolute(o.perturb).string()},
                          {"perturbation_hash", perturbations.hash},
                          {"seed", std::to_string(o.seed)},
                          {"count", o.count},
                          {"models", fs::absolute(o.models_dir).string()},
                          {"realities", nlohmann::json::array()}};
  RealitiesResult result;
  for (int r = 1; r <= o.count; ++r) {
    if (o.stop && o.stop->load()) throw core::Interrupted();
    std::string name = std::to_string(r);
    name = "reality-" + std::string(static_cast<std::size_t>(width) - name.size(), '0') + name;
    const fs::path folder = staging / name;
    // The documents this reality changes, parsed afresh from the source bytes.
    std::map<std::size_t, core::ModelDocument> changed;
    nlohmann::json draws = nlohmann::json::array();
    std::map<std::size_t, std::vector<std::string>> notes;  // per changed file
    for (std::size_t e = 0; e < perturbations.entries.size(); ++e) {
      const auto& entry = perturbations.entries[e];
      if (entry.scope == study::Scope::robot) continue;
      const double d = study::draw(perturbations, e, o.seed, r, -1);
      const std::string drawn = entry.distribution == study::Distribution::choice
                                    ? entry.values[static_cast<std::size_t>(d)]
                                    : core::shortest_number(d);
      for (std::size_t k : where[e]) {
        auto it = changed.find(k);
        if (it == changed.end()) {
          it = changed
                   .emplace(k, core::ModelDocument::parse(files[k].bytes,
                                                          (folder / files[k].relative).string()))
                   .first;
        }
        const std::string nominal = *it->second.value_at(entry.path, "path");
        const std::string value = study::applied_value(perturbations, e, d, nominal);
        it->second.apply_override(entry.path, value);
        const std::string file = files[k].relative.generic_string();
        draws_csv << r << "," << e + 1 << "," << entry.line << "," << csv_field(entry.path)
                  << ",run,," << csv_field(drawn) << "," << csv_field(file) << ","
                  << csv_field(nominal) << "," << csv_field(value) << "\n";
        draws.push_back({{"entry", e + 1}, {"line", entry.line}, {"path", entry.path},
                         {"draw", drawn}, {"file", file}, {"nominal", nominal}, {"value", value}});
        notes[k].push_back(perturbations.file + ":" + std::to_string(entry.line) + ": " +
                           entry.path + " " + nominal + " -> " + value);
        ++result.draws;
      }
    }
    // Each robot's own model: the run's epuck.xml with the robot's draws.
    std::vector<std::pair<fs::path, core::ModelDocument>> robot_documents;
    std::vector<std::vector<std::string>> robot_notes;
    if (per_robot) {
      const auto base = changed.find(robot_base);
      const std::string base_text = base != changed.end() ? base->second.text() : files[robot_base].bytes;
      for (int k = 0; k < robots; ++k) {
        const fs::path relative = robot_model_file(k);
        auto doc = core::ModelDocument::parse(base_text, (folder / relative).string());
        std::vector<std::string> n;
        for (std::size_t e = 0; e < perturbations.entries.size(); ++e) {
          const auto& entry = perturbations.entries[e];
          if (entry.scope != study::Scope::robot) continue;
          const double d = study::draw(perturbations, e, o.seed, r, k);
          const std::string drawn = entry.distribution == study::Distribution::choice
                                        ? entry.values[static_cast<std::size_t>(d)]
                                        : core::shortest_number(d);
          const std::string nominal = *doc.value_at(entry.path, "path");
          const std::string value = study::applied_value(perturbations, e, d, nominal);
          doc.apply_override(entry.path, value);
          const std::string file = relative.generic_string();
          draws_csv << r << "," << e + 1 << "," << entry.line << "," << csv_field(entry.path)
                    << ",robot," << k << "," << csv_field(drawn) << "," << csv_field(file) << ","
                    << csv_field(nominal) << "," << csv_field(value) << "\n";
          draws.push_back({{"entry", e + 1}, {"line", entry.line}, {"path", entry.path},
                           {"robot", k}, {"draw", drawn}, {"file", file}, {"nominal", nominal},
                           {"value", value}});
          n.push_back(perturbations.file + ":" + std::to_string(entry.line) + ": " + entry.path +
                      " " + nominal + " -> " + value);
          ++result.draws;
        }
        robot_documents.emplace_back(relative, std::move(doc));
        robot_notes.push_back(std::move(n));
      }
    }
    const auto with_comment = [&](std::string text, const std::vector<std::string>& lines) {
      std::string comment = "<!-- Pseudo-reality " + std::to_string(r) + " of " +
                            o.perturb.string() + " (FNV-1a " + perturbations.hash + "), seed " +
                            std::to_string(o.seed) + ", written by `habanero realities`:";
      for (const auto& n : lines) {
        std::string safe = n;  // "--" may not appear in an XML comment
        for (std::size_t pos; (pos = safe.find("--")) != std::string::npos;) safe.replace(pos, 2, "- -");
        comment += "\n     " + safe;
      }
      comment += " -->\n";
      const auto decl = text.find("?>");
      const std::size_t at = text.starts_with("<?xml") && decl != std::string::npos
                                 ? text.find('\n', decl) + 1
                                 : 0;
      text.insert(at, comment);
      return text;
    };
    for (std::size_t k = 0; k < robot_documents.size(); ++k) {
      write_file(folder / robot_documents[k].first,
                 with_comment(robot_documents[k].second.text(), robot_notes[k]));
    }
    // Every file, the changed ones with a comment saying what changed.
    for (std::size_t k = 0; k < files.size(); ++k) {
      if (skip[k]) continue;
      const auto it = changed.find(k);
      if (it == changed.end()) {
        write_file(folder / files[k].relative, files[k].bytes);
        continue;
      }
      write_file(folder / files[k].relative, with_comment(it->second.text(), notes[k]));
    }
    // A draw that makes an invalid model is refused here, naming it, before any run.
    std::vector<std::pair<fs::path, const std::vector<std::string>*>> written;
    for (const auto& [k, doc] : changed) {
      (void)doc;
      written.emplace_back(files[k].relative, &notes[k]);
    }
    for (std::size_t k = 0; k < robot_documents.size(); ++k) {
      written.emplace_back(robot_documents[k].first, &robot_notes[k]);
    }
    for (const auto& [relative, file_notes] : written) {
      const auto found = validate_model_file(folder / relative);
      if (!found.empty()) {
        std::string m = "realities: reality " + std::to_string(r) + " (seed " +
                        std::to_string(o.seed) + ") makes an invalid model:";
        for (const auto& n : *file_notes) m += "\n  drew " + n + " in " + relative.generic_string();
        // Named as the file would have been (the staging folder is removed).
        for (std::string p : found) {
          if (const auto pos = p.find(staging.string()); pos != std::string::npos) {
            p.replace(pos, staging.string().size(), out_dir.string());
          }
          m += "\n  " + p;
        }
        m += "\n  (nothing was written)";
        throw UsageError(m);
      }
    }
    // Its model hashes, as every command would compute them, per mission and profile.
    nlohmann::json hashes = nlohmann::json::object();
    for (const auto& f : files) {
      if (!f.xml || f.root != "mission") continue;
      for (const char* profile : {"physics", "abstract"}) {
        ModelSources s;
        s.models_dir = folder;
        s.mission = (folder / f.relative).string();
        s.profile = profile;
        try {
          hashes[f.relative.stem().string()][profile] = load_model_set(s).hash;
        } catch (const std::exception& err) {
          throw UsageError("realities: reality " + std::to_string(r) + ": mission " +
                           f.relative.string() + ", profile " + profile + ": " + err.what());
        }
      }
    }
    const nlohmann::json info = {{"reality", r},
                                 {"folder", name},
                                 {"seed", std::to_string(o.seed)},
                                 {"perturbation", fs::absolute(o.perturb).string()},
                                 {"perturbation_hash", perturbations.hash},
                                 {"draws", draws},
                                 {"model_hash", hashes}};
    write_file(folder / "reality.json", info.dump(2) + "\n");
    index["realities"].push_back({{"reality", r}, {"folder", name}, {"model_hash", hashes}});
    result.folders.push_back(out_dir / name);
  }
  write_file(staging / "draws.csv", draws_csv.str());
  write_file(staging / "realities.json", index.dump(2) + "\n");
  // Into place: the old folder (with --force) goes only once the new one is complete.
  if (fs::exists(fs::symlink_status(out_dir, ec))) {
    const fs::path old = out_dir.string() + ".old-" + std::to_string(::getpid());
    fs::rename(out_dir, old, ec);
    if (ec) throw UsageError("--out '" + o.out.string() + "': cannot replace it: " + ec.message());
    fs::rename(staging, out_dir, ec);
    if (ec) {
      std::error_code back;
      fs::rename(old, out_dir, back);
      throw UsageError("--out '" + o.out.string() + "': cannot write it: " + ec.message());
    }
    fs::remove_all(old, ec);
  } else {
    fs::rename(staging, out_dir, ec);
    if (ec) throw UsageError("--out '" + o.out.string() + "': cannot write it: " + ec.message());
  }
  cleanup.keep = true;
  return result;
}

}  // namespace habanero::app
