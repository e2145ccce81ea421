// habanero-fuzz: a seeded mutation fuzzer for every reader of user input (docs/fuzzing.md).
//
//   habanero-fuzz TARGET [--iterations N] [--seed S] [--timeout SECONDS] [--out DIR]
//   habanero-fuzz TARGET --input FILE          replays one input (a saved finding)
//
// TARGET is fsm (FSM strings), model (every kind of model file, loaded alone, as part of a model
// set, and run for a few control steps), csv (calibration tables, design journals, controllers
// files, network files) or all. Inputs are the shipped files and strings, mutated by a seeded
// generator: the same seed gives the same inputs on any machine.
//
// An input passes when its reader returns or throws one of the documented user-input errors
// (core::ModelError, core::UsageError and its FsmError), whose message must be non-empty. Any
// other exception (std::bad_alloc, std::out_of_range, ...), a crash (run it in the sanitize
// preset to see memory errors), or an input that takes longer than --timeout is a finding: the
// input is written to DIR/TARGET-ITERATION.bin and the fuzzer exits 1.
#include <algorithm>
#include <cctype>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <mutex>
#include <optional>
#include <random>
#include <sstream>
#include <string>
#include <string_view>
#include <thread>
#include <csignal>
#include <cstring>
#include <fcntl.h>
#include <unistd.h>
#include <vector>

#include "apps/evaluate.h"
#include "apps/journal.h"
#include "apps/mission_run.h"
#include "sim/model_set.h"
#include "apps/validate.h"
#include "apps/realities.h"
#include "automode/evopheromone.h"
#include "automode/fsm_string.h"
#include "calibration/csv.h"
#include "calibration/floor_data.h"
#include "calibration/motion_data.h"
#include "core/error.h"

namespace fs = std::filesystem;
using namespace habanero;

namespace {

// ------------------------------------------------------------------------------------------
// Inputs and mutations

struct Seed {
  std::string kind;  // which reader: "fsm", a model file's path under models/, a csv kind
  std::string text;
};

std::string read_file(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read seed file " + p.string());
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

class Mutator {
 public:
  explicit Mutator(std::uint64_t seed) : rng_(seed) {}

  std::uint64_t below(std::uint64_t n) { return n == 0 ? 0 : rng_() % n; }

  std::string mutate(std::string s, const std::vector<Seed>& pool) {
    const int rounds = 1 + static_cast<int>(below(4));
    for (int r = 0; r < rounds; ++r) step(s, pool);
    if (s.size() > kMaxInput) s.resize(kMaxInput);
    return s;
  }

 private:
  static constexpr std::size_t kMaxInput = 1 << 16;

  void step(std::string& s, const std::vector<Seed>& pool) {
    const std::size_t pos = below(s.size() + 1);
    switch (below(11)) {
      case 0:  // flip one bit
        if (!s.empty()) s[pos % s.size()] ^= static_cast<char>(1u << below(8));
        break;
      case 1:  // one byte, often one that matters to a parser
        if (!s.empty()) s[pos % s.size()] = pick_byte();
        break;
      case 2:  // delete a span
        s.erase(std::min(pos, s.size()), 1 + below(16));
        break;
      case 3: {  // duplicate a span
        const std::size_t len = std::min<std::size_t>(1 + below(64), s.size() - std::min(pos, s.size()));
        s.insert(pos, s.substr(pos, len));
        break;
      }
      case 4:  // insert a token that matters to some reader
        s.insert(pos, pick(kTokens));
        break;
      case 5:
      case 6:
      case 7:
        replace_number(s);
        break;
      case 8: {  // splice a piece of another input
        const std::string& other = pool[below(pool.size())].text;
        if (other.empty()) break;
        const std::size_t from = below(other.size());
        s.insert(pos, other.substr(from, 1 + below(128)));
        break;
      }
      case 9:  // truncate
        s.resize(pos);
        break;
      default:  // swap two whitespace-separated tokens, or repeat one
        swap_tokens(s);
        break;
    }
  }

  char pick_byte() {
    static const char bytes[] = {'\0', '\r', '\n', '\t', ' ', ',', '"', '<', '>', '=', '#',
                                 '-', '.', 'e', '\xA0', '\xC2', '\xEF', '\xFF', '\x7F'};
    if (below(4) == 0) return static_cast<char>(below(256));
    return bytes[below(sizeof bytes)];
  }

  template <std::size_t N>
  std::string pick(const std::string_view (&list)[N]) {
    return std::string(list[below(N)]);
  }

  // A number in the text (the start of one, found at a random place) replaced by an extreme.
  void replace_number(std::string& s) {
    if (s.empty()) return;
    std::size_t at = below(s.size());
    std::size_t tries = 0;
    while (tries++ < s.size() && !std::isdigit(static_cast<unsigned char>(s[at])))
      at = (at + 1) % s.size();
    if (!std::isdigit(static_cast<unsigned char>(s[at]))) {
      s.insert(below(s.size() + 1), pick(kNumbers));
      return;
    }
    std::size_t b = at, e = at;
    auto numeric = [&](char c) {
      return std::isdigit(static_cast<unsigned char>(c)) || c == '.' || c == 'e' || c == 'E' ||
             c == '-' || c == '+';
    };
    while (b > 0 && numeric(s[b - 1])) --b;
    while (e < s.size() && numeric(s[e])) ++e;
    s.replace(b, e - b, pick(kNumbers));
  }

  void swap_tokens(std::string& s) {
    std::vector<std::pair<std::size_t, std::size_t>> tokens;
    std::size_t i = 0;
    while (i < s.size()) {
      while (i < s.size() && std::isspace(static_cast<unsigned char>(s[i]))) ++i;
      const std::size_t b = i;
      while (i < s.size() && !std::isspace(static_cast<unsigned char>(s[i]))) ++i;
      if (i > b) tokens.emplace_back(b, i - b);
    }
    if (tokens.size() < 2) return;
    const auto a = tokens[below(tokens.size())];
    const auto c = tokens[below(tokens.size())];
    const std::string ta = s.substr(a.first, a.second);
    if (below(3) == 0) {  // repeat token a after token c
      s.insert(c.first + c.second, " " + ta);
      return;
    }
    if (a.first == c.first) return;
    const auto& first = a.first < c.first ? a : c;
    const auto& second = a.first < c.first ? c : a;
    const std::string t1 = s.substr(first.first, first.second);
    const std::string t2 = s.substr(second.first, second.second);
    s.replace(second.first, second.second, t1);
    s.replace(first.first, first.second, t2);
  }

  static constexpr std::string_view kNumbers[] = {
      "0", "-0", "-1", "1", "2", "5", "7", "12", "1e308", "-1e308", "1e-308", "4.9e-324",
      "1e309", "nan", "NaN", "inf", "-inf", "1e9", "-1e9", "1e-9", "2147483647", "2147483648",
      "-2147483649", "9223372036854775807", "18446744073709551616", "0x10", "1e", "", ".",
      "+5", ".5", "5.", "1,5", "00000000000000000000000001", "1e-5", "1000", "1e300", "-0.0",
      "3.4028235e38", "0.1e1000"};
  static constexpr std::string_view kTokens[] = {
      "<", ">", "/>", "\"", "'", "&amp;", "&#0;", "&#x110000;", "<!--", "-->", "<![CDATA[",
      "\xEF\xBB\xBF", "\r", "\r\n", "\n", "\t", "\xC2\xA0", std::string_view("\0", 1),
      ",", ",,", "#", "--s0 ", "--n0 ", "--nstates ", "--c0x0 ", "--p0x0 ", "--s4 ", "--n3x3 ",
      "--rwm0 ", "--vel0 ", "--phe0 ", "--clr0 ", "--fov0 ", "--att0 ", "x", " nn:", "random-walk",
      "label: ", "# design.json fnv1a64 ", "<box/>", "<light/>", "<start/>", "<robot/>",
      "kind=\"abstract\"", "kind=\"physics\"", " x=\"1\"", "<arena file=\"/dev/zero\"/>",
      "<arena file=\"../arenas/open.xml\"/>", "time_s", "_W_m2", "_mm", "spot", "\"\"\"\""};

  std::mt19937_64 rng_;
};

// ------------------------------------------------------------------------------------------
// Targets: each takes one input and returns, or throws a documented error.

struct Context {
  fs::path source;    // the repository
  fs::path scratch;   // a private copy of models/ and a place for files
  std::vector<Seed> fsm_seeds, model_seeds, csv_seeds;
  // For tables that give pwm and distance instead of irradiance.
  std::optional<calibration::PointSourceLed> led;
};

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

void load_seeds(Context& c) {
  // FSM strings: the reference controllers and the hand designs, without labels or comments.
  auto add_fsm_lines = [&](const fs::path& file) {
    for (const auto& l : lines_of(read_file(file))) {
      const auto dash = l.find("--");
      if (l.empty() || l[0] == '#' || dash == std::string::npos) continue;
      c.fsm_seeds.push_back({"fsm", l.substr(dash)});
    }
  };
  add_fsm_lines(c.source / "tests/data/argos/controllers.txt");
  for (const auto& e : fs::directory_iterator(c.source / "models/designs")) add_fsm_lines(e.path());

  // Model files, each as its path under models/.
  for (const auto& e : fs::recursive_directory_iterator(c.source / "models")) {
    if (e.is_regular_file() && e.path().extension() == ".xml") {
      c.model_seeds.push_back(
          {fs::relative(e.path(), c.source / "models").string(), read_file(e.path())});
    }
  }
  std::sort(c.model_seeds.begin(), c.model_seeds.end(),
            [](const Seed& a, const Seed& b) { return a.kind < b.kind; });

  // Tables and the other line-oriented files.
  c.led = calibration::load_point_source_led(c.source / "models/optics/uv-ring.xml", 1);
  c.csv_seeds.push_back({"floor", read_file(c.source / "models/data/sample-floor-spots.csv")});
  c.csv_seeds.push_back({"tracking", read_file(c.source / "models/data/sample-tracking.csv")});
  c.csv_seeds.push_back({"floor", "time_s,spot,pwm,distance_mm,g\n0,a,0,0,200\n5,a,255,3,150\n"
                                  "10,a,0,3,170\n"});
  c.csv_seeds.push_back({"regions", "spot,x,y,w,h\na,10,10,5,5\nb,20,20,4,4\n"});
  c.csv_seeds.push_back({"exposure", "time_s,spot,irradiance_W_m2\n0,a,0\n5,a,2.5\n10,b,1\n"});
  c.csv_seeds.push_back(
      {"journal", app::journal_preamble("0123456789abcdef") + app::journal_row(1, 7, 12.5) +
                      app::journal_row(2, 14893072281008372131ull, 1234.5678901234567) +
                      app::journal_row(1, 8, 0.0)});
  c.csv_seeds.push_back({"controllers", read_file(c.source / "tests/data/argos/controllers.txt") +
                                            "rw: random-walk\nrandom-walk\n"});
  std::string net = std::string(automode::kNetworkFileHeader) + " 1\n";
  for (int i = 0; i < automode::kNetworkWeights; ++i)
    net += std::to_string((i % 11 - 5) * 0.5) + (i % 7 == 6 ? "  # input\n" : " ");
  c.csv_seeds.push_back({"network", net});
}

void fuzz_fsm(const Context&, const Seed&, const std::string& input) {
  std::vector<std::string> warnings;
  automode::FsmParseOptions options;
  const auto spec = automode::parse_fsm(input, options, &warnings);
  // What parses must write back to a string that parses to the same machine.
  const std::string text = automode::to_fsm_string(spec);
  const auto again = automode::parse_fsm(text, options);
  if (automode::to_fsm_string(again) != text)
    throw std::logic_error("FSM round trip differs: '" + text + "'");
  options.allow_extra_parameters = false;
  try {
    automode::parse_fsm(input, options);
  } catch (const core::UsageError&) {
  }
}

void write_file(const fs::path& p, const std::string& text) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out << text;
  if (!out) throw std::runtime_error("cannot write " + p.string());
}

// The mutant takes the place of its file in a private copy of models/; it is validated alone,
// then loaded in the model set of a run that uses it, which is prepared and stepped.
void fuzz_model(const Context& c, const Seed& seed, const std::string& input) {
  const fs::path models = c.scratch / "models";
  const fs::path file = models / seed.kind;
  struct Restore {
    fs::path file;
    std::string text;
    ~Restore() { write_file(file, text); }
  } restore{file, seed.text};
  write_file(file, input);

  const auto problems = app::validate_model_file(file);
  for (const auto& p : problems)
    if (p.empty()) throw std::logic_error("validate gave an empty problem");

  const std::string& k = seed.kind;
  if (k.rfind("perturbations/", 0) == 0) {
    // A perturbation file is used by drawing realities from it (of the models beside it).
    if (!problems.empty()) return;
    app::RealitiesOptions r;
    r.perturb = file;
    r.count = 2;
    r.seed = 1 + input.size();
    r.out = c.scratch / "realities";
    r.models_dir = models;
    r.force = true;
    app::write_realities(r);
    return;
  }
  app::ModelSources sources;
  sources.models_dir = models;
  if (k.rfind("missions/", 0) == 0) {
    sources.mission = file.string();
  } else if (k.rfind("arenas/", 0) == 0) {
    // The missions of the shipped set that use this arena.
    const std::string name = fs::path(k).stem().string();
    sources.mission = name == "open" ? "open" : name == "octagon" ? "octagon" : "rendezvous-point";
  } else if (k == "profiles/abstract.xml") {
    sources.profile = "abstract";
    sources.mission = "aggregation";
  } else if (k == "floor/phormica.xml") {
    sources.material_file = file;
  } else if (k == "physics.xml") {
    sources.physics_file = file;
  } else if (k == "epuck.xml") {
    sources.robot_file = file;
  }
  if (k == "physics.xml" || k == "profiles/physics.xml" || k == "epuck.xml") {
    // Also under the abstract profile, which reads them differently.
    if (input.size() % 2) sources.profile = "abstract";
  }
  const app::ModelSet set = app::load_model_set(sources);
  app::RunSetup setup;
  setup.robots = 2;
  setup.duration = 0.3;
  setup.seed = 1 + input.size();
  auto run = app::prepare_run(set, setup, /*cameras=*/true);
  for (long s = 0; s < std::min<long>(run.steps, 3); ++s) {
    for (int i = 0; i < run.sim->robots(); ++i) {
      automode::Rm41Input in;
      run.sim->read(i, in);
      automode::Rm41Output out;
      out.left = 0.1;
      out.right = 0.05;
      run.sim->write(i, out);
    }
    run.sim->step();
  }
}

void fuzz_csv(const Context& c, const Seed& seed, const std::string& input) {
  const std::string& k = seed.kind;
  if (k == "journal") {
    app::parse_journal(input, "journal.csv");
    return;
  }
  if (k == "network") {
    automode::parse_network(input, "net.txt");
    return;
  }
  if (k == "controllers") {
    const fs::path file = c.scratch / "controllers.txt";
    write_file(file, input);
    // It warns on stderr about ignored parameters; thousands of inputs would bury the report.
    struct Quiet {
      int saved = ::dup(2);
      Quiet() {
        const int null = ::open("/dev/null", O_WRONLY);
        ::dup2(null, 2);
        ::close(null);
      }
      ~Quiet() {
        ::dup2(saved, 2);
        ::close(saved);
      }
    } quiet;
    app::read_controllers(file.string());
    return;
  }
  const auto table = calibration::parse_csv(input, k + ".csv");
  if (k == "tracking") {
    calibration::parse_tracking_table(table);
  } else if (k == "floor") {
    calibration::parse_floor_table(table, input.size() % 3 || input == seed.text ? &*c.led : nullptr);
  } else if (k == "regions") {
    calibration::parse_regions(table);
  } else if (k == "exposure") {
    const auto regions = calibration::parse_regions(calibration::parse_csv(
        "spot,x,y,w,h\na,10,10,5,5\nb,20,20,4,4\n", "regions.csv"));
    calibration::parse_exposure_log(table, regions, input.size() % 3 || input == seed.text ? &*c.led : nullptr);
  }
}

// ------------------------------------------------------------------------------------------
// The driver

struct Options {
  std::vector<std::string> targets;
  long iterations = 1000;
  std::uint64_t seed = 1;
  double timeout = 10.0;
  fs::path out = ".";
  fs::path input;
};

[[noreturn]] void usage(const std::string& message) {
  std::cerr << "habanero-fuzz: " << message
            << "\nusage: habanero-fuzz fsm|model|csv|all [--iterations N] [--seed S] "
               "[--timeout SECONDS] [--out DIR] [--input FILE]\n";
  std::exit(2);
}

Options parse_options(int argc, char** argv) {
  Options o;
  if (argc < 2) usage("missing target");
  const std::string t = argv[1];
  if (t == "all") {
    o.targets = {"fsm", "model", "csv"};
  } else if (t == "fsm" || t == "model" || t == "csv") {
    o.targets = {t};
  } else {
    usage("unknown target '" + t + "'");
  }
  for (int i = 2; i < argc; ++i) {
    const std::string a = argv[i];
    if (i + 1 >= argc) usage(a + " needs a value");
    const std::string v = argv[++i];
    try {
      std::size_t used = 0;
      if (a == "--iterations") {
        o.iterations = std::stol(v, &used);
        if (o.iterations < 0) throw std::invalid_argument("negative");
      } else if (a == "--seed") {
        o.seed = std::stoull(v, &used);
      } else if (a == "--timeout") {
        o.timeout = std::stod(v, &used);
        if (!(o.timeout > 0)) throw std::invalid_argument("not positive");
      } else if (a == "--out") {
        o.out = v;
        used = v.size();
      } else if (a == "--input") {
        o.input = v;
        used = v.size();
      } else {
        usage("unknown option " + a);
      }
      if (used != v.size()) throw std::invalid_argument("trailing characters");
    } catch (const std::logic_error&) {
      usage(a + " " + v + ": not a valid value");
    }
  }
  return o;
}

// The input under test, for the watchdog to save if it hangs.
std::mutex g_current_mutex;
std::string g_current_input, g_current_name;
std::atomic<long> g_current_started{0};  // steady clock, ms; 0 when idle

long now_ms() {
  return std::chrono::duration_cast<std::chrono::milliseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

// A crash is a finding too: the handler writes the input under test to the path prepared for
// it (open/write only: it runs in a signal handler), then lets the signal end the process.
// Sanitizers report to stderr and, with abort_on_error=1 (the sanitize test preset), abort.
char g_crash_path[4096];
const char* volatile g_crash_data = nullptr;
volatile std::size_t g_crash_size = 0;

extern "C" void on_crash(int sig) {
  if (g_crash_data != nullptr) {
    const int fd = ::open(g_crash_path, O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd >= 0) {
      const char* p = g_crash_data;
      std::size_t left = g_crash_size;
      while (left > 0) {
        const ssize_t w = ::write(fd, p, left);
        if (w <= 0) break;
        p += w;
        left -= static_cast<std::size_t>(w);
      }
      ::close(fd);
    }
    static const char msg[] = "\nFINDING: crash (signal); input saved to ";
    (void)!::write(2, msg, sizeof msg - 1);
    (void)!::write(2, g_crash_path, std::strlen(g_crash_path));
    (void)!::write(2, "\n", 1);
  }
  std::raise(sig);  // SA_RESETHAND: the default action now
}

void arm_crash_handler(const fs::path& file, const std::string& input) {
  g_crash_data = nullptr;
  std::snprintf(g_crash_path, sizeof g_crash_path, "%s", file.c_str());
  g_crash_size = input.size();
  g_crash_data = input.data();
}

void save_finding(const fs::path& file, const std::string& input) {
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  out << input;
}

using Target = void (*)(const Context&, const Seed&, const std::string&);

Target target_of(const std::string& name) {
  if (name == "fsm") return fuzz_fsm;
  if (name == "model") return fuzz_model;
  return fuzz_csv;
}

const std::vector<Seed>& seeds_of(const Context& c, const std::string& name) {
  if (name == "fsm") return c.fsm_seeds;
  if (name == "model") return c.model_seeds;
  return c.csv_seeds;
}

// Runs one input: `what` is empty if it passed; `refused` if it threw a documented error.
struct Outcome {
  std::string what;
  bool refused = false;
  std::string message;  // the documented error's
};

Outcome run_one(const Context& c, Target target, const Seed& seed, const std::string& input) {
  Outcome r;
  try {
    target(c, seed, input);
  } catch (const core::ModelError& e) {
    r.refused = true;
    r.message = e.what();
    if (r.message.empty()) r.what = "ModelError with an empty message";
  } catch (const core::UsageError& e) {
    r.refused = true;
    r.message = e.what();
    if (r.message.empty()) r.what = "UsageError with an empty message";
  } catch (const std::exception& e) {
    r.what = std::string("undocumented exception: ") + e.what();
  } catch (...) {
    r.what = "unknown exception";
  }
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  const Options o = parse_options(argc, argv);
  Context c;
  c.source = HABANERO_SOURCE_DIR;
  char tmpl[] = "/tmp/habanero-fuzz-XXXXXX";
  if (!mkdtemp(tmpl)) {
    std::perror("habanero-fuzz: mkdtemp");
    return 2;
  }
  c.scratch = tmpl;
  struct Cleanup {
    fs::path dir;
    ~Cleanup() {
      std::error_code ec;
      fs::remove_all(dir, ec);
    }
  } cleanup{c.scratch};
  try {
    fs::copy(c.source / "models", c.scratch / "models", fs::copy_options::recursive);
    load_seeds(c);
  } catch (const std::exception& e) {
    std::cerr << "habanero-fuzz: " << e.what() << "\n";
    return 2;
  }

  // On an alternate stack, so that a stack overflow is reported too.
  static std::vector<char> alt_stack(1 << 16);
  stack_t ss{};
  ss.ss_sp = alt_stack.data();
  ss.ss_size = alt_stack.size();
  sigaltstack(&ss, nullptr);
  for (int sig : {SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT}) {
    struct sigaction sa {};
    sa.sa_handler = on_crash;
    sa.sa_flags = SA_ONSTACK | SA_RESETHAND;
    sigaction(sig, &sa, nullptr);
  }

  // A hang is a finding: the watchdog saves the input and ends the process.
  std::thread([&] {
    for (;;) {
      std::this_thread::sleep_for(std::chrono::milliseconds(200));
      const long started = g_current_started.load();
      if (started != 0 && now_ms() - started > static_cast<long>(o.timeout * 1000)) {
        std::lock_guard lock(g_current_mutex);
        const fs::path f = o.out / (g_current_name + ".bin");
        save_finding(f, g_current_input);
        std::cerr << "FINDING " << g_current_name << ": no answer in " << o.timeout
                  << " s; input saved to " << f << "\n";
        std::_Exit(1);
      }
    }
  }).detach();

  if (!o.input.empty()) {  // replay one saved input against its target's seeds' readers
    const std::string input = read_file(o.input);
    int failed = 0;
    for (const auto& t : o.targets) {
      for (const auto& seed : seeds_of(c, t)) {
        {
          std::lock_guard lock(g_current_mutex);
          g_current_input = input;
          g_current_name = t + "-replay";
        }
        arm_crash_handler(o.out / (t + "-replay.bin"), input);
        g_current_started = now_ms();
        const std::string what = run_one(c, target_of(t), seed, input).what;
        g_current_started = 0;
        if (!what.empty()) {
          std::cerr << "FINDING " << t << " (" << seed.kind << "): " << what << "\n";
          ++failed;
        }
      }
    }
    std::cout << (failed ? "failed\n" : "passed\n");
    return failed ? 1 : 0;
  }

  int status = 0;
  for (const auto& t : o.targets) {
    const auto& seeds = seeds_of(c, t);
    const Target target = target_of(t);
    // Each target has its own stream, so adding a target does not change another's inputs.
    Mutator mutator(o.seed * 0x9E3779B97F4A7C15ull + std::hash<std::string>{}(t));
    const auto t0 = std::chrono::steady_clock::now();
    long accepted = 0, refused = 0;
    double slowest = 0.0;
    for (long n = 0; n < o.iterations; ++n) {
      const Seed& seed = seeds[mutator.below(seeds.size())];
      // One input in 16 is the unmutated seed: the readers must accept what we ship.
      const bool pristine = mutator.below(16) == 0;
      const std::string input = pristine ? seed.text : mutator.mutate(seed.text, seeds);
      const std::string name = t + "-" + std::to_string(o.seed) + "-" + std::to_string(n);
      {
        std::lock_guard lock(g_current_mutex);
        g_current_input = input;
        g_current_name = name;
      }
      arm_crash_handler(o.out / (name + ".bin"), input);
      const auto s0 = std::chrono::steady_clock::now();
      g_current_started = now_ms();
      const Outcome r = run_one(c, target, seed, input);
      std::string what = r.what;
      const bool threw = r.refused;
      g_current_started = 0;
      slowest = std::max(slowest, std::chrono::duration<double>(std::chrono::steady_clock::now() - s0).count());
      if (pristine && threw && what.empty())
        what = "a shipped " + seed.kind + " input is refused: " + r.message;
      if (!what.empty()) {
        const fs::path f = o.out / (name + ".bin");
        save_finding(f, input);
        std::cerr << "FINDING " << name << " (" << seed.kind << "): " << what
                  << "\n  input saved to " << f << "; replay: habanero-fuzz " << t
                  << " --input " << f << "\n";
        status = 1;
        break;
      }
      (threw ? refused : accepted)++;
    }
    const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::cout << t << ": " << (accepted + refused) << " inputs (" << accepted << " accepted, "
              << refused << " refused with a located error), " << secs << " s, slowest "
              << slowest << " s, seed " << o.seed << "\n";
    if (status) break;
  }
  return status;
}
