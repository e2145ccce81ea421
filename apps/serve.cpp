#include "apps/serve.h"

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <regex>
#include <sstream>
#include <thread>

#include "apps/recording.h"
#include "apps/replay.h"
#include "apps/simulate.h"
#include "apps/web_assets.h"
#include "automode/fsm_string.h"
#include "core/error.h"
#include "core/format.h"

// Last: it brings <resolv.h>, whose macro _res breaks Eigen's headers included above.
#include <httplib.h>

namespace habanero::app {

namespace fs = std::filesystem;
using nlohmann::json;

// ---------------------------------------------------------------------------------------------
// The FSM grammar for the editor.

namespace {

json choice(std::initializer_list<std::pair<int, const char*>> options) {
  json a = json::array();
  for (const auto& [v, name] : options) a.push_back({{"value", v}, {"label", name}});
  return a;
}

json colour_param(const char* key) {
  return {{"key", key},
          {"label", "colour"},
          {"type", "choice"},
          {"options", choice({{2, "green"}, {3, "blue"}})},
          {"default", 2}};
}
json fov_param(const char* key) {
  return {{"key", key},
          {"label", "field of view"},
          {"type", "choice"},
          {"options", choice({{0, "front (±0.26 rad)"}, {1, "all around"}})},
          {"default", 0}};
}

}  // namespace

json fsm_catalogue() {
  using automode::BehaviourId;
  using automode::ConditionId;
  json behaviours = json::array();
  for (int id = 0; id <= 6; ++id) {
    const auto b = static_cast<BehaviourId>(id);
    json params = json::array();
    if (automode::behaviour_uses_rwm(b)) {
      params.push_back({{"key", "rwm"},
                        {"label", "longest turn (control steps)"},
                        {"type", "int"},
                        {"min", 1},
                        {"max", 100},
                        {"default", 50}});
    }
    if (automode::behaviour_uses_colour(b)) params.push_back(colour_param("clr"));
    if (automode::behaviour_uses_fov(b)) {
      params.push_back(fov_param("fov"));
      params.push_back({{"key", "vel"},
                        {"label", "attraction weight"},
                        {"type", "real"},
                        {"min", 0.0},
                        {"min_open", true},
                        {"max", 1.0},
                        {"default", 1.0}});
    }
    params.push_back(
        {{"key", "phe"},
         {"label", "UV trail"},
         {"type", "choice"},
         {"options", choice({{0, "none"}, {1, "thin (3 LEDs)"}, {2, "thick (9 LEDs)"}})},
         {"default", 0}});
    behaviours.push_back(
        {{"id", id}, {"name", std::string(automode::behaviour_name(b))}, {"params", params}});
  }
  json conditions = json::array();
  for (int id = 0; id <= 6; ++id) {
    const auto c = static_cast<ConditionId>(id);
    json params = json::array();
    params.push_back({{"key", "p"},
                      {"label", "probability"},
                      {"type", "real"},
                      {"min", 0.0},
                      {"max", 1.0},
                      {"default", 0.5}});
    if (automode::condition_uses_colour(c)) params.push_back(colour_param("l"));
    if (automode::condition_uses_fov(c)) params.push_back(fov_param("f"));
    conditions.push_back(
        {{"id", id}, {"name", std::string(automode::condition_name(c))}, {"params", params}});
  }
  return {{"behaviours", behaviours},
          {"conditions", conditions},
          {"max_states", automode::kMaxStates},
          {"max_transitions", automode::kMaxTransitionsPerState}};
}

namespace {

json spec_json(const automode::FsmSpec& spec) {
  json states = json::array();
  for (const auto& s : spec.states) {
    const auto& b = s.behaviour;
    json st = {{"behaviour", static_cast<int>(b.id)},
               {"rwm", b.random_walk},
               {"clr", static_cast<int>(b.colour)},
               {"fov", static_cast<int>(b.fov)},
               {"vel", b.velocity},
               {"phe", static_cast<int>(b.trail)},
               {"transitions", json::array()}};
    for (const auto& t : s.transitions) {
      const auto& c = t.condition;
      st["transitions"].push_back({{"to", t.destination},
                                   {"condition", static_cast<int>(c.id)},
                                   {"p", c.probability},
                                   {"l", static_cast<int>(c.colour)},
                                   {"f", static_cast<int>(c.fov)}});
    }
    states.push_back(st);
  }
  return {{"states", states}};
}

}  // namespace

json check_fsm(const std::string& text) {
  try {
    std::vector<std::string> warnings;
    const auto spec = automode::parse_fsm(text, {}, &warnings);
    return {{"ok", true},
            {"canonical", automode::to_fsm_string(spec)},
            {"fsm", spec_json(spec)},
            {"warnings", warnings}};
  } catch (const automode::FsmError& e) {
    json j = {{"ok", false}, {"error", e.what()}};
    // "FSM string, token 11 ('--n0x0' at character 46): ..." names the key at fault.
    static const std::regex where(R"(token \d+ \('([^']*)' at character (\d+)\))");
    std::cmatch m;
    const std::string message = e.what();
    if (std::regex_search(message.c_str(), m, where)) {
      j["key"] = m[1].str();
      j["character"] = std::stoi(m[2].str());
    }
    return j;
  }
}

// ---------------------------------------------------------------------------------------------
// The server.

namespace {

constexpr std::size_t kMaxBody = 64 * 1024;           // any request
constexpr std::size_t kMaxFsmLength = 4096;           // characters of an FSM string
constexpr std::uintmax_t kMaxRecording = 256u << 20;  // bytes of a recording the viewer opens
constexpr std::size_t kMaxListed = 500;               // recordings or designs listed

// An answer to the browser that says what is wrong: HTTP status and a message.
struct Refusal : std::runtime_error {
  Refusal(int http_status, const std::string& message, std::string at_field)
      : std::runtime_error(message), status(http_status), field(std::move(at_field)) {}
  int status;
  std::string field;  // the request's field at fault, when there is one
};

bool loopback(const std::string& host) {
  return host == "localhost" || host == "::1" || host.rfind("127.", 0) == 0;
}

// A folder the browser may read from: recordings, designs or the runs.
struct Root {
  std::string kind, label;
  fs::path path;  // canonical
};

enum class RunState { kQueued, kRunning, kDone, kFailed, kCancelled };
const char* to_string(RunState s) {
  switch (s) {
    case RunState::kQueued:
      return "queued";
    case RunState::kRunning:
      return "running";
    case RunState::kDone:
      return "done";
    case RunState::kFailed:
      return "failed";
    case RunState::kCancelled:
      return "cancelled";
  }
  return "?";
}

struct Run {
  int id = 0;
  std::string name;  // the recording's file name in the runs folder
  SimulateOptions options;
  json request;
  RunState state = RunState::kQueued;
  std::atomic<double> progress{0.0};  // simulated fraction
  json result;
  std::string error;
  std::atomic<bool> cancel{false};
};

class Server {
 public:
  explicit Server(const ServeOptions& o);
  ~Server();
  void serve();

 private:
  void routes();
  void worker();
  json run_json(const Run& r) const;
  json catalogue() const;
  json listing();
  json design_entry(const Root& root, const fs::path& folder) const;
  std::shared_ptr<Run> submit(const json& request);
  fs::path resolve(const httplib::Request& req, const char* extension) const;
  std::optional<json> recording_summary(const fs::path& file);

  ServeOptions o_;
  std::vector<Root> roots_;
  std::vector<std::string> missions_;
  httplib::Server http_;
  std::atomic<bool> stopping_{false};
  mutable std::mutex mutex_;
  std::condition_variable ready_;
  std::deque<std::shared_ptr<Run>> waiting_;
  std::map<int, std::shared_ptr<Run>> runs_;
  int next_id_ = 1;
  int active_ = 0;  // waiting or running
  std::vector<std::thread> workers_;
  std::mutex summaries_mutex_;
  std::map<std::string, std::pair<fs::file_time_type, json>> summaries_;
};

fs::path canonical_folder(const fs::path& p, const char* flag) {
  std::error_code ec;
  if (!fs::is_directory(p, ec)) {
    throw core::UsageError(std::string(flag) + " '" + p.string() + "': not a folder");
  }
  return fs::canonical(p);
}

Server::Server(const ServeOptions& o) : o_(o) {
  if (!loopback(o_.host) && !o_.allow_remote) {
    throw core::UsageError("--host " + o_.host +
                           ": not a loopback interface; the server runs simulations for whoever "
                           "reaches it, so other interfaces need --allow-remote");
  }
  if (o_.port < 0 || o_.port > 65535) {
    throw core::UsageError("--port " + std::to_string(o_.port) + ": out of range 0..65535");
  }
  if (o_.queue < 1) throw core::UsageError("--queue: at least 1");
  if (o_.workers < 1) throw core::UsageError("--workers: at least 1");
  std::error_code ec;
  fs::create_directories(o_.runs, ec);
  roots_.push_back({"runs", "runs of this browser", canonical_folder(o_.runs, "--runs")});
  for (const auto& p : o_.recordings) {
    roots_.push_back({"recordings", p.string(), canonical_folder(p, "--recordings")});
  }
  for (const auto& p : o_.designs) {
    roots_.push_back({"designs", p.string(), canonical_folder(p, "--designs")});
  }
  for (const auto& e : fs::directory_iterator(o_.models_dir / "missions", ec)) {
    if (e.path().extension() == ".xml") missions_.push_back(e.path().stem().string());
  }
  std::sort(missions_.begin(), missions_.end());
  if (missions_.empty()) {
    throw core::UsageError("--models '" + o_.models_dir.string() + "': no missions/*.xml");
  }
  // Runs of earlier sessions stay: new ones are numbered after them.
  for (const auto& e : fs::directory_iterator(roots_[0].path, ec)) {
    const std::string n = e.path().filename().string();
    int k = 0;
    if (std::sscanf(n.c_str(), "run-%d.zip", &k) == 1) next_id_ = std::max(next_id_, k + 1);
  }
  routes();
  for (int i = 0; i < o_.workers; ++i) workers_.emplace_back([this] { worker(); });
}

Server::~Server() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
    for (auto& [id, r] : runs_) r->cancel = true;
  }
  ready_.notify_all();
  for (auto& t : workers_) t.join();
}

void Server::worker() {
  for (;;) {
    std::shared_ptr<Run> run;
    {
      std::unique_lock lock(mutex_);
      ready_.wait(lock, [&] { return stopping_ || !waiting_.empty(); });
      if (stopping_) return;
      run = waiting_.front();
      waiting_.pop_front();
      run->state = RunState::kRunning;
    }
    json result;
    std::string error;
    RunState end = RunState::kDone;
    try {
      SimulateOptions so = run->options;
      so.stop = &run->cancel;
      const double duration = *so.run.duration;
      result = run_simulate(so, [&](const TraceRow& row) {
        if (row.robot == 0) run->progress = std::min(1.0, row.t / duration);
      });
    } catch (const core::Interrupted&) {
      end = RunState::kCancelled;
      error = "cancelled";
    } catch (const std::exception& e) {
      end = RunState::kFailed;
      error = e.what();
    }
    std::lock_guard lock(mutex_);
    run->state = end;
    run->result = std::move(result);
    run->error = std::move(error);
    if (end == RunState::kDone) run->progress = 1.0;
    --active_;
  }
}

json Server::run_json(const Run& r) const {
  json j = {{"id", r.id},
            {"name", r.name},
            {"state", to_string(r.state)},
            {"progress", r.progress.load()},
            {"request", r.request}};
  if (r.state == RunState::kDone) {
    j["score"] = r.result["score"];
    j["objective"] = r.result["objective"];
    j["wall_seconds"] = r.result["wall_seconds"];
    j["recording"] = {{"root", 0}, {"path", r.name}};
  }
  if (!r.error.empty()) j["error"] = r.error;
  return j;
}

json Server::catalogue() const {
  json roots = json::array();
  for (std::size_t k = 0; k < roots_.size(); ++k) {
    roots.push_back({{"root", k}, {"kind", roots_[k].kind}, {"label", roots_[k].label}});
  }
  return {{"fsm", fsm_catalogue()},
          {"missions", missions_},
          {"profiles", {"physics", "abstract"}},
          {"limits",
           {{"robots", o_.max_robots},
            {"duration", o_.max_duration},
            {"fsm_length", kMaxFsmLength},
            {"queue", o_.queue}}},
          {"roots", roots}};
}

// A field of the run request: present, of the type, in range; else a Refusal naming it.
template <class T>
T field(const json& request, const char* name, T fallback, T lo, T hi) {
  if (!request.contains(name) || request[name].is_null()) return fallback;
  const json& v = request[name];
  T value{};
  if constexpr (std::is_floating_point_v<T>) {
    if (!v.is_number()) throw Refusal{400, std::string(name) + ": not a number", name};
    value = v.get<T>();
  } else {
    if (v.is_string()) {
      // Seeds may come as strings of digits (64-bit values do not survive JavaScript numbers).
      const auto s = v.get<std::string>();
      if (s.empty() || s.size() > 20 ||
          !std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; })) {
        throw Refusal{400, std::string(name) + ": '" + s.substr(0, 40) + "' is not a whole number",
                      name};
      }
      try {
        const unsigned long long u = std::stoull(s);
        if (u > static_cast<unsigned long long>(hi)) throw std::out_of_range(s);
        value = static_cast<T>(u);
      } catch (const std::exception&) {
        throw Refusal{400, std::string(name) + ": " + s + " out of range", name};
      }
      if (value < lo) throw Refusal{400, std::string(name) + ": " + s + " out of range", name};
      return value;
    }
    if (!v.is_number_integer()) {
      throw Refusal{400, std::string(name) + ": not a whole number", name};
    }
    // Compared before narrowing: -1 is not a huge seed, 2^40 robots not a few.
    const bool in_range =
        v.is_number_unsigned()
            ? v.get<std::uint64_t>() <= static_cast<std::uint64_t>(hi)
            : v.get<std::int64_t>() >= static_cast<std::int64_t>(lo) &&
                  (v.get<std::int64_t>() < 0 || static_cast<std::uint64_t>(v.get<std::int64_t>()) <=
                                                    static_cast<std::uint64_t>(hi));
    if (!in_range) {
      std::ostringstream m;
      m << name << ": " << v.dump() << " out of range " << lo << ".." << hi;
      throw Refusal{400, m.str(), name};
    }
    value = v.get<T>();
  }
  if (!(value >= lo && value <= hi)) {
    std::ostringstream m;
    m << name << ": " << v.dump() << " out of range " << lo << ".." << hi;
    throw Refusal{400, m.str(), name};
  }
  return value;
}

std::shared_ptr<Run> Server::submit(const json& request) {
  if (!request.is_object()) throw Refusal{400, "the request is not a JSON object", ""};
  const auto text = [&](const char* name, const std::string& fallback) {
    if (!request.contains(name)) return fallback;
    if (!request[name].is_string()) throw Refusal{400, std::string(name) + ": not a string", name};
    return request[name].get<std::string>();
  };
  const std::string fsm = text("fsm", "");
  if (fsm.size() > kMaxFsmLength) {
    throw Refusal{413,
                  "fsm: " + std::to_string(fsm.size()) + " characters, at most " +
                      std::to_string(kMaxFsmLength),
                  "fsm"};
  }
  SimulateOptions so;
  try {
    so.controller.fsm = automode::parse_fsm(fsm);
  } catch (const automode::FsmError& e) {
    throw Refusal{400, e.what(), "fsm"};
  }
  so.controller.kind = ControllerChoice::Kind::kFsm;
  const std::string mission = text("mission", missions_.front());
  if (std::find(missions_.begin(), missions_.end(), mission) == missions_.end()) {
    throw Refusal{400, "mission: '" + mission + "' is not one of the shipped missions", "mission"};
  }
  const std::string profile = text("profile", "physics");
  if (profile != "physics" && profile != "abstract") {
    throw Refusal{400, "profile: '" + profile + "' is not physics or abstract", "profile"};
  }
  so.sources.models_dir = o_.models_dir;
  so.sources.mission = mission;
  so.sources.profile = profile;
  so.run.seed = field<std::uint64_t>(request, "seed", 1, 0, UINT64_MAX);
  if (request.contains("robots") && !request["robots"].is_null()) {
    so.run.robots = field<int>(request, "robots", 0, 1, o_.max_robots);
  }
  so.run.duration = field<double>(request, "duration", 180.0, 0.1, o_.max_duration);
  if (request.contains("noise") && !request["noise"].is_boolean()) {
    throw Refusal{400, "noise: not true or false", "noise"};
  }
  so.run.noise = request.value("noise", true);
  so.progress = false;
  so.warnings_to_stderr = false;
  auto run = std::make_shared<Run>();
  run->request = {{"fsm", automode::to_fsm_string(so.controller.fsm)},
                  {"mission", mission},
                  {"profile", profile},
                  {"seed", std::to_string(so.run.seed)},
                  {"robots", so.run.robots ? json(*so.run.robots) : json(nullptr)},
                  {"duration", *so.run.duration},
                  {"noise", so.run.noise}};
  if (request.contains("label") && request["label"].is_string()) {
    run->request["label"] = request["label"].get<std::string>().substr(0, 200);
  }
  std::lock_guard lock(mutex_);
  if (active_ >= o_.queue) {
    throw Refusal{429,
                  "the run queue is full (" + std::to_string(o_.queue) +
                      " runs waiting or running): try again when one has finished",
                  ""};
  }
  run->id = next_id_++;
  char name[32];
  std::snprintf(name, sizeof name, "run-%04d.zip", run->id);
  run->name = name;
  so.record = (roots_[0].path / name).string();
  run->options = std::move(so);
  runs_[run->id] = run;
  waiting_.push_back(run);
  ++active_;
  ready_.notify_one();
  return run;
}

// The file a request names by `root` (an index into the roots) and `path` (relative, inside
// that root after resolving links), with the extension asked for; else a Refusal.
fs::path Server::resolve(const httplib::Request& req, const char* extension) const {
  if (!req.has_param("root") || !req.has_param("path")) {
    throw Refusal{400, "root and path are required", "path"};
  }
  const std::string root_text = req.get_param_value("root");
  const auto k = core::parse_number(root_text);
  if (!k || *k < 0 || *k >= static_cast<double>(roots_.size()) || *k != std::floor(*k)) {
    throw Refusal{404, "root '" + root_text + "': no such folder", "root"};
  }
  const Root& root = roots_[static_cast<std::size_t>(*k)];
  const std::string rel = req.get_param_value("path");
  const fs::path p(rel);
  if (rel.empty() || rel.size() > 1024 || p.is_absolute() || rel.find('\0') != std::string::npos ||
      std::any_of(p.begin(), p.end(), [](const fs::path& c) { return c == ".."; })) {
    throw Refusal{400, "path '" + rel + "': must be a relative path inside the folder", "path"};
  }
  std::error_code ec;
  const fs::path full = fs::weakly_canonical(root.path / p, ec);
  const std::string prefix = root.path.string() + "/";
  if (ec || full.string().rfind(prefix, 0) != 0) {
    throw Refusal{403, "path '" + rel + "': outside the folders the server was started with",
                  "path"};
  }
  if (!fs::is_regular_file(full, ec) || full.extension() != extension) {
    throw Refusal{404, "path '" + rel + "': no such " + std::string(extension) + " file", "path"};
  }
  return full;
}

std::optional<json> Server::recording_summary(const fs::path& file) {
  std::error_code ec;
  const auto stamp = fs::last_write_time(file, ec);
  if (ec) return std::nullopt;
  {
    std::lock_guard lock(summaries_mutex_);
    const auto it = summaries_.find(file.string());
    if (it != summaries_.end() && it->second.first == stamp) return it->second.second;
  }
  json j;
  try {
    const Recording r = read_recording(file.string());
    for (const char* key :
         {"mission", "profile", "seed", "robots", "duration", "score", "objective"}) {
      if (r.header.contains(key)) j[key] = r.header[key];
    }
    if (r.header.contains("controller")) j["controller"] = r.header["controller"];
  } catch (const std::exception& e) {
    j["error"] = e.what();
  }
  std::lock_guard lock(summaries_mutex_);
  summaries_[file.string()] = {stamp, j};
  return j;
}

std::string read_text(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// A design folder: its mission, profile and duration, the best FSM and the last race's elites.
json Server::design_entry(const Root& root, const fs::path& folder) const {
  json j = {{"path", fs::relative(folder, root.path).string()}};
  try {
    const json d = json::parse(read_text(folder / "design.json"));
    for (const char* key : {"mission", "profile", "duration", "method", "budget", "seed"}) {
      if (d.contains(key)) j[key] = d[key];
    }
  } catch (const std::exception& e) {
    j["error"] = std::string("design.json: ") + e.what();
    return j;
  }
  // A mission given as a file is run here only when it is a shipped one.
  const std::string mission = j.value("mission", "");
  const std::string stem = fs::path(mission).stem().string();
  j["runnable_mission"] = std::find(missions_.begin(), missions_.end(), stem) != missions_.end()
                              ? json(stem)
                              : json(nullptr);
  json candidates = json::array();
  std::istringstream best(read_text(folder / "best.txt"));
  for (std::string line; std::getline(best, line);) {
    if (line.empty() || line[0] == '#') continue;
    candidates.push_back({{"role", "best"}, {"fsm", line}});
  }
  std::istringstream elites(read_text(folder / "elites.csv"));
  std::string line;
  std::getline(elites, line);  // header: rank,id,fsm
  while (std::getline(elites, line)) {
    const auto a = line.find(','), b = line.find(',', a + 1);
    if (a == std::string::npos || b == std::string::npos) continue;
    std::string fsm = line.substr(b + 1);
    if (fsm.size() >= 2 && fsm.front() == '"') fsm = fsm.substr(1, fsm.size() - 2);
    candidates.push_back({{"role", "elite " + line.substr(0, a)},
                          {"id", line.substr(a + 1, b - a - 1)},
                          {"fsm", fsm}});
  }
  // The best is the first elite: listed once.
  if (candidates.size() > 1 && candidates[0]["role"] == "best") {
    for (std::size_t k = 1; k < candidates.size(); ++k) {
      if (candidates[k]["fsm"] == candidates[0]["fsm"]) {
        candidates[k]["role"] = candidates[k]["role"].get<std::string>() + " (best)";
        candidates.erase(candidates.begin());
        break;
      }
    }
  }
  for (auto& c : candidates) c["valid"] = check_fsm(c["fsm"].get<std::string>())["ok"];
  j["candidates"] = candidates;
  return j;
}

json Server::listing() {
  json recordings = json::array(), designs = json::array();
  for (std::size_t k = 0; k < roots_.size(); ++k) {
    const Root& root = roots_[k];
    std::error_code ec;
    std::vector<fs::path> found;
    if (root.kind == "designs") {
      if (fs::exists(root.path / "design.json")) found.push_back(root.path);
      for (auto it = fs::recursive_directory_iterator(root.path, ec);
           !ec && it != fs::recursive_directory_iterator() && found.size() < kMaxListed;
           it.increment(ec)) {
        if (it.depth() > 2) it.disable_recursion_pending();
        if (it->is_directory() && fs::exists(it->path() / "design.json")) {
          found.push_back(it->path());
        }
      }
      std::sort(found.begin(), found.end());
      for (const auto& f : found) {
        json d = design_entry(root, f);
        d["root"] = k;
        designs.push_back(d);
      }
      continue;
    }
    for (auto it = fs::recursive_directory_iterator(root.path, ec);
         !ec && it != fs::recursive_directory_iterator() && found.size() < kMaxListed;
         it.increment(ec)) {
      if (it.depth() > 3) it.disable_recursion_pending();
      if (it->is_regular_file() && it->path().extension() == ".zip") found.push_back(it->path());
    }
    std::sort(found.begin(), found.end());
    for (const auto& f : found) {
      auto s = recording_summary(f);
      if (!s) continue;
      json e = *s;
      e["root"] = k;
      e["path"] = fs::relative(f, root.path).string();
      recordings.push_back(e);
    }
  }
  return {{"recordings", recordings}, {"designs", designs}};
}

void send_json(httplib::Response& res, const json& j, int status = 200) {
  res.status = status;
  res.set_content(j.dump(), "application/json");
}

void Server::routes() {
  http_.set_payload_max_length(kMaxBody);
  http_.set_read_timeout(10);
  http_.set_write_timeout(30);
  // Only requests addressed to this server by a loopback name (no DNS rebinding), with JSON
  // bodies (no cross-site form posts).
  http_.set_pre_routing_handler([this](const httplib::Request& req, httplib::Response& res) {
    if (!o_.allow_remote) {
      std::string host = req.get_header_value("Host");
      if (!host.empty() && host.front() == '[') {
        host = host.substr(1, host.find(']') - 1);
      } else {
        host = host.substr(0, host.find(':'));
      }
      if (!loopback(host)) {
        send_json(res, {{"error", "Host '" + host + "': this server answers loopback names only"}},
                  403);
        return httplib::Server::HandlerResponse::Handled;
      }
    }
    if (req.method == "POST" &&
        req.get_header_value("Content-Type").rfind("application/json", 0) != 0) {
      send_json(res, {{"error", "POST bodies must be application/json"}}, 415);
      return httplib::Server::HandlerResponse::Handled;
    }
    res.set_header("Content-Security-Policy",
                   "default-src 'self'; img-src 'self' data:; style-src 'self'; "
                   "script-src 'self'; connect-src 'self'");
    res.set_header("X-Content-Type-Options", "nosniff");
    res.set_header("Cache-Control", "no-store");
    return httplib::Server::HandlerResponse::Unhandled;
  });
  http_.set_exception_handler(
      [](const httplib::Request&, httplib::Response& res, std::exception_ptr ep) {
        try {
          std::rethrow_exception(ep);
        } catch (const Refusal& r) {
          json j = {{"error", r.what()}};
          if (!r.field.empty()) j["field"] = r.field;
          send_json(res, j, r.status);
        } catch (const core::UsageError& e) {
          send_json(res, {{"error", e.what()}}, 400);
        } catch (const std::exception& e) {
          send_json(res, {{"error", std::string("internal error: ") + e.what()}}, 500);
        }
      });
  http_.set_error_handler([](const httplib::Request&, httplib::Response& res) {
    if (res.body.empty()) {
      const char* what = res.status == 413   ? "request too large"
                         : res.status == 404 ? "not found"
                                             : "bad request";
      send_json(res, {{"error", what}}, res.status);
    }
  });
  for (const auto& asset : web_assets()) {
    const std::string route = asset.path == "/index.html" ? "/" : asset.path;
    const WebAsset a = asset;
    http_.Get(route, [a](const httplib::Request&, httplib::Response& res) {
      res.set_content(a.content, a.type);
    });
  }
  http_.Get("/api/catalogue", [this](const httplib::Request&, httplib::Response& res) {
    send_json(res, catalogue());
  });
  http_.Post("/api/validate", [](const httplib::Request& req, httplib::Response& res) {
    json body;
    try {
      body = json::parse(req.body);
    } catch (const json::exception&) {
      throw Refusal{400, "the request is not JSON", ""};
    }
    if (!body.is_object() || !body.contains("fsm") || !body["fsm"].is_string()) {
      throw Refusal{400, "fsm: a string is required", "fsm"};
    }
    const std::string fsm = body["fsm"].get<std::string>();
    if (fsm.size() > kMaxFsmLength) {
      throw Refusal{413, "fsm: at most " + std::to_string(kMaxFsmLength) + " characters", "fsm"};
    }
    send_json(res, check_fsm(fsm));
  });
  http_.Get("/api/files",
            [this](const httplib::Request&, httplib::Response& res) { send_json(res, listing()); });
  http_.Post("/api/runs", [this](const httplib::Request& req, httplib::Response& res) {
    json body;
    try {
      body = json::parse(req.body);
    } catch (const json::exception&) {
      throw Refusal{400, "the request is not JSON", ""};
    }
    const auto run = submit(body);
    std::lock_guard lock(mutex_);
    send_json(res, run_json(*run), 202);
  });
  http_.Get("/api/runs", [this](const httplib::Request&, httplib::Response& res) {
    std::lock_guard lock(mutex_);
    json a = json::array();
    for (const auto& [id, r] : runs_) a.push_back(run_json(*r));
    send_json(res, a);
  });
  http_.Get(R"(/api/runs/(\d{1,9}))", [this](const httplib::Request& req, httplib::Response& res) {
    const int id = std::stoi(req.matches[1].str());
    std::lock_guard lock(mutex_);
    const auto it = runs_.find(id);
    if (it == runs_.end()) throw Refusal{404, "no run " + std::to_string(id), ""};
    send_json(res, run_json(*it->second));
  });
  http_.Post(R"(/api/runs/(\d{1,9})/cancel)",
             [this](const httplib::Request& req, httplib::Response& res) {
               const int id = std::stoi(req.matches[1].str());
               std::lock_guard lock(mutex_);
               const auto it = runs_.find(id);
               if (it == runs_.end()) throw Refusal{404, "no run " + std::to_string(id), ""};
               auto& r = *it->second;
               r.cancel = true;
               if (r.state == RunState::kQueued) {
                 waiting_.erase(std::find(waiting_.begin(), waiting_.end(), it->second));
                 r.state = RunState::kCancelled;
                 r.error = "cancelled";
                 --active_;
               }
               send_json(res, run_json(r));
             });
  http_.Get("/api/replay", [this](const httplib::Request& req, httplib::Response& res) {
    const fs::path file = resolve(req, ".zip");
    std::error_code ec;
    if (fs::file_size(file, ec) > kMaxRecording) {
      throw Refusal{413, "recording larger than 256 MB", "path"};
    }
    send_json(res, viewer_json(file.string()));
  });
}

void Server::serve() {
  int port = o_.port;
  if (port == 0) {
    port = http_.bind_to_any_port(o_.host);
  } else if (!http_.bind_to_port(o_.host, port)) {
    port = -1;
  }
  if (port < 0) {
    throw core::UsageError("cannot listen on " + o_.host + ":" + std::to_string(o_.port) +
                           " (port taken, or no such interface)");
  }
  const std::string url = "http://" +
                          (o_.host.find(':') != std::string::npos ? "[" + o_.host + "]" : o_.host) +
                          ":" + std::to_string(port) + "/";
  std::thread watcher([this] {
    while (!(o_.stop && o_.stop->load()) && !stopping_) {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    http_.stop();
  });
  if (o_.on_listening) o_.on_listening(url);
  const bool ok = http_.listen_after_bind();
  stopping_ = true;
  watcher.join();
  if (!ok && !(o_.stop && o_.stop->load())) {
    throw core::UsageError("the server on " + url + " stopped unexpectedly");
  }
}

}  // namespace

void run_serve(const ServeOptions& options) {
  Server server(options);
  server.serve();
}

}  // namespace habanero::app
