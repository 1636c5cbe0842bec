// SPDX-License-Identifier: MIT
// SpscRing: single-threaded semantics and producer/consumer stress tests (run under ThreadSanitizer in build-tsan,
// label `threads`): FIFO order, intact items, no loss except counted drops, and an exact drop counter.
#include "control/core/spsc_ring.hpp"

#include <gtest/gtest.h>

#include <array>
#include <atomic>
#include <cstdint>
#include <memory>
#include <thread>
#include <vector>

namespace strider::core {
namespace {

// 128-byte item: the sequence number mixed into every word, so that a torn copy is visible.
struct Item {
  std::uint64_t seq = 0;
  std::array<std::uint64_t, 15> words{};
  static Item Make(std::uint64_t s) {
    Item it;
    it.seq = s;
    for (std::size_t i = 0; i < it.words.size(); ++i) it.words[i] = ~s ^ (i * 0x100000001B3ULL);
    return it;
  }
  bool Intact() const {
    for (std::size_t i = 0; i < words.size(); ++i)
      if (words[i] != (~seq ^ (i * 0x100000001B3ULL))) return false;
    return true;
  }
};

TEST(SpscRingTest, PopsInPushOrderAndReportsEmpty) {
  SpscRing<int, 8> r;
  int out = 0;
  EXPECT_FALSE(r.Pop(&out));
  for (int i = 0; i < 5; ++i) ASSERT_TRUE(r.Push(i));
  EXPECT_EQ(r.size(), 5U);
  for (int i = 0; i < 5; ++i) {
    ASSERT_TRUE(r.Pop(&out));
    EXPECT_EQ(out, i);
  }
  EXPECT_FALSE(r.Pop(&out));
  EXPECT_EQ(r.drops(), 0U);
}

TEST(SpscRingTest, FullRingDropsAndCountsEveryRejectedPush) {
  SpscRing<int, 8> r;
  for (int i = 0; i < 8; ++i) ASSERT_TRUE(r.Push(i));
  for (int i = 0; i < 5; ++i) EXPECT_FALSE(r.Push(100 + i));
  EXPECT_EQ(r.drops(), 5U);
  EXPECT_EQ(r.size(), 8U);
  int out = -1;
  ASSERT_TRUE(r.Pop(&out));
  EXPECT_EQ(out, 0);  // the oldest stays; the dropped ones are the new ones
  EXPECT_TRUE(r.Push(8));
  for (int i = 1; i <= 8; ++i) {
    ASSERT_TRUE(r.Pop(&out));
    EXPECT_EQ(out, i);
  }
  EXPECT_EQ(r.drops(), 5U);
}

TEST(SpscRingTest, IndicesWrapAroundManyTimes) {
  SpscRing<std::uint64_t, 4> r;
  std::uint64_t out = 0;
  for (std::uint64_t i = 0; i < 10000; ++i) {
    ASSERT_TRUE(r.Push(i));
    ASSERT_TRUE(r.Pop(&out));
    ASSERT_EQ(out, i);
  }
  EXPECT_EQ(r.size(), 0U);
}

// Producer pushes 1..n; records which pushes were refused. Consumer pops until the producer is done and the ring is
// empty. Returns the popped sequence numbers.
struct StressResult {
  std::vector<std::uint64_t> popped;
  std::vector<std::uint64_t> refused;
  std::uint64_t broken = 0;
  std::uint64_t drops = 0;
  std::uint64_t retries = 0;  // refused Push() calls
};

// retry = true: the producer retries a refused push (yielding) until it goes in, so nothing may be lost and every
// refusal is still a counted drop.
template <std::size_t Cap>
StressResult RunStress(std::uint64_t n, int consumer_work, bool retry) {
  auto ring = std::make_unique<SpscRing<Item, Cap>>();
  StressResult res;
  res.popped.reserve(n);
  res.refused.reserve(n);
  std::atomic<bool> done{false};
  std::thread producer([&] {
    for (std::uint64_t s = 1; s <= n; ++s) {
      while (!ring->Push(Item::Make(s))) {
        ++res.retries;
        if (!retry) {
          res.refused.push_back(s);
          break;
        }
        std::this_thread::yield();
      }
    }
    done.store(true, std::memory_order_release);
  });
  Item it;
  volatile std::uint64_t sink = 0;
  for (;;) {
    if (ring->Pop(&it)) {
      if (!it.Intact()) ++res.broken;
      res.popped.push_back(it.seq);
      for (int k = 0; k < consumer_work; ++k) sink = sink + it.words[static_cast<std::size_t>(k) % it.words.size()];
      continue;
    }
    // `done` is read before the final emptiness check: a push that completed before done=true is visible then.
    if (done.load(std::memory_order_acquire) && ring->size() == 0) break;
    std::this_thread::yield();
  }
  producer.join();
  res.drops = ring->drops();
  return res;
}

void ExpectFifoWithoutLoss(const StressResult& r, std::uint64_t n) {
  EXPECT_EQ(r.broken, 0U) << "torn items";
  EXPECT_EQ(r.drops, r.retries) << "drop counter differs from the refused pushes";
  EXPECT_EQ(r.popped.size() + r.refused.size(), n) << "items lost beyond the counted drops";
  // Popped = pushed minus refused, in order: merge the two sorted lists back into 1..n.
  std::size_t ip = 0, ir = 0;
  std::uint64_t mismatches = 0;
  for (std::uint64_t s = 1; s <= n; ++s) {
    if (ip < r.popped.size() && r.popped[ip] == s) {
      ++ip;
    } else if (ir < r.refused.size() && r.refused[ir] == s) {
      ++ir;
    } else {
      ++mismatches;
    }
  }
  EXPECT_EQ(mismatches, 0U) << "popped items out of FIFO order, duplicated, or not pushed";
}

TEST(SpscRingTest, ConcurrentRetryingProducerDeliversEveryItemInOrder) {
  constexpr std::uint64_t kN = 200000;
  const StressResult r = RunStress<256>(kN, 0, /*retry=*/true);
  ExpectFifoWithoutLoss(r, kN);
  EXPECT_TRUE(r.refused.empty());
  EXPECT_EQ(r.popped.size(), kN);
  std::printf("spsc retrying producer: %zu popped, %llu refused pushes retried\n", r.popped.size(),
              static_cast<unsigned long long>(r.drops));
}

TEST(SpscRingTest, ConcurrentDroppingProducerLosesOnlyCountedDrops) {
  constexpr std::uint64_t kN = 100000;
  const StressResult r = RunStress<16>(kN, 200, /*retry=*/false);
  ExpectFifoWithoutLoss(r, kN);
  std::printf("spsc dropping producer, slow consumer: %zu popped, %llu dropped\n", r.popped.size(),
              static_cast<unsigned long long>(r.drops));
}

TEST(SpscRingTest, ConcurrentDropCountIsExactWhileTheConsumerIsHeld) {
  // The consumer thread waits (on an atomic, not a timer) until the producer has pushed capacity + 37 items into
  // the unread ring: exactly 37 must be dropped, then the consumer drains the first `capacity` in order.
  constexpr std::size_t kCap = 64;
  constexpr std::uint64_t kExtra = 37;
  SpscRing<Item, kCap> ring;
  std::atomic<bool> pushed{false};
  std::vector<std::uint64_t> popped;
  popped.reserve(kCap);
  std::uint64_t broken = 0;
  std::thread consumer([&] {
    while (!pushed.load(std::memory_order_acquire)) std::this_thread::yield();
    Item it;
    while (ring.Pop(&it)) {
      if (!it.Intact()) ++broken;
      popped.push_back(it.seq);
    }
  });
  std::uint64_t refused = 0;
  for (std::uint64_t s = 1; s <= kCap + kExtra; ++s)
    if (!ring.Push(Item::Make(s))) ++refused;
  pushed.store(true, std::memory_order_release);
  consumer.join();
  EXPECT_EQ(refused, kExtra);
  EXPECT_EQ(ring.drops(), kExtra);
  ASSERT_EQ(popped.size(), kCap);
  for (std::size_t i = 0; i < kCap; ++i) EXPECT_EQ(popped[i], i + 1);
  EXPECT_EQ(broken, 0U);
}

}  // namespace
}  // namespace strider::core
