#include "apps/threads.h"

#include <system_error>
#include <vector>

#include "core/error.h"

namespace habanero::app {

void check_jobs(int jobs) {
  if (jobs < 1 || jobs > kMaxJobs) {
    const unsigned hardware = std::thread::hardware_concurrency();
    throw core::UsageError("-j " + std::to_string(jobs) + ": parallel runs must be 1 .. " +
                           std::to_string(kMaxJobs) + " (this machine has " +
                           std::to_string(hardware) + " hardware threads)");
  }
}

int run_on_threads(int jobs, const std::function<void()>& work, std::string* problem,
                   const ThreadStarter& start) {
  std::vector<std::thread> threads;
  // Reserved up front: a vector growing after a thread started could fail and leave a joinable
  // thread to std::terminate.
  threads.reserve(static_cast<std::size_t>(jobs > 1 ? jobs - 1 : 0));
  for (int t = 1; t < jobs; ++t) {
    try {
      threads.push_back(start ? start(work) : std::thread(work));
    } catch (const std::system_error& e) {
      if (problem) {
        *problem = "-j " + std::to_string(jobs) + ": the system refused to start thread " +
                   std::to_string(t + 1) + " (" + e.what() + "); running on " +
                   std::to_string(t) + " thread" + (t == 1 ? "" : "s");
      }
      break;
    }
  }
  work();
  for (auto& t : threads) t.join();
  return static_cast<int>(threads.size()) + 1;
}

}  // namespace habanero::app
