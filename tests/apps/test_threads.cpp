// The parallel runs of evaluate and design (apps/threads.h): a thread the system refuses does not
// abort the program; the threads that started do all the work.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <atomic>
#include <system_error>
#include <thread>

#include "apps/threads.h"
#include "core/error.h"

namespace {

using habanero::app::run_on_threads;
using ::testing::HasSubstr;

TEST(Threads, ARefusedThreadLeavesTheWorkToTheThreadsThatStarted) {
  std::atomic<int> next{0}, done{0};
  const auto work = [&] {
    while (next.fetch_add(1) < 1000) ++done;
  };
  int started = 0;
  // The system gives two threads, then refuses (what std::thread throws when clone fails).
  const habanero::app::ThreadStarter starter = [&](const std::function<void()>& w) {
    if (started == 2) {
      throw std::system_error(std::make_error_code(std::errc::resource_unavailable_try_again));
    }
    ++started;
    return std::thread(w);
  };
  std::string problem;
  EXPECT_EQ(run_on_threads(1024, work, &problem, starter), 3);
  EXPECT_EQ(done.load(), 1000);
  EXPECT_THAT(problem, HasSubstr("-j 1024: the system refused to start thread 4"));
  EXPECT_THAT(problem, HasSubstr("running on 3 threads"));
}

TEST(Threads, AllThreadsRunWhenTheSystemGivesThem) {
  std::atomic<int> ran{0};
  std::string problem;
  EXPECT_EQ(run_on_threads(4, [&] { ++ran; }, &problem), 4);
  EXPECT_EQ(ran.load(), 4);
  EXPECT_TRUE(problem.empty());
  EXPECT_EQ(run_on_threads(1, [&] { ++ran; }, &problem), 1);
  EXPECT_EQ(ran.load(), 5);
}

TEST(Threads, JobsOutsideOneTo256AreRefused) {
  EXPECT_NO_THROW(habanero::app::check_jobs(1));
  EXPECT_NO_THROW(habanero::app::check_jobs(256));
  for (int jobs : {0, -1, 257, 1024}) {
    try {
      habanero::app::check_jobs(jobs);
      ADD_FAILURE() << jobs;
    } catch (const habanero::core::UsageError& e) {
      EXPECT_THAT(e.what(), HasSubstr("-j " + std::to_string(jobs) +
                                      ": parallel runs must be 1 .. 256"));
    }
  }
}

}  // namespace
