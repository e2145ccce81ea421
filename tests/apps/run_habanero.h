#pragma once
// Runs the habanero program under test (HABANERO_BINARY, set by tests/CMakeLists.txt) through
// the shell, for the command-line tests.
#include <sys/wait.h>

#include <cstdio>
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

}  // namespace habanero::test
