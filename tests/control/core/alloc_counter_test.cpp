// SPDX-License-Identifier: MIT
// The allocation counter must see every kind of heap allocation, and only the calling thread's.
#include "firmware/alloc_counter/alloc_counter.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cstdlib>
#include <memory>
#include <thread>
#include <vector>

namespace strider::firmware {

TEST(AllocCounterTest, CountsNewVectorGrowthAndEigenDynamicMatrices) {
  ScopedAllocCount c;
  auto p = std::make_unique<int>(3);
  std::vector<double> v;
  v.push_back(1.0);
  Eigen::MatrixXd m(7, 7);
  m.setZero();
  const auto n = c.Stop();
  EXPECT_GE(n, 3u);
  EXPECT_EQ(*p + static_cast<int>(v.size()) + static_cast<int>(m.rows()), 11);
}

TEST(AllocCounterTest, CountsMallocWhenInterposed) {
  if (!AllocCounter::MallocInterposed()) GTEST_SKIP() << "sanitizer build: malloc belongs to the sanitizer";
  // Through volatile pointers: GCC otherwise elides a malloc/free pair whose result is unused.
  void* (*volatile do_malloc)(std::size_t) = std::malloc;
  void (*volatile do_free)(void*) = std::free;
  ScopedAllocCount c;
  void* p = do_malloc(64);
  const auto n = c.Stop();
  do_free(p);
  EXPECT_EQ(n, 1u);
}

TEST(AllocCounterTest, FixedSizeEigenDoesNotAllocate) {
  ScopedAllocCount c;
  Eigen::Matrix<double, 12, 12> a = Eigen::Matrix<double, 12, 12>::Random();
  Eigen::Matrix<double, 12, 12> b = a * a.transpose() + Eigen::Matrix<double, 12, 12>::Identity();
  Eigen::LLT<Eigen::Matrix<double, 12, 12>> llt(b);
  Eigen::Matrix<double, 12, 1> x = llt.solve(Eigen::Matrix<double, 12, 1>::Ones());
  EXPECT_EQ(c.Stop(), 0u);
  EXPECT_TRUE(x.allFinite());
}

TEST(AllocCounterTest, OtherThreadsAreNotCounted) {
  ScopedAllocCount c;
  std::uint64_t other = 0;
  // Thread creation itself allocates in this thread: count only what happens after it.
  std::thread t([&] {
    AllocCounter::Begin();
    std::vector<int> v(100, 1);
    other = AllocCounter::End();
  });
  const auto before_join = AllocCounter::Count();
  t.join();
  const auto after_join = AllocCounter::Count();
  c.Stop();
  EXPECT_GE(other, 1u);
  EXPECT_EQ(after_join - before_join, 0u);
}

}  // namespace strider::firmware
