#include "core/parallel_for.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <mutex>
#include <set>
#include <stdexcept>
#include <thread>
#include <vector>

namespace assistopt::core {
namespace {

TEST(ParallelFor, RunsEveryIndexExactlyOnceOnAtMostTheGivenThreads) {
  for (int threads : {1, 2, 5}) {
    std::vector<std::atomic<int>> hits(97);
    std::mutex m;
    std::set<int> workers;
    ParallelFor(97, threads, [&](int i, int w) {
      ++hits[i];
      const std::lock_guard<std::mutex> lock(m);
      workers.insert(w);
    });
    for (int i = 0; i < 97; ++i) EXPECT_EQ(hits[i].load(), 1) << i;
    EXPECT_LE(static_cast<int>(workers.size()), threads);
    EXPECT_GE(*workers.begin(), 0);
    EXPECT_LT(*workers.rbegin(), threads);
  }
  int calls = 0;
  ParallelFor(0, 4, [&](int, int) { ++calls; });
  ParallelFor(3, 0, [&](int, int) { ++calls; });  // no threads asked for: the caller's
  EXPECT_EQ(calls, 3);
}

TEST(ParallelFor, RethrowsTheFirstErrorAfterEveryThreadStopsAndStopsHandingOutWork) {
  // Items take 200 us, so running all 2000 would take 0.4 s on the other thread: far longer
  // than the throw takes to reach the pool, even on a loaded machine.
  std::atomic<int> ran{0};
  EXPECT_THROW(ParallelFor(2000, 2,
                           [&](int i, int) {
                             ++ran;
                             if (i == 3) throw std::runtime_error("item 3 failed");
                             std::this_thread::sleep_for(std::chrono::microseconds(200));
                           }),
               std::runtime_error);
  EXPECT_LT(ran.load(), 2000);  // the hand-out stopped
}

}  // namespace
}  // namespace assistopt::core
