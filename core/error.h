#pragma once
// Error types shared by every layer. Invalid user input throws one of these with a precise
// message; `main` catches them and exits with code 2. Library code never calls exit().
#include <stdexcept>
#include <string>

namespace habanero::core {

/// A model file (XML) that cannot be used: broken XML, missing or unknown element/attribute,
/// value out of range. The message lists every problem found, each as "file:line: ...".
class ModelError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A bad command-line value or override (`--set`), or another misuse by the caller.
class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The user asked the run to stop (Ctrl-C, SIGTERM); outputs are abandoned, not half-written.
class Interrupted : public std::runtime_error {
 public:
  Interrupted() : std::runtime_error("interrupted") {}
};

}  // namespace habanero::core
