// Loading the plug-ins (apps/plugin.h): where a plug-in is looked for, and what a failure says.
#include <dlfcn.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>

#include "apps/plugin.h"

namespace habanero::app {
namespace {

using ::testing::HasSubstr;

TEST(Plugin, AMissingLibraryIsReportedWithEveryPathTried) {
  std::string error;
  void* handle = open_plugin("libhabanero_no_such_plugin.so", "/nonexistent/libhabanero_other.so",
                             RTLD_NOW | RTLD_LOCAL, error);
  EXPECT_EQ(handle, nullptr);
  // Beside the test program first, then the built path, each with the loader's reason.
  EXPECT_THAT(error, HasSubstr("libhabanero_no_such_plugin.so: "));
  EXPECT_THAT(error, HasSubstr("/nonexistent/libhabanero_other.so: "));
  EXPECT_THAT(error, HasSubstr("No such file"));
}

TEST(Plugin, AMissingFunctionIsNamed) {
  // The ZIP plug-in as CMake built it: its functions bind, an unknown one is named.
  std::string error;
  void* handle =
      open_plugin("libhabanero_zip.so", HABANERO_ZIP_PLUGIN_FILE, RTLD_NOW | RTLD_LOCAL, error);
  ASSERT_NE(handle, nullptr) << error;
  error.clear();  // (it lists the places tried before the one that loaded)
  bool (*write)(const void*, void*, void*) = nullptr;
  bind_plugin_function(handle, "habanero_zip_write", write, error);
  EXPECT_NE(write, nullptr);
  EXPECT_EQ(error, "");
  void (*missing)() = reinterpret_cast<void (*)()>(1);  // not null before: the call resets it
  bind_plugin_function(handle, "habanero_zip_no_such_function", missing, error);
  EXPECT_EQ(missing, nullptr);
  EXPECT_EQ(error, "\n  no function habanero_zip_no_such_function in the plug-in");
}

}  // namespace
}  // namespace habanero::app
