// SPDX-License-Identifier: MIT
// TripleBuffer: single-threaded semantics, and a writer/reader stress test (run under ThreadSanitizer in
// build-tsan, label `threads`): the reader only ever sees complete values, each new one strictly newer.
#include "control/core/triple_buffer.hpp"

#include <gtest/gtest.h>

#include <array>
#include <atomic>
#include <cstdint>
#include <thread>

namespace strider::core {
namespace {

// A large payload: the sequence number repeated (mixed with the word index) across 4 KiB, so that a read that
// overlaps a write shows up as words from two different values.
struct Payload {
  std::uint64_t seq = 0;
  std::array<std::uint64_t, 512> words{};
  void Fill(std::uint64_t s) {
    seq = s;
    for (std::size_t i = 0; i < words.size(); ++i) words[i] = s * 0x9E3779B97F4A7C15ULL + i;
  }
  // Index of the first word that does not belong to `seq` (words.size() when the value is complete).
  std::size_t FirstTornWord() const {
    for (std::size_t i = 0; i < words.size(); ++i)
      if (words[i] != seq * 0x9E3779B97F4A7C15ULL + i) return i;
    return words.size();
  }
};

TEST(TripleBufferTest, ReaderSeesTheInitialValueUntilSomethingIsPublished) {
  TripleBuffer<int> tb(7);
  EXPECT_FALSE(tb.Update());
  EXPECT_EQ(tb.read(), 7);
}

TEST(TripleBufferTest, UpdateReturnsTrueOncePerPublish) {
  TripleBuffer<int> tb;
  tb.Write(1);
  EXPECT_TRUE(tb.Update());
  EXPECT_EQ(tb.read(), 1);
  EXPECT_FALSE(tb.Update());  // nothing new: the value stays
  EXPECT_EQ(tb.read(), 1);
}

TEST(TripleBufferTest, ReaderGetsTheNewestOfSeveralPublishes) {
  TripleBuffer<int> tb;
  for (int i = 1; i <= 5; ++i) tb.Write(i);
  EXPECT_TRUE(tb.Update());
  EXPECT_EQ(tb.read(), 5);
  EXPECT_FALSE(tb.Update());
}

TEST(TripleBufferTest, WriterNeverHandsOutTheSlotTheReaderHolds) {
  // Whatever the interleaving of publishes and updates, the writer's slot is never the reader's slot: writing into
  // it cannot change what read() returns.
  TripleBuffer<int> tb;
  for (int round = 0; round < 50; ++round) {
    tb.Write(round);
    if (round % 3 == 0) {
      ASSERT_TRUE(tb.Update());
    }
    const int seen = tb.read();
    tb.write_slot() = -1;  // scribble into the writer's slot
    EXPECT_EQ(tb.read(), seen);
    tb.write_slot() = round;
  }
}

TEST(TripleBufferTest, ConcurrentReaderSeesOnlyCompleteMonotonicValues) {
  constexpr std::uint64_t kWrites = 100000;
  TripleBuffer<Payload> tb;
  std::atomic<bool> go{false};
  std::thread writer([&] {
    while (!go.load(std::memory_order_acquire)) std::this_thread::yield();
    for (std::uint64_t s = 1; s <= kWrites; ++s) {
      tb.write_slot().Fill(s);
      tb.Publish();
    }
  });
  std::uint64_t last = 0, fresh_reads = 0, torn = 0, not_newer = 0, polls = 0;
  std::size_t torn_word = 0;
  go.store(true, std::memory_order_release);
  // Terminates: the writer's last Publish() sets the fresh bit, and the next Update() takes the value kWrites.
  while (last != kWrites) {
    ++polls;
    if (!tb.Update()) {
      std::this_thread::yield();
      continue;
    }
    ++fresh_reads;
    const Payload& p = tb.read();
    const std::size_t w = p.FirstTornWord();
    if (w != p.words.size()) {
      ++torn;
      torn_word = w;
    }
    if (p.seq <= last) ++not_newer;
    last = p.seq;
  }
  writer.join();
  EXPECT_EQ(torn, 0U) << "a read mixed two values (first bad word " << torn_word << ")";
  EXPECT_EQ(not_newer, 0U) << "Update() returned true with a value that was not newer";
  EXPECT_GE(fresh_reads, 1U);
  EXPECT_LE(fresh_reads, kWrites);
  EXPECT_FALSE(tb.Update());  // everything consumed
  std::printf("triple buffer: %llu writes, %llu fresh reads (%llu skipped as superseded), %llu polls\n",
              static_cast<unsigned long long>(kWrites), static_cast<unsigned long long>(fresh_reads),
              static_cast<unsigned long long>(kWrites - fresh_reads), static_cast<unsigned long long>(polls));
}

TEST(TripleBufferTest, ConcurrentPingPongDeliversEveryValueWhenTheWriterWaitsForTheReader) {
  // The writer publishes the next value only after the reader acknowledged the previous one: then no value may be
  // lost, and each arrives exactly once and intact.
  constexpr std::uint64_t kRounds = 5000;
  TripleBuffer<Payload> tb;
  std::atomic<std::uint64_t> acked{0};
  std::thread writer([&] {
    for (std::uint64_t s = 1; s <= kRounds; ++s) {
      tb.write_slot().Fill(s);
      tb.Publish();
      while (acked.load(std::memory_order_acquire) != s) std::this_thread::yield();
    }
  });
  std::uint64_t expected = 1, bad = 0;
  while (expected <= kRounds) {
    if (!tb.Update()) {
      std::this_thread::yield();
      continue;
    }
    const Payload& p = tb.read();
    if (p.seq != expected || p.FirstTornWord() != p.words.size()) ++bad;
    acked.store(p.seq, std::memory_order_release);
    expected = p.seq + 1;
  }
  writer.join();
  EXPECT_EQ(bad, 0U);
  EXPECT_EQ(tb.read().seq, kRounds);
}

}  // namespace
}  // namespace strider::core
