#pragma once
// Output files are written to a temporary sibling and renamed into place on commit(), so a run
// that fails or is interrupted never leaves a half-written file under the requested name.
//
// What an output path may be, as a careful Unix tool treats it:
// - a new file, or an existing regular file: written to `<path>.tmp-<pid>` and renamed onto it;
// - a symbolic link (to a file, or dangling): written through it, i.e. the file it points to is
//   replaced as above and the link stays a link;
// - an existing character device or FIFO (/dev/null, /dev/stdout, a pipe): written to directly,
//   never replaced (nothing to make atomic; a failing device such as /dev/full is an I/O error);
// - anything else (a folder, a socket, a block device): refused.
// Temporaries of live AtomicFiles are removed when the object is destroyed without commit()
// and, once remove_temporaries_on_fatal_signals() ran, when the process dies of a signal.
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>

namespace habanero::core {

class AtomicFile {
 public:
  /// Opens `<path>.tmp-<pid>` (or the device) for writing; throws UsageError if it cannot.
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
  std::filesystem::path path_;    // as given, for messages
  std::filesystem::path target_;  // what is written: the path, or the file a link points to
  std::filesystem::path tmp_;     // empty when writing a device directly
  std::ofstream out_;
  bool committed_ = false;
  int slot_ = -1;
};

/// Registers a temporary file written by other means (a video encoder) for removal on a fatal
/// signal, for as long as the object lives; the owner removes or renames the file itself.
class LiveTemporary {
 public:
  explicit LiveTemporary(const std::filesystem::path& path);
  LiveTemporary(const LiveTemporary&) = delete;
  LiveTemporary& operator=(const LiveTemporary&) = delete;
  ~LiveTemporary();

 private:
  int slot_ = -1;
};

/// Registers a staging folder (flat: files only) for removal on a fatal signal while the
/// object lives; the owner renames or removes it itself.
class LiveFolder {
 public:
  explicit LiveFolder(const std::filesystem::path& path);
  LiveFolder(const LiveFolder&) = delete;
  LiveFolder& operator=(const LiveFolder&) = delete;
  ~LiveFolder();

 private:
  int slot_ = -1;
};

/// Why `path` cannot be written as an output file (see the rules above), naming the path; empty
/// if it can. Tries to create (and removes) the temporary sibling, so a folder that exists but
/// refuses new files (/proc, a read-only mount) is found before any work is done.
std::string output_file_problem(const std::filesystem::path& path);

/// The file `path` finally writes to: itself, or the end of its chain of symbolic links.
std::filesystem::path output_target(const std::filesystem::path& path);

/// The whole content of a file, bytes as they are; nullopt when it cannot be read.
std::optional<std::string> read_file(const std::filesystem::path& path);

/// Installs handlers for SIGABRT, SIGSEGV, SIGBUS, SIGFPE and SIGILL (and, with
/// `termination` true, SIGINT, SIGTERM and SIGHUP) that remove every live AtomicFile's
/// temporary, then die of the signal as before. Idempotent.
void remove_temporaries_on_fatal_signals(bool termination = false);

/// Removes every live temporary now (async-signal-safe); for a signal handler about to _exit.
void remove_live_temporaries() noexcept;

}  // namespace habanero::core
