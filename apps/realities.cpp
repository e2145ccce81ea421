#include "apps/realities.h"

#include <unistd.h>

#include <algorithm>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "apps/validate.h"
#include "core/atomic_file.h"
#include "core/error.h"
#include "core/format.h"
#include "core/random.h"
#include "missions/mission.h"
#include "sim/model_set.h"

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
      const auto doc =
          core::ModelDocument::parse(files[k].bytes, (dir / files[k].relative).string());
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
      problems->push_back(
          entry_where(p, e) + ": no model file in " + dir.string() + " has this parameter" +
          (first_problem.empty() ? " (no <" + root + "> file)" : " (" + first_problem + ")"));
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
      problems.push_back(entry_where(file, e) +
                         ": scope=\"robot\" varies the folder's "
                         "epuck.xml per robot, and " +
                         models_dir.string() + " has none");
    }
  }
  return problems;
}

namespace {

// Inserts an XML comment saying what this reality changed after the XML declaration (or at the
// start) of `text`.
std::string with_comment(std::string text, const std::string& heading,
                         const std::vector<std::string>& lines) {
  std::string comment = heading;
  for (const auto& n : lines) {
    std::string safe = n;  // "--" may not appear in an XML comment
    for (std::size_t pos; (pos = safe.find("--")) != std::string::npos;)
      safe.replace(pos, 2, "- -");
    comment += "\n     " + safe;
  }
  comment += " -->\n";
  const auto decl = text.find("?>");
  const std::size_t at =
      text.starts_with("<?xml") && decl != std::string::npos ? text.find('\n', decl) + 1 : 0;
  text.insert(at, comment);
  return text;
}

// One `habanero realities`: the source folder and what each entry changes (constructor), the
// staging folder, one reality at a time into it, then the folder into place. Nothing appears
// at --out unless every reality was written and is valid.
class RealitiesWriter {
 public:
  explicit RealitiesWriter(const RealitiesOptions& o);
  RealitiesResult write();

 private:
  void find_robot_models();
  void make_staging();
  void write_reality(int r);
  // Draws entry e for reality r (robot -1: the run's draw), applies it to `doc`, and records
  // it in draws.csv, the reality's draws and the file's notes.
  void apply_draw(std::size_t e, int r, int robot, core::ModelDocument& doc, const fs::path& file,
                  nlohmann::json& draws, std::vector<std::string>& notes);
  void check_reality(
      int r, const fs::path& folder,
      const std::vector<std::pair<fs::path, const std::vector<std::string>*>>& written) const;
  nlohmann::json model_hashes(int r, const fs::path& folder) const;
  void move_into_place();

  const RealitiesOptions& o_;
  study::PerturbationFile perturbations_;
  std::vector<SourceFile> files_;
  std::vector<std::vector<std::size_t>> where_;  // per entry, the files it changes
  bool per_robot_ = false;
  std::size_t robot_base_ = 0;  // the file each robot's model starts from (epuck.xml)
  std::vector<char> skip_;      // source files not copied (the source's own robots/)
  int robots_ = 0;
  fs::path out_dir_, staging_;
  std::ostringstream draws_csv_;
  nlohmann::json index_;
  RealitiesResult result_;
};

RealitiesWriter::RealitiesWriter(const RealitiesOptions& o)
    : o_(o), perturbations_(study::load_perturbations(o.perturb)) {
  if (o_.count < 1) throw UsageError("--count must be >= 1");
  files_ = read_models_folder(o_.models_dir);
  std::vector<std::string> problems = perturbation_problems(perturbations_, o_.models_dir);
  if (!problems.empty()) {
    std::string m = "realities: the perturbation file does not fit the models:";
    for (const auto& p : problems) m += "\n  " + p;
    throw UsageError(m);
  }
  std::vector<std::string> ignored;
  where_ = targets(perturbations_, files_, o_.models_dir, &ignored);
  find_robot_models();
}

// Robot-scope entries: robot k's model is the folder's epuck.xml (after the run's draws) with
// robot k's draws, written as robots/epuck-NNN.xml; the source's own per-robot files, if it is
// itself a reality, are replaced.
void RealitiesWriter::find_robot_models() {
  per_robot_ =
      std::any_of(perturbations_.entries.begin(), perturbations_.entries.end(),
                  [](const study::Perturbation& p) { return p.scope == study::Scope::robot; });
  robot_base_ = files_.size();
  skip_.assign(files_.size(), 0);
  robots_ = o_.robots;
  if (!per_robot_) return;
  for (std::size_t k = 0; k < files_.size(); ++k) {
    if (files_[k].relative == "epuck.xml") robot_base_ = k;
    if (files_[k].relative.begin() != files_[k].relative.end() &&
        *files_[k].relative.begin() == "robots") {
      skip_[k] = 1;
    }
  }
  for (auto& w : where_) {
    w.erase(std::remove_if(w.begin(), w.end(), [&](std::size_t k) { return skip_[k] != 0; }),
            w.end());
  }
  if (robots_ != 0) return;
  for (const auto& f : files_) {
    if (!f.xml || f.root != "mission") continue;
    try {
      robots_ = std::max(
          robots_, automode::load_mission_model(
                       core::ModelDocument::parse(f.bytes, (o_.models_dir / f.relative).string()))
                       .scenario.robots);
    } catch (const core::ModelError&) {
      // an invalid mission is reported when it is used
    }
  }
  if (robots_ == 0) robots_ = 1;
}

// The output: a new folder, or (with --force) one an earlier `realities` wrote; written first
// into a staging folder beside it.
void RealitiesWriter::make_staging() {
  std::error_code ec;
  const fs::path out = fs::absolute(o_.out).lexically_normal();
  out_dir_ = out.has_filename() ? out : out.parent_path();
  if (fs::exists(fs::symlink_status(out_dir_, ec))) {
    if (!o_.force) {
      throw UsageError("--out '" + o_.out.string() + "' exists: give --force to replace it");
    }
    if (!fs::is_directory(out_dir_, ec) || !fs::exists(out_dir_ / "realities.json", ec)) {
      throw UsageError("--out '" + o_.out.string() +
                       "': --force replaces only a folder that "
                       "`habanero realities` wrote (with realities.json); this is not one");
    }
  }
  if (!fs::is_directory(out_dir_.parent_path(), ec)) {
    throw UsageError("--out '" + o_.out.string() + "': folder '" + out_dir_.parent_path().string() +
                     "' does not exist");
  }
  staging_ = out_dir_.string() + ".tmp-" + std::to_string(::getpid());
  fs::remove_all(staging_, ec);
  if (!fs::create_directory(staging_, ec)) {
    throw UsageError("--out '" + o_.out.string() + "': cannot create '" + staging_.string() +
                     "': " + ec.message());
  }
}

void RealitiesWriter::apply_draw(std::size_t e, int r, int robot, core::ModelDocument& doc,
                                 const fs::path& file_path, nlohmann::json& draws,
                                 std::vector<std::string>& notes) {
  const auto& entry = perturbations_.entries[e];
  const double d = study::draw(perturbations_, e, o_.seed, r, robot);
  const std::string drawn = entry.distribution == study::Distribution::choice
                                ? entry.values[static_cast<std::size_t>(d)]
                                : core::shortest_number(d);
  const std::string nominal = *doc.value_at(entry.path, "path");
  const std::string value = study::applied_value(perturbations_, e, d, nominal);
  doc.apply_override(entry.path, value);
  const std::string file = file_path.generic_string();
  draws_csv_ << r << "," << e + 1 << "," << entry.line << "," << csv_field(entry.path)
             << (robot < 0 ? ",run," : ",robot," + std::to_string(robot)) << "," << csv_field(drawn)
             << "," << csv_field(file) << "," << csv_field(nominal) << "," << csv_field(value)
             << "\n";
  nlohmann::json d_json = {{"entry", e + 1}, {"line", entry.line}, {"path", entry.path},
                           {"draw", drawn},  {"file", file},       {"nominal", nominal},
                           {"value", value}};
  if (robot >= 0) d_json["robot"] = robot;
  draws.push_back(std::move(d_json));
  notes.push_back(perturbations_.file + ":" + std::to_string(entry.line) + ": " + entry.path + " " +
                  nominal + " -> " + value);
  ++result_.draws;
}

// A draw that makes an invalid model is refused here, naming it, before any run.
void RealitiesWriter::check_reality(
    int r, const fs::path& folder,
    const std::vector<std::pair<fs::path, const std::vector<std::string>*>>& written) const {
  for (const auto& [relative, file_notes] : written) {
    const auto found = validate_model_file(folder / relative);
    if (found.empty()) continue;
    std::string m = "realities: reality " + std::to_string(r) + " (seed " +
                    std::to_string(o_.seed) + ") makes an invalid model:";
    for (const auto& n : *file_notes) m += "\n  drew " + n + " in " + relative.generic_string();
    // Named as the file would have been (the staging folder is removed).
    for (std::string p : found) {
      if (const auto pos = p.find(staging_.string()); pos != std::string::npos) {
        p.replace(pos, staging_.string().size(), out_dir_.string());
      }
      m += "\n  " + p;
    }
    m += "\n  (nothing was written)";
    throw UsageError(m);
  }
}

// A reality's model hashes, as every command would compute them, per mission and profile.
nlohmann::json RealitiesWriter::model_hashes(int r, const fs::path& folder) const {
  nlohmann::json hashes = nlohmann::json::object();
  for (const auto& f : files_) {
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
  return hashes;
}

void RealitiesWriter::write_reality(int r) {
  const int width = std::max<int>(3, static_cast<int>(std::to_string(o_.count).size()));
  std::string name = std::to_string(r);
  name = "reality-" + std::string(static_cast<std::size_t>(width) - name.size(), '0') + name;
  const fs::path folder = staging_ / name;
  // The documents this reality changes, parsed afresh from the source bytes.
  std::map<std::size_t, core::ModelDocument> changed;
  nlohmann::json draws = nlohmann::json::array();
  std::map<std::size_t, std::vector<std::string>> notes;  // per changed file
  for (std::size_t e = 0; e < perturbations_.entries.size(); ++e) {
    if (perturbations_.entries[e].scope == study::Scope::robot) continue;
    for (std::size_t k : where_[e]) {
      auto it = changed.find(k);
      if (it == changed.end()) {
        it = changed
                 .emplace(k, core::ModelDocument::parse(files_[k].bytes,
                                                        (folder / files_[k].relative).string()))
                 .first;
      }
      apply_draw(e, r, -1, it->second, files_[k].relative, draws, notes[k]);
    }
  }
  // Each robot's own model: the run's epuck.xml with the robot's draws.
  std::vector<std::pair<fs::path, core::ModelDocument>> robot_documents;
  std::vector<std::vector<std::string>> robot_notes;
  if (per_robot_) {
    const auto base = changed.find(robot_base_);
    const std::string base_text =
        base != changed.end() ? base->second.text() : files_[robot_base_].bytes;
    for (int k = 0; k < robots_; ++k) {
      const fs::path relative = robot_model_file(k);
      auto doc = core::ModelDocument::parse(base_text, (folder / relative).string());
      std::vector<std::string> n;
      for (std::size_t e = 0; e < perturbations_.entries.size(); ++e) {
        if (perturbations_.entries[e].scope != study::Scope::robot) continue;
        apply_draw(e, r, k, doc, relative, draws, n);
      }
      robot_documents.emplace_back(relative, std::move(doc));
      robot_notes.push_back(std::move(n));
    }
  }
  const std::string heading = "<!-- Pseudo-reality " + std::to_string(r) + " of " +
                              o_.perturb.string() + " (FNV-1a " + perturbations_.hash + "), seed " +
                              std::to_string(o_.seed) + ", written by `habanero realities`:";
  for (std::size_t k = 0; k < robot_documents.size(); ++k) {
    write_file(folder / robot_documents[k].first,
               with_comment(robot_documents[k].second.text(), heading, robot_notes[k]));
  }
  // Every file, the changed ones with a comment saying what changed.
  for (std::size_t k = 0; k < files_.size(); ++k) {
    if (skip_[k]) continue;
    const auto it = changed.find(k);
    if (it == changed.end()) {
      write_file(folder / files_[k].relative, files_[k].bytes);
      continue;
    }
    write_file(folder / files_[k].relative, with_comment(it->second.text(), heading, notes[k]));
  }
  std::vector<std::pair<fs::path, const std::vector<std::string>*>> written;
  for (const auto& [k, doc] : changed) {
    (void)doc;
    written.emplace_back(files_[k].relative, &notes[k]);
  }
  for (std::size_t k = 0; k < robot_documents.size(); ++k) {
    written.emplace_back(robot_documents[k].first, &robot_notes[k]);
  }
  check_reality(r, folder, written);
  const nlohmann::json hashes = model_hashes(r, folder);
  const nlohmann::json info = {{"reality", r},
                               {"folder", name},
                               {"seed", std::to_string(o_.seed)},
                               {"perturbation", fs::absolute(o_.perturb).string()},
                               {"perturbation_hash", perturbations_.hash},
                               {"draws", draws},
                               {"model_hash", hashes}};
  write_file(folder / "reality.json", info.dump(2) + "\n");
  index_["realities"].push_back({{"reality", r}, {"folder", name}, {"model_hash", hashes}});
  result_.folders.push_back(out_dir_ / name);
}

// Into place: the old folder (with --force) goes only once the new one is complete.
void RealitiesWriter::move_into_place() {
  std::error_code ec;
  if (fs::exists(fs::symlink_status(out_dir_, ec))) {
    const fs::path old = out_dir_.string() + ".old-" + std::to_string(::getpid());
    fs::rename(out_dir_, old, ec);
    if (ec) throw UsageError("--out '" + o_.out.string() + "': cannot replace it: " + ec.message());
    fs::rename(staging_, out_dir_, ec);
    if (ec) {
      std::error_code back;
      fs::rename(old, out_dir_, back);
      throw UsageError("--out '" + o_.out.string() + "': cannot write it: " + ec.message());
    }
    fs::remove_all(old, ec);
  } else {
    fs::rename(staging_, out_dir_, ec);
    if (ec) throw UsageError("--out '" + o_.out.string() + "': cannot write it: " + ec.message());
  }
}

RealitiesResult RealitiesWriter::write() {
  make_staging();
  struct Cleanup {
    fs::path dir;
    bool keep = false;
    ~Cleanup() {
      std::error_code e;
      if (!keep) fs::remove_all(dir, e);
    }
  } cleanup{staging_};
  draws_csv_ << "# habanero realities: perturbation " << perturbations_.file << " "
             << perturbations_.hash << ", seed " << o_.seed << ", count " << o_.count << ", models "
             << fs::absolute(o_.models_dir).string() << "\n"
             << "reality,entry,line,path,scope,robot,draw,file,nominal,value\n";
  index_ = {{"perturbation", fs::absolute(o_.perturb).string()},
            {"perturbation_hash", perturbations_.hash},
            {"seed", std::to_string(o_.seed)},
            {"count", o_.count},
            {"models", fs::absolute(o_.models_dir).string()},
            {"realities", nlohmann::json::array()}};
  for (int r = 1; r <= o_.count; ++r) {
    if (o_.stop && o_.stop->load()) throw core::Interrupted();
    write_reality(r);
  }
  write_file(staging_ / "draws.csv", draws_csv_.str());
  write_file(staging_ / "realities.json", index_.dump(2) + "\n");
  move_into_place();
  cleanup.keep = true;
  return result_;
}

}  // namespace

RealitiesResult write_realities(const RealitiesOptions& o) { return RealitiesWriter(o).write(); }

}  // namespace habanero::app
