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

/// `prefix` goes before the program (e.g. "ulimit -v 1000000; ").
inline Result run(const std::string& args, const std::string& prefix = "") {
  const std::string cmd = prefix + std::string(HABANERO_BINARY) + " " + args + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  std::string out;
  char buf[4096];
  while (std::size_t n = fread(buf, 1, sizeof buf, p)) out.append(buf, n);
  const int status = pclose(p);
  const int code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  return {code, out};
}

}  // namespace habanero::test
