// `habanero serve` (docs/serve.md): the editor's catalogue and checks, the HTTP API's answers
// to good and bad requests, the bounded run queue, and the paths it refuses.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <future>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>

#include "apps/serve.h"
#include "apps/simulate.h"
#include "automode/fsm_string.h"
#include "core/error.h"
#include "tests/apps/run_habanero.h"

// Last: it brings <resolv.h>, whose macro _res breaks Eigen's headers.
#include <httplib.h>

namespace {

namespace fs = std::filesystem;
using habanero::app::ServeOptions;
using nlohmann::json;
using ::testing::HasSubstr;

const char* const kExample =
    "--nstates 3 --s0 0 --rwm0 20 --phe0 0 --n0 2 --n0x0 0 --c0x0 5 --p0x0 0.9 --l0x0 3 --f0x0 1 "
    "--n0x1 1 --c0x1 6 --p0x1 0.5 --f0x1 0 --s1 2 --clr1 3 --fov1 1 --vel1 1.0 --phe1 2 --n1 1 "
    "--n1x0 1 --c1x0 0 --p1x0 0.8 --s2 1 --phe2 2 --n2 1 --n2x0 0 --c2x0 4 --p2x0 0.05";

fs::path folder(const std::string& name) {
  const auto p = habanero::test::scratch_file("serve", name);
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}

void write(const fs::path& p, const std::string& text) { std::ofstream(p) << text; }

// A server on a free port in a thread of this process, stopped at destruction.
class Served {
 public:
  explicit Served(ServeOptions o) {
    o.port = 0;
    if (o.models_dir.empty()) o.models_dir = HABANERO_MODELS_DIR;
    o.stop = &stop_;
    std::promise<std::string> url;
    auto listening = url.get_future();
    o.on_listening = [&url](const std::string& u) { url.set_value(u); };
    thread_ = std::thread([this, o, &url] {
      try {
        habanero::app::run_serve(o);
      } catch (...) {
        error_ = std::current_exception();
        try {
          url.set_value("");
        } catch (const std::future_error&) {
        }
      }
    });
    url_ = listening.get();
    if (url_.empty()) {
      thread_.join();
      std::rethrow_exception(error_);
    }
    const auto port = std::stoi(url_.substr(url_.rfind(':') + 1));
    client_ = std::make_unique<httplib::Client>("127.0.0.1", port);
    client_->set_read_timeout(120);
  }
  ~Served() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
  }
  httplib::Client& http() { return *client_; }
  json get(const std::string& path, int expected = 200) {
    const auto r = client_->Get(path.c_str());
    EXPECT_TRUE(r) << path;
    if (!r) return {};
    EXPECT_EQ(r->status, expected) << path << ": " << r->body;
    return json::parse(r->body);
  }
  json post(const std::string& path, const json& body, int expected) {
    const auto r = client_->Post(path.c_str(), body.dump(), "application/json");
    EXPECT_TRUE(r) << path;
    if (!r) return {};
    EXPECT_EQ(r->status, expected) << path << ": " << r->body;
    return json::parse(r->body);
  }
  // Polls a run until it has ended.
  json finished(int id) {
    for (int k = 0; k < 1200; ++k) {
      const json r = get("/api/runs/" + std::to_string(id));
      const std::string state = r.value("state", "");
      if (state != "queued" && state != "running") return r;
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    ADD_FAILURE() << "run " << id << " did not end within 120 s";
    return {};
  }

 private:
  std::atomic<bool> stop_{false};
  std::thread thread_;
  std::exception_ptr error_;
  std::string url_;
  std::unique_ptr<httplib::Client> client_;
};

ServeOptions options(const std::string& name) {
  ServeOptions o;
  o.runs = folder(name) / "runs";
  return o;
}

TEST(Serve, CatalogueHasEveryModuleWithTheGrammarsParameters) {
  const json c = habanero::app::fsm_catalogue();
  ASSERT_EQ(c["behaviours"].size(), 7u);
  ASSERT_EQ(c["conditions"].size(), 7u);
  const auto keys = [](const json& module) {
    std::vector<std::string> k;
    for (const auto& p : module["params"]) k.push_back(p["key"]);
    return k;
  };
  EXPECT_EQ(c["behaviours"][0]["name"], "Exploration");
  EXPECT_THAT(keys(c["behaviours"][0]), ::testing::ElementsAre("rwm", "phe"));
  EXPECT_EQ(c["behaviours"][0]["params"][0]["min"], 1);
  EXPECT_EQ(c["behaviours"][0]["params"][0]["max"], 100);
  EXPECT_THAT(keys(c["behaviours"][1]), ::testing::ElementsAre("phe"));
  EXPECT_THAT(keys(c["behaviours"][2]), ::testing::ElementsAre("clr", "fov", "vel", "phe"));
  EXPECT_THAT(keys(c["behaviours"][5]), ::testing::ElementsAre("fov", "vel", "phe"));
  EXPECT_THAT(keys(c["conditions"][0]), ::testing::ElementsAre("p"));
  EXPECT_THAT(keys(c["conditions"][5]), ::testing::ElementsAre("p", "l", "f"));
  EXPECT_THAT(keys(c["conditions"][6]), ::testing::ElementsAre("p", "f"));
  EXPECT_EQ(c["max_states"], 4);
  EXPECT_EQ(c["max_transitions"], 4);
}

TEST(Serve, CheckGivesTheParsersMessageAndTheKeyAtFault) {
  const json bad = habanero::app::check_fsm("--nstates 1 --s0 0 --rwm0 500 --phe0 0");
  EXPECT_FALSE(bad["ok"]);
  EXPECT_EQ(bad["key"], "--rwm0");
  EXPECT_EQ(bad["character"], 20);
  // The message is the parser's, word for word.
  try {
    habanero::automode::parse_fsm("--nstates 1 --s0 0 --rwm0 500 --phe0 0");
    ADD_FAILURE() << "the parser accepted rwm 500";
  } catch (const habanero::automode::FsmError& e) {
    EXPECT_EQ(bad["error"], e.what());
  }
  const json good = habanero::app::check_fsm(kExample);
  ASSERT_TRUE(good["ok"]) << good.dump();
  EXPECT_EQ(good["canonical"], kExample);
  const auto& states = good["fsm"]["states"];
  ASSERT_EQ(states.size(), 3u);
  // Destinations are absolute: state 0's "--n0x1 1" is state 2, state 1's "--n1x0 1" state 2.
  EXPECT_EQ(states[0]["transitions"][0]["to"], 1);
  EXPECT_EQ(states[0]["transitions"][1]["to"], 2);
  EXPECT_EQ(states[1]["transitions"][0]["to"], 2);
  EXPECT_EQ(states[2]["transitions"][0]["to"], 0);
  EXPECT_EQ(states[1]["clr"], 3);
  EXPECT_EQ(states[2]["transitions"][0]["p"], 0.05);
}

TEST(Serve, OtherInterfacesNeedAllowRemote) {
  auto o = options("remote");
  o.host = "0.0.0.0";
  try {
    Served s(o);
    ADD_FAILURE() << "listened on 0.0.0.0 without --allow-remote";
  } catch (const habanero::core::UsageError& e) {
    EXPECT_THAT(e.what(), HasSubstr("--allow-remote"));
  }
}

TEST(Serve, PageAndCatalogueAreServedWithNoExternalSources) {
  Served s(options("page"));
  const auto page = s.http().Get("/");
  ASSERT_TRUE(page);
  EXPECT_EQ(page->status, 200);
  EXPECT_THAT(page->body, HasSubstr("<script src=\"/app.js\""));
  EXPECT_THAT(page->get_header_value("Content-Security-Policy"), HasSubstr("default-src 'self'"));
  for (const char* asset : {"/app.js", "/style.css"}) {
    const auto r = s.http().Get(asset);
    ASSERT_TRUE(r);
    EXPECT_EQ(r->status, 200) << asset;
    // The SVG namespace is a name, not a fetch; any other URL would be.
    std::string body = r->body;
    for (std::size_t at; (at = body.find("http://www.w3.org/2000/svg")) != std::string::npos;) {
      body.erase(at, 26);
    }
    EXPECT_EQ(body.find("http://"), std::string::npos) << asset << " names another server";
    EXPECT_EQ(body.find("https://"), std::string::npos) << asset << " names another server";
    EXPECT_EQ(body.find("//cdn"), std::string::npos) << asset << " names another server";
  }
  const json c = s.get("/api/catalogue");
  EXPECT_THAT(
      c["missions"].get<std::vector<std::string>>(),
      ::testing::IsSupersetOf({"aggregation", "decision-making", "rendezvous-point", "stop"}));
  EXPECT_EQ(c["roots"][0]["kind"], "runs");
}

TEST(Serve, ForeignHostsWrongTypesAndLargeBodiesAreRefused) {
  Served s(options("refusals"));
  const auto foreign = s.http().Get("/api/catalogue", {{"Host", "evil.example:80"}});
  ASSERT_TRUE(foreign);
  EXPECT_EQ(foreign->status, 403) << "a DNS-rebound page must not reach the API";
  const auto form = s.http().Post("/api/runs", "fsm=x", "application/x-www-form-urlencoded");
  ASSERT_TRUE(form);
  EXPECT_EQ(form->status, 415) << "a cross-site form post must not start a run";
  const auto big = s.http().Post("/api/validate", std::string(100000, ' '), "application/json");
  ASSERT_TRUE(big);
  EXPECT_EQ(big->status, 413);
  const auto junk = s.http().Post("/api/validate", "{not json", "application/json");
  ASSERT_TRUE(junk);
  EXPECT_EQ(junk->status, 400);
  const json long_fsm = s.post("/api/validate", {{"fsm", std::string(5000, 'x')}}, 413);
  EXPECT_EQ(long_fsm["field"], "fsm");
}

TEST(Serve, BadRunParametersAreRefusedNamingTheField) {
  Served s(options("parameters"));
  const std::string fsm = "--nstates 1 --s0 0 --rwm0 5 --phe0 0";
  const std::vector<std::pair<json, std::string>> cases = {
      {{{"fsm", fsm}, {"robots", 0}}, "robots"},
      {{{"fsm", fsm}, {"robots", 1000000}}, "robots"},
      {{{"fsm", fsm}, {"robots", 2.5}}, "robots"},
      {{{"fsm", fsm}, {"seed", -1}}, "seed"},
      {{{"fsm", fsm}, {"seed", "12abc"}}, "seed"},
      {{{"fsm", fsm}, {"seed", "18446744073709551616"}}, "seed"},
      {{{"fsm", fsm}, {"duration", 0}}, "duration"},
      {{{"fsm", fsm}, {"duration", 1e9}}, "duration"},
      {{{"fsm", fsm}, {"mission", "../../../etc/passwd"}}, "mission"},
      {{{"fsm", fsm}, {"profile", "/tmp/profile.xml"}}, "profile"},
      {{{"fsm", fsm}, {"noise", "yes"}}, "noise"},
      {{{"fsm", "--nstates 1 --s0 9"}}, "fsm"},
  };
  for (const auto& [request, field] : cases) {
    const json r = s.post("/api/runs", request, 400);
    EXPECT_EQ(r.value("field", ""), field) << request.dump() << " -> " << r.dump();
  }
  EXPECT_TRUE(s.get("/api/runs").empty()) << "a refused request made a run";
}

TEST(Serve, RunGivesTheCommandLinesScoreAndAReplay) {
  auto o = options("run");
  Served s(o);
  const json req = {{"fsm", "--nstates 1 --s0 0 --rwm0 5 --phe0 2"},
                    {"mission", "aggregation"},
                    {"profile", "abstract"},
                    {"seed", "5"},
                    {"duration", 12}};
  const json queued = s.post("/api/runs", req, 202);
  const json done = s.finished(queued["id"]);
  ASSERT_EQ(done["state"], "done") << done.dump();
  EXPECT_EQ(done["progress"], 1.0);
  // The same run on the command line's path.
  habanero::app::SimulateOptions so;
  so.sources.mission = "aggregation";
  so.sources.profile = "abstract";
  so.run.seed = 5;
  so.run.duration = 12.0;
  so.controller.kind = habanero::app::ControllerChoice::Kind::kFsm;
  so.controller.fsm = habanero::automode::parse_fsm("--nstates 1 --s0 0 --rwm0 5 --phe0 2");
  so.warnings_to_stderr = false;
  const json cli = habanero::app::run_simulate(so);
  EXPECT_EQ(done["score"].get<double>(), cli["score"].get<double>());
  ASSERT_TRUE(fs::exists(o.runs / done["name"].get<std::string>()));
  const json replay = s.get("/api/replay?root=0&path=" + done["name"].get<std::string>());
  EXPECT_EQ(replay["header"]["score"].get<double>(), cli["score"].get<double>());
  EXPECT_FALSE(replay["header"].contains("sources")) << "the viewer gets no file paths";
  ASSERT_EQ(replay["t"].size(), 121u);
  ASSERT_EQ(replay["robots"].size(), 8u);
  EXPECT_EQ(replay["robots"][3]["x"].size(), 121u);
  EXPECT_EQ(replay["robots"][3]["uv"][5], 9) << "thick trail: 9 UV LEDs";
  EXPECT_EQ(replay["score"]["value"].back().get<double>(), cli["score"].get<double>());
  // A floor picture at t = 0 and every second after.
  ASSERT_TRUE(replay["floor"].is_object()) << replay.value("floor_note", "");
  EXPECT_EQ(replay["floor"]["frames"].size(), 13u);
  EXPECT_EQ(replay["floor"]["frames"][0]["png"].get<std::string>().substr(0, 8), "iVBORw0K")
      << "base64 of a PNG signature";
  // The runs list and the files list know it.
  EXPECT_EQ(s.get("/api/runs").size(), 1u);
  const json files = s.get("/api/files");
  ASSERT_EQ(files["recordings"].size(), 1u);
  EXPECT_EQ(files["recordings"][0]["score"].get<double>(), cli["score"].get<double>());
}

TEST(Serve, TheQueueIsBoundedAndARunCanBeCancelled) {
  auto o = options("queue");
  o.queue = 1;
  Served s(o);
  // A long physics run, cancelled once it is running.
  const json long_run = {{"fsm", "--nstates 1 --s0 0 --rwm0 5 --phe0 2"},
                         {"mission", "aggregation"},
                         {"profile", "physics"},
                         {"duration", 600}};
  const json first = s.post("/api/runs", long_run, 202);
  const json refused = s.post("/api/runs", long_run, 429);
  EXPECT_THAT(refused["error"].get<std::string>(), HasSubstr("queue is full"));
  s.post("/api/runs/" + std::to_string(first["id"].get<int>()) + "/cancel", json::object(), 200);
  const json ended = s.finished(first["id"]);
  EXPECT_EQ(ended["state"], "cancelled");
  EXPECT_FALSE(fs::exists(o.runs / ended["name"].get<std::string>()))
      << "a cancelled run leaves no recording";
  for (const auto& e : fs::directory_iterator(o.runs)) ADD_FAILURE() << "left: " << e.path();
  // The queue has room again.
  const json short_run = {{"fsm", "--nstates 1 --s0 1 --phe0 0"}, {"duration", 1}};
  const json again = s.post("/api/runs", short_run, 202);
  EXPECT_EQ(s.finished(again["id"])["state"], "done");
}

TEST(Serve, FilesOutsideTheGivenFoldersAreRefused) {
  const auto rec = folder("paths-recordings");
  const auto outside = folder("paths-outside");
  write(outside / "secret.zip", "not yours");
  write(rec / "notes.txt", "not a recording");
  fs::create_symlink(outside / "secret.zip", rec / "link.zip");
  auto o = options("paths");
  o.recordings = {rec};
  Served s(o);
  s.get("/api/replay?root=1&path=../paths-outside/secret.zip", 400);
  s.get("/api/replay?root=1&path=" + (outside / "secret.zip").string(), 400);
  s.get("/api/replay?root=1&path=link.zip", 403);
  s.get("/api/replay?root=1&path=notes.txt", 404);
  s.get("/api/replay?root=7&path=a.zip", 404);
  s.get("/api/replay?root=-1&path=a.zip", 404);
  s.get("/api/replay?root=1", 400);
  // A damaged recording inside: a clear refusal, not a crash.
  write(rec / "damaged.zip", "PK not really");
  const json damaged = s.get("/api/replay?root=1&path=damaged.zip", 400);
  EXPECT_THAT(damaged["error"].get<std::string>(), HasSubstr("damaged.zip"));
}

TEST(Serve, DesignFoldersOfferTheirBestAndElites) {
  const auto designs = folder("designs");
  fs::create_directories(designs / "agg");
  write(designs / "agg" / "design.json",
        R"({"mission": "aggregation", "profile": "abstract", "duration": 60.0,
            "method": "habanero", "budget": 5000, "seed": 1})");
  write(designs / "agg" / "best.txt", "# a report\n--nstates 1 --s0 0 --rwm0 5 --phe0 2\n");
  write(designs / "agg" / "elites.csv",
        "rank,id,fsm\n1,12,\"--nstates 1 --s0 0 --rwm0 5 --phe0 2\"\n"
        "2,40,\"--nstates 1 --s0 1 --phe0 1\"\n");
  fs::create_directories(designs / "own-mission");
  write(designs / "own-mission" / "design.json",
        R"({"mission": "/somewhere/my-arena.xml", "profile": "physics", "method": "habanero"})");
  write(designs / "own-mission" / "best.txt", "--nstates 1 --s0 1 --phe0 0\n");
  auto o = options("designs-served");
  o.designs = {designs};
  Served s(o);
  const json files = s.get("/api/files");
  ASSERT_EQ(files["designs"].size(), 2u) << files.dump();
  const json& agg = files["designs"][0];
  EXPECT_EQ(agg["path"], "agg");
  EXPECT_EQ(agg["runnable_mission"], "aggregation");
  ASSERT_EQ(agg["candidates"].size(), 2u) << "elite 1, the best, is listed once";
  EXPECT_EQ(agg["candidates"][0]["role"], "elite 1 (best)");
  EXPECT_EQ(agg["candidates"][1]["role"], "elite 2");
  EXPECT_EQ(agg["candidates"][1]["fsm"], "--nstates 1 --s0 1 --phe0 1");
  EXPECT_TRUE(agg["candidates"][1]["valid"]);
  EXPECT_TRUE(files["designs"][1]["runnable_mission"].is_null())
      << "a mission file of the design's own is not run from the browser";
}

}  // namespace
