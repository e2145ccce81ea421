#include "apps/plugin.h"

#include <dlfcn.h>

#include <filesystem>
#include <vector>

namespace habanero::app {

void* open_plugin(const std::string& file_name, const std::string& built_path, int flags,
                  std::string& error) {
  std::vector<std::string> candidates;
  std::error_code ec;
  const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (!ec) candidates.push_back((exe.parent_path() / file_name).string());
  // In the build tree both are the same file: tried (and reported) once.
  if (candidates.empty() || candidates.front() != built_path) candidates.push_back(built_path);
  for (const auto& c : candidates) {
    if (void* handle = dlopen(c.c_str(), flags)) return handle;
    const char* e = dlerror();
    error += "\n  " + c + ": " + (e ? e : "not loadable");
  }
  return nullptr;
}

void* plugin_function(void* handle, const char* name, std::string& error) {
  void* address = dlsym(handle, name);
  if (address == nullptr) error += std::string("\n  no function ") + name + " in the plug-in";
  return address;
}

}  // namespace habanero::app
