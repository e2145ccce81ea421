#include "apps/replay.h"

#include <memory>

#include "apps/recording.h"
#include "apps/simulate.h"
#include "core/atomic_file.h"
#include "core/error.h"

namespace habanero::app {

namespace {

// The trace from steps.csv: its rows after t = 0, first ten columns (the trace's, in the same
// shortest round-trip text), after the provenance lines.
std::string trace_text(const Recording& r, const std::string& path) {
  std::string out = r.header.value("provenance", "");
  out += kTraceHeader;
  out += '\n';
  std::size_t at = r.steps.find('\n');
  if (at == std::string::npos) throw core::UsageError(path + ": steps.csv has no header");
  long line = 1;
  while (++at < r.steps.size()) {
    ++line;
    const std::size_t end = r.steps.find('\n', at);
    if (end == std::string::npos) {
      throw core::UsageError(path + ": steps.csv:" + std::to_string(line) + ": incomplete line");
    }
    const std::string_view row(r.steps.data() + at, end - at);
    std::size_t comma = 0;
    int fields = 0;
    for (std::size_t k = 0; k < row.size() && fields < 10; ++k) {
      if (row[k] == ',') {
        ++fields;
        comma = k;
      }
    }
    if (fields < 10) {
      throw core::UsageError(path + ": steps.csv:" + std::to_string(line) +
                             ": fewer than 12 fields");
    }
    if (!row.starts_with("0,")) out.append(row.substr(0, comma)).push_back('\n');
    at = end;
  }
  return out;
}

}  // namespace

nlohmann::json run_replay(const ReplayOptions& o) {
  // Outputs are opened first, so a path that cannot be written fails before any work.
  std::unique_ptr<core::AtomicFile> trace;
  if (!o.trace_file.empty()) trace = std::make_unique<core::AtomicFile>(o.trace_file);
  const Recording r = read_recording(o.recording);
  if (trace) {
    trace->stream() << trace_text(r, o.recording);
    trace->commit();
  }
  nlohmann::json j;
  for (const char* key : {"mission", "profile", "seed", "robots", "steps", "duration", "score",
                          "cost", "objective", "sense", "model_hash", "version"}) {
    if (r.header.contains(key)) j[key] = r.header[key];
  }
  return j;
}

}  // namespace habanero::app
