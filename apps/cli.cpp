#include "apps/cli.h"

#include <algorithm>
#include <charconv>
#include <cmath>

#include "apps/mission_run.h"
#include "core/error.h"
#include "core/format.h"

namespace habanero::cli {

using core::UsageError;

namespace {

// Levenshtein distance, for "did you mean" hints.
std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] != b[j - 1] ? 1u : 0u)});
      diagonal = up;
    }
  }
  return row[b.size()];
}

// The closest of `names` to `word` when close enough to be a typo (at most 2 edits, and fewer
// than half the word), else empty.
std::string closest(const std::string& word, const std::vector<std::string>& names) {
  std::string best;
  std::size_t best_distance = std::max<std::size_t>(1, std::min<std::size_t>(2, word.size() / 2));
  for (const auto& n : names) {
    const std::size_t d = edit_distance(word, n);
    if (d <= best_distance && (best.empty() || d < best_distance)) {
      best = n;
      best_distance = d;
    }
  }
  return best;
}

}  // namespace

std::vector<double> parse_list(const std::string& flag, const std::string& text, std::size_t n,
                               const char* shape) {
  std::string item;
  const auto out = core::parse_number_list(text, &item);
  if (!out) {
    throw UsageError(flag + " '" + text + "': '" + item + "' is not a number (expected " + shape +
                     ")");
  }
  if (out->size() != n) {
    throw UsageError(flag + " '" + text + "': expected " + std::to_string(n) + " numbers (" +
                     shape + "), got " + std::to_string(out->size()));
  }
  return *out;
}

std::uint64_t parse_seed(const std::string& text) {
  std::uint64_t v = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (text.empty() || ec != std::errc() || end != text.data() + text.size()) {
    throw UsageError("--seed '" + text + "': expected an integer in 0 .. 18446744073709551615");
  }
  return v;
}

CLI::Validator number_in(const core::Range& range, bool integer) {
  std::string rule = range.describe();
  if (rule.starts_with("must be ")) rule = rule.substr(8);
  return CLI::Validator(
      [range, integer](std::string& text) -> std::string {
        const auto v = habanero::core::parse_number(text);
        if (!v) return "'" + text + "' is not a finite number";
        if (integer && *v != std::floor(*v)) return "'" + text + "' is not a whole number";
        if (!range.contains(*v)) return "'" + text + "' " + range.describe();
        return {};
      },
      (integer ? "INTEGER " : "NUMBER ") + rule);
}
CLI::Validator count_in(int lo, int hi) {
  return number_in(habanero::core::Range::between(lo, hi), true);
}
CLI::Validator duration_check() {
  return number_in({0.0, habanero::app::kMaxDuration, true, false});
}

std::vector<std::string> suggestions(CLI::App& app, int argc, char** argv) {
  std::vector<std::string> commands;
  for (const auto* sub : app.get_subcommands({})) commands.push_back(sub->get_name());
  std::vector<std::string> out;
  if (argc < 2) return out;
  const std::string first = argv[1];
  CLI::App* sub = nullptr;
  for (auto* c : app.get_subcommands({})) {
    if (c->get_name() == first) sub = c;
  }
  if (sub == nullptr) {
    if (!first.starts_with("-")) {
      if (const auto c = closest(first, commands); !c.empty()) {
        out.push_back("'" + first + "': did you mean '" + c + "'?");
      }
    }
    return out;
  }
  if (sub->get_prefix_command()) return out;  // calibrate: its own program checks the rest
  std::vector<std::string> flags = {"--help"};
  for (const auto* o : sub->get_options()) {
    for (const auto& l : o->get_lnames()) flags.push_back("--" + l);
  }
  for (int i = 2; i < argc; ++i) {
    std::string a = argv[i];
    if (a == "--") break;
    if (!a.starts_with("--")) continue;
    if (const auto eq = a.find('='); eq != std::string::npos) a.resize(eq);
    if (std::find(flags.begin(), flags.end(), a) != flags.end()) continue;
    if (const auto c = closest(a, flags); !c.empty()) {
      out.push_back("'" + a + "': did you mean '" + c + "'?");
    }
  }
  return out;
}

void RunFlags::add(CLI::App* cmd, const char* profile_help) {
  cmd->add_option("--profile", profile, profile_help)->capture_default_str();
  cmd->add_option("--noise", noise, "Sensor and actuator noise")
      ->check(CLI::IsMember({"on", "off"}))
      ->capture_default_str();
  robots_opt = cmd->add_option("--robots", robots, "Number of robots (default: the mission's)")
                   ->check(count_in(1, 1000));
  duration_opt = cmd->add_option("--duration", duration, "Run length, s (default: the mission's)")
                     ->check(duration_check());
}

void RunFlags::apply(app::ModelSources& sources, app::RunSetup& run) const {
  sources.profile = profile;
  run.noise = noise == "on";
  if (*robots_opt) run.robots = robots;
  if (*duration_opt) run.duration = duration;
}

void add_model_options(CLI::App* cmd, app::ModelSources& src) {
  cmd->add_option("--models", src.models_dir, "Folder of model files")
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--robot", src.robot_file, "Robot model file (default models/epuck.xml)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--physics", src.physics_file, "Physics model file (default models/physics.xml)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--material", src.material_file,
                  "Photochromic floor material file (default models/floor/phormica.xml)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--set", src.overrides,
                  "Override a model parameter, PATH=VALUE (e.g. epuck.wheels.radius=0.0205); "
                  "repeatable")
      ->type_name("PATH=VALUE");
}

}  // namespace habanero::cli
