#pragma once
// Plug-ins the program loads on demand (media, MPI): found beside the executable (the build
// tree's apps/), else at the path CMake built them at (for programs elsewhere: tests,
// benchmarks).
#include <string>

namespace habanero::app {

/// dlopen()s `file_name` beside the running executable, else `built_path`, with `flags`
/// (RTLD_*); the handle, or nullptr with `error` listing each path tried and why it failed.
void* open_plugin(const std::string& file_name, const std::string& built_path, int flags,
                  std::string& error);

}  // namespace habanero::app
