// Unit tests of server/worker_pool: a full queue refuses, everything accepted
// runs, and jobs whose deadline passed in the queue are answered, not run.
// Concurrency tests (threads hand work to the pool): run under TSan too.
#include "server/worker_pool.h"

#include <atomic>

#include "absl/synchronization/notification.h"
#include "absl/time/clock.h"
#include "gtest/gtest.h"

namespace dpnav::server {
namespace {

TEST(WorkerPool, RefusesWhenFullAndRunsEverythingAccepted) {
  WorkerPool pool("test", 1, 2);
  absl::Notification release, started;
  std::atomic<int> ran{0};
  ASSERT_TRUE(pool.Submit({absl::InfiniteFuture(),
                           [&] {
                             started.Notify();
                             release.WaitForNotification();
                             ++ran;
                           },
                           nullptr})
                  .ok());
  started.WaitForNotification();
  EXPECT_TRUE(pool.Submit({absl::InfiniteFuture(), [&] { ++ran; }, nullptr}).ok());
  EXPECT_TRUE(pool.Submit({absl::InfiniteFuture(), [&] { ++ran; }, nullptr}).ok());
  const absl::Status full = pool.Submit({absl::InfiniteFuture(), [&] { ++ran; }, nullptr});
  EXPECT_TRUE(absl::IsResourceExhausted(full)) << full;
  EXPECT_EQ(pool.GetStats().queued, 2u);
  EXPECT_EQ(pool.GetStats().busy, 1);
  EXPECT_EQ(pool.GetStats().rejected, 1u);
  release.Notify();
  pool.Shutdown();
  EXPECT_EQ(ran.load(), 3);
  EXPECT_TRUE(absl::IsUnavailable(pool.Submit({absl::InfiniteFuture(), [] {}, nullptr})));
}

TEST(WorkerPool, ExpiredJobsAreAnsweredNotRun) {
  WorkerPool pool("test", 1, 4);
  absl::Notification release, started;
  std::atomic<int> ran{0}, expired{0};
  ASSERT_TRUE(pool.Submit({absl::InfiniteFuture(),
                           [&] {
                             started.Notify();
                             release.WaitForNotification();
                           },
                           nullptr})
                  .ok());
  started.WaitForNotification();
  ASSERT_TRUE(
      pool.Submit({absl::Now() + absl::Milliseconds(1), [&] { ++ran; }, [&] { ++expired; }}).ok());
  absl::SleepFor(absl::Milliseconds(5));  // Let the queued job's deadline pass.
  release.Notify();
  pool.Shutdown();
  EXPECT_EQ(ran.load(), 0);
  EXPECT_EQ(expired.load(), 1);
  EXPECT_EQ(pool.GetStats().expired, 1u);
}

}  // namespace
}  // namespace dpnav::server
