#include "core/atomic_file.h"

#include <sstream>

#include <dirent.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <system_error>

#include "core/error.h"

namespace habanero::core {

namespace {

// Paths of live temporaries, for the signal handlers: a fixed table of malloc'ed strings
// written with atomic exchanges, read without locks (unlink is async-signal-safe).
constexpr int kSlots = 256;
std::atomic<char*> g_live[kSlots];

int register_temporary(const std::filesystem::path& p) {
  char* copy = ::strdup(p.c_str());
  if (copy == nullptr) return -1;
  for (int i = 0; i < kSlots; ++i) {
    char* expected = nullptr;
    if (g_live[i].compare_exchange_strong(expected, copy)) return i;
  }
  std::free(copy);
  return -1;  // more than kSlots at once: still removed by the destructor, not on a signal
}

void unregister_temporary(int slot) {
  if (slot < 0) return;
  std::free(g_live[slot].exchange(nullptr));
}

// Staging folders, likewise.
constexpr int kFolderSlots = 16;
std::atomic<char*> g_folders[kFolderSlots];

// Devices and open files (/dev/stdout -> /proc/self/fd/1 -> the shell's file): written
// directly, never replaced, even when their links end at a regular file.
bool names_device_or_open_file(const std::filesystem::path& path) {
  const std::string s = path.lexically_normal().string();
  return s.starts_with("/dev/") || s.starts_with("/proc/");
}

bool is_device_or_fifo(const std::filesystem::path& p) {
  struct stat st {};
  if (::stat(p.c_str(), &st) != 0) return false;
  return S_ISCHR(st.st_mode) || S_ISFIFO(st.st_mode);
}

std::string quoted(const std::filesystem::path& p) { return "'" + p.string() + "'"; }

std::string errno_text() { return errno != 0 ? std::strerror(errno) : "I/O error"; }

extern "C" void on_fatal_signal(int sig) {
  remove_live_temporaries();
  std::signal(sig, SIG_DFL);
  std::raise(sig);
}

}  // namespace

std::filesystem::path output_target(const std::filesystem::path& path) {
  std::filesystem::path p = path;
  if (names_device_or_open_file(p)) return p;
  for (int hops = 0; hops < 40; ++hops) {
    std::error_code ec;
    if (!std::filesystem::is_symlink(std::filesystem::symlink_status(p, ec))) return p;
    const auto link = std::filesystem::read_symlink(p, ec);
    if (ec) return p;
    p = link.is_absolute() ? link : p.parent_path() / link;
  }
  return p;  // a loop: opening it will fail with a message
}

std::string output_file_problem(const std::filesystem::path& path) {
  if (path.empty()) return "empty output path";
  const auto target = output_target(path);
  std::error_code ec;
  const auto status = std::filesystem::status(target, ec);
  if (std::filesystem::is_directory(status)) return quoted(path) + " is a folder";
  if (std::filesystem::exists(status)) {
    if (std::filesystem::is_character_file(status) || std::filesystem::is_fifo(status)) {
      if (std::filesystem::is_character_file(status)) {
        const int fd = ::open(target.c_str(), O_WRONLY | O_NONBLOCK);
        if (fd < 0) return "cannot write " + quoted(path) + ": " + errno_text();
        ::close(fd);
      }
      return "";
    }
    if (!std::filesystem::is_regular_file(status)) {
      return quoted(path) + " exists and is not a regular file, a character device or a FIFO: "
             "refusing to replace it";
    }
  } else if (names_device_or_open_file(path)) {
    return "cannot write " + quoted(path) + ": no such device or file";
  }
  const auto parent = target.has_parent_path() ? target.parent_path() : ".";
  if (!std::filesystem::is_directory(parent, ec)) {
    return "cannot write " + quoted(path) + ": folder " + quoted(parent) + " does not exist";
  }
  auto probe = target;
  probe += ".tmp-" + std::to_string(::getpid());
  const int fd = ::open(probe.c_str(), O_WRONLY | O_CREAT | O_EXCL, 0644);
  if (fd < 0) {
    if (errno == EEXIST) return "";  // our own live temporary: the folder takes files
    return "cannot write " + quoted(path) + ": cannot create files in folder " + quoted(parent) +
           ": " + errno_text();
  }
  ::close(fd);
  ::unlink(probe.c_str());
  return "";
}

AtomicFile::AtomicFile(std::filesystem::path path) : path_(std::move(path)) {
  target_ = output_target(path_);
  std::error_code ec;
  const auto status = std::filesystem::status(target_, ec);
  if (std::filesystem::exists(status) && !std::filesystem::is_regular_file(status)) {
    if (!is_device_or_fifo(target_)) {
      const std::string problem = output_file_problem(path_);
      throw UsageError(problem.empty() ? "cannot write " + quoted(path_) : problem);
    }
    out_.open(target_, std::ios::binary);  // a device or FIFO: written directly
    if (!out_) throw UsageError("cannot write " + quoted(path_) + ": " + errno_text());
    return;
  }
  tmp_ = target_;
  tmp_ += ".tmp-" + std::to_string(::getpid());
  slot_ = register_temporary(tmp_);
  errno = 0;
  out_.open(tmp_, std::ios::binary | std::ios::trunc);
  if (!out_) {
    const std::string why = errno_text();
    unregister_temporary(slot_);
    slot_ = -1;
    throw UsageError("cannot write " + quoted(path_) + ": cannot create file (" + why + ")");
  }
}

AtomicFile::~AtomicFile() {
  if (!committed_) {
    out_.close();
    if (!tmp_.empty()) {
      std::error_code ec;
      std::filesystem::remove(tmp_, ec);
    }
  }
  unregister_temporary(slot_);
}

void AtomicFile::commit() {
  errno = 0;
  out_.flush();
  const bool ok = static_cast<bool>(out_);
  const std::string why = errno_text();
  out_.close();
  if (!ok || out_.fail()) throw UsageError("cannot write " + quoted(path_) + ": " + why);
  if (tmp_.empty()) {
    committed_ = true;
    return;
  }
  std::error_code ec;
  std::filesystem::rename(tmp_, target_, ec);
  if (ec) throw UsageError("cannot write " + quoted(path_) + ": " + ec.message());
  committed_ = true;
}

LiveTemporary::LiveTemporary(const std::filesystem::path& path)
    : slot_(register_temporary(path)) {}
LiveTemporary::~LiveTemporary() { unregister_temporary(slot_); }

LiveFolder::LiveFolder(const std::filesystem::path& path) {
  char* copy = ::strdup(path.c_str());
  if (copy == nullptr) return;
  for (int i = 0; i < kFolderSlots; ++i) {
    char* expected = nullptr;
    if (g_folders[i].compare_exchange_strong(expected, copy)) {
      slot_ = i;
      return;
    }
  }
  std::free(copy);
}
LiveFolder::~LiveFolder() {
  if (slot_ >= 0) std::free(g_folders[slot_].exchange(nullptr));
}

void remove_live_temporaries() noexcept {
  for (auto& slot : g_live) {
    if (const char* p = slot.load()) ::unlink(p);
  }
  // A staging folder's files, then the folder. opendir is not async-signal-safe in POSIX's
  // list; the process dies right after, so the worst case is a folder left behind.
  for (auto& slot : g_folders) {
    const char* p = slot.load();
    if (p == nullptr) continue;
    const int dir = ::open(p, O_RDONLY | O_DIRECTORY);
    if (dir >= 0) {
      if (DIR* d = ::fdopendir(dir)) {
        while (const dirent* e = ::readdir(d)) {
          if (std::strcmp(e->d_name, ".") != 0 && std::strcmp(e->d_name, "..") != 0) {
            ::unlinkat(dir, e->d_name, 0);
          }
        }
        ::closedir(d);
      } else {
        ::close(dir);
      }
    }
    ::rmdir(p);
  }
}

void remove_temporaries_on_fatal_signals(bool termination) {
  // SIGPIPE: a reader of stdout or stderr went away (`habanero ... | head`).
  for (int sig : {SIGABRT, SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGPIPE}) std::signal(sig, on_fatal_signal);
  if (termination) {
    for (int sig : {SIGINT, SIGTERM, SIGHUP}) std::signal(sig, on_fatal_signal);
  }
}

std::optional<std::string> read_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  std::ostringstream s;
  s << in.rdbuf();
  if (in.bad()) return std::nullopt;
  return s.str();
}

}  // namespace habanero::core
