#include "core/atomic_file.h"

#include <unistd.h>

#include <system_error>

#include "core/error.h"

namespace habanero::core {

AtomicFile::AtomicFile(std::filesystem::path path) : path_(std::move(path)) {
  tmp_ = path_;
  tmp_ += ".tmp-" + std::to_string(::getpid());
  out_.open(tmp_, std::ios::binary | std::ios::trunc);
  if (!out_) throw UsageError("cannot write '" + path_.string() + "': cannot create file");
}

AtomicFile::~AtomicFile() {
  if (!committed_) {
    out_.close();
    std::error_code ec;
    std::filesystem::remove(tmp_, ec);
  }
}

void AtomicFile::commit() {
  out_.flush();
  const bool ok = static_cast<bool>(out_);
  out_.close();
  if (!ok) throw UsageError("cannot write '" + path_.string() + "': I/O error");
  std::error_code ec;
  std::filesystem::rename(tmp_, path_, ec);
  if (ec) throw UsageError("cannot write '" + path_.string() + "': " + ec.message());
  committed_ = true;
}

}  // namespace habanero::core
