// RunJobs: every job once, outcomes in job order, one on_done at a time, and
// no new job after a failure when asked.
#include "wristcompass/internal/job_pool.h"

#include <gtest/gtest.h>

#include <atomic>
#include <set>
#include <thread>

namespace wc {
namespace {

TEST(RunJobs, EveryJobOnceOutcomesInJobOrder) {
  std::vector<std::atomic<int>> calls(50);
  JobPoolOptions pool;
  pool.threads = 4;
  const std::vector<JobOutcome> out = RunJobs(50, pool, [&](size_t k, std::string* error) {
    ++calls[k];
    if (k % 7 == 3) return (*error = "job " + std::to_string(k), false);
    return true;
  });
  ASSERT_EQ(out.size(), 50u);
  for (size_t k = 0; k < 50; ++k) {
    EXPECT_EQ(calls[k], 1);
    EXPECT_TRUE(out[k].ran);
    EXPECT_EQ(out[k].ok, k % 7 != 3);
    EXPECT_EQ(out[k].error, out[k].ok ? "" : "job " + std::to_string(k));
  }
  ASSERT_NE(FirstFailure(out), nullptr);
  EXPECT_EQ(FirstFailure(out)->error, "job 3");
}

TEST(RunJobs, OnDoneOneAtATimeCountingTheFinished) {
  std::atomic<int> inside{0};
  std::set<size_t> seen, counts;
  JobPoolOptions pool;
  pool.threads = 3;
  pool.on_done = [&](size_t k, const JobOutcome& o, size_t finished) {
    EXPECT_EQ(++inside, 1);
    EXPECT_TRUE(o.ok);
    seen.insert(k);
    counts.insert(finished);
    std::this_thread::yield();
    --inside;
  };
  const std::vector<JobOutcome> out = RunJobs(20, pool, [](size_t, std::string*) { return true; });
  EXPECT_EQ(seen.size(), 20u);
  EXPECT_EQ(counts.size(), 20u);
  EXPECT_EQ(*counts.rbegin(), 20u);
  EXPECT_EQ(FirstFailure(out), nullptr);
}

TEST(RunJobs, StopOnErrorStartsNoJobAfterAFailure) {
  JobPoolOptions pool;
  pool.stop_on_error = true;
  const std::vector<JobOutcome> out = RunJobs(5, pool, [](size_t k, std::string* error) {
    return k == 1 ? (*error = "bad", false) : true;
  });
  EXPECT_TRUE(out[0].ok);
  EXPECT_FALSE(out[1].ok);
  for (size_t k = 2; k < 5; ++k) EXPECT_FALSE(out[k].ran);
  EXPECT_EQ(FirstFailure(out), &out[1]);
}

TEST(RunJobs, ThreadsAtMostTheJobsAndZeroMeansTheCores) {
  EXPECT_EQ(JobThreads(3, 8), 3);
  EXPECT_EQ(JobThreads(0, 8), 1);
  EXPECT_EQ(JobThreads(10, 2), 2);
  EXPECT_GE(JobThreads(1000, 0), 1);
  EXPECT_TRUE(RunJobs(0, JobPoolOptions(), [](size_t, std::string*) { return false; }).empty());
}

}  // namespace
}  // namespace wc
