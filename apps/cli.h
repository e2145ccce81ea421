// The `habanero` command line's building blocks: one class per subcommand (apps/commands.cpp)
// and the option groups and checks they share. main() (apps/main.cpp) registers the commands,
// parses, and runs the one selected.
#pragma once

#include <CLI/CLI.hpp>
#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "core/model.h"
#include "sim/model_set.h"

namespace habanero::app {
struct RunSetup;  // apps/mission_run.h
}  // namespace habanero::app

namespace habanero::cli {

/// A subcommand: its constructor registers its options on the app; run() executes it after a
/// successful parse and returns the exit code (0 success, 2 bad input, 130 interrupted).
class Command {
 public:
  virtual ~Command() = default;
  virtual bool selected() const = 0;
  virtual int run() = 0;

  std::atomic<bool>* stop = nullptr;  // set by SIGINT/SIGTERM; long runs poll it
  std::string argv0;                  // the program as invoked
};

/// Every subcommand, registered on `app` in the order --help lists them.
std::vector<std::unique_ptr<Command>> make_commands(CLI::App& app);

/// Parses "a,b[,c...]" into exactly n finite numbers; throws UsageError naming the flag.
std::vector<double> parse_list(const std::string& flag, const std::string& text, std::size_t n,
                               const char* shape);
/// A seed in 0 .. 2^64-1; throws UsageError.
std::uint64_t parse_seed(const std::string& text);

/// A CLI11 check of a number in `range` (finite; a whole number when `integer`), run on the
/// text before conversion, so "nan", "inf" and "1e400" are refused; the message states the rule
/// in words ("'0' must be >= 1"), not CLI11's 300-digit bounds.
CLI::Validator number_in(const core::Range& range, bool integer = false);
CLI::Validator count_in(int lo, int hi);
/// Run lengths: (0, kMaxDuration] of simulated time.
CLI::Validator duration_check();

/// The run flags of evaluate, design, target-runner, irace-setup and gap (--profile, --noise,
/// --robots, --duration): one definition, their values, and what they set.
struct RunFlags {
  std::string profile = "physics", noise = "on";
  int robots = 0;
  double duration = 0;
  CLI::Option* robots_opt = nullptr;
  CLI::Option* duration_opt = nullptr;

  void add(CLI::App* cmd, const char* profile_help = "Fidelity profile");
  /// The profile into `sources`; noise, and robots and duration when given, into `run`.
  void apply(app::ModelSources& sources, app::RunSetup& run) const;
};
/// --models, --robot, --physics, --material and --set.
void add_model_options(CLI::App* cmd, app::ModelSources& src);

/// "did you mean" hints for a misspelt subcommand or flag of a command line that failed to parse.
std::vector<std::string> suggestions(CLI::App& app, int argc, char** argv);

}  // namespace habanero::cli
