#pragma once
// Runs the habanero program under test (HABANERO_BINARY, set by tests/CMakeLists.txt) through
// the shell, for the command-line tests.
#include <sys/wait.h>

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <set>
#include <sstream>
#include <string>

namespace habanero::test {

struct Result {
  int code;         // exit code; 128 + N when killed by signal N
  std::string out;  // stdout and stderr together
};

/// Runs a shell command line, stdout and stderr together.
inline Result run_shell(const std::string& command) {
  const std::string cmd = command + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  std::string out;
  char buf[4096];
  while (std::size_t n = fread(buf, 1, sizeof buf, p)) out.append(buf, n);
  const int status = pclose(p);
  const int code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  return {code, out};
}

/// The habanero program with `args`; `prefix` goes before it (e.g. "ulimit -v 1000000; ").
inline Result run(const std::string& args, const std::string& prefix = "") {
  return run_shell(prefix + std::string(HABANERO_BINARY) + " " + args);
}

/// The file `name` in this test program's scratch folder, /tmp/habanero-SUITE-PID/, created, and
/// emptied on the process's first use of it: a folder of that name left by a dead process (PIDs
/// are reused, also from one CI run to the next where /tmp persists and the same sequence of
/// processes starts) would hand its files to this one, and an output that "exists" is refused.
inline std::filesystem::path scratch_file(const std::string& suite, const std::string& name) {
  static std::mutex mutex;
  static std::set<std::string> emptied;
  const auto dir = std::filesystem::temp_directory_path() /
                   ("habanero-" + suite + "-" + std::to_string(getpid()));
  const std::lock_guard<std::mutex> lock(mutex);
  if (emptied.insert(suite).second) std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir / name;
}

/// A file's bytes ("" if it cannot be read).
inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// Writes `text` to `p`; returns `p`.
inline std::filesystem::path write_text(const std::filesystem::path& p, const std::string& text) {
  std::ofstream(p) << text;
  return p;
}

}  // namespace habanero::test
