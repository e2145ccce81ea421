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

/// The address of the function `name` in a plug-in's `handle`, or nullptr with
/// "no function NAME" appended to `error` (a plug-in of another build).
void* plugin_function(void* handle, const char* name, std::string& error);

/// plugin_function() into a function pointer of its type: `bound` stays null on failure.
template <class Function>
void bind_plugin_function(void* handle, const char* name, Function*& bound, std::string& error) {
  bound = reinterpret_cast<Function*>(plugin_function(handle, name, error));
}

}  // namespace habanero::app
