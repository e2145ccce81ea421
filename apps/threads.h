#pragma once
// The parallel runs of `evaluate -j N` and `design -j N`: the calling thread and N - 1 more, each
// taking work from a shared counter, so fewer threads do the same work and give the same results
// (only the wall time changes).
#include <functional>
#include <string>
#include <thread>

namespace habanero::app {

/// The most parallel runs -j accepts. Each run is a whole simulation on its own thread; beyond a
/// few per hardware thread they only compete for the cores, and a thousand would exhaust the
/// system's threads or address space.
inline constexpr int kMaxJobs = 256;

/// Throws UsageError "-j N: ..." unless 1 <= jobs <= kMaxJobs.
void check_jobs(int jobs);

/// Starts a thread running `work`; throws std::system_error when the system refuses (what
/// std::thread does). Replaceable for tests.
using ThreadStarter = std::function<std::thread(const std::function<void()>& work)>;

/// Runs `work` on the calling thread and on up to jobs - 1 new threads, and joins them all. When
/// the system refuses a thread (std::system_error: no more threads or no memory for its stack),
/// no further thread is started, the ones that started and the calling thread do all the work,
/// and `*problem` (if given) says so. Returns the number of threads that ran `work`. `work`
/// must not throw.
int run_on_threads(int jobs, const std::function<void()>& work, std::string* problem = nullptr,
                   const ThreadStarter& start = {});

}  // namespace habanero::app
