#pragma once
// Output files are written to a temporary sibling and renamed into place on commit(), so a run
// that fails or is interrupted never leaves a half-written file under the requested name.
#include <filesystem>
#include <fstream>

namespace habanero::core {

class AtomicFile {
 public:
  /// Opens `<path>.tmp-<pid>` for writing; throws UsageError if it cannot be created.
  explicit AtomicFile(std::filesystem::path path);
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;
  /// Removes the temporary file unless commit() succeeded.
  ~AtomicFile();

  std::ofstream& stream() { return out_; }
  /// Flushes, closes and renames onto the final path; throws UsageError on an I/O failure.
  void commit();
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
  std::filesystem::path tmp_;
  std::ofstream out_;
  bool committed_ = false;
};

}  // namespace habanero::core
