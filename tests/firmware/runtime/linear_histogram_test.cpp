// SPDX-License-Identifier: MIT
// LinearHistogram (strider-jitter's 1 us bins): bin edges as cyclictest counts them, nearest-rank percentiles
// against a sorted reference, overflow and negative samples.
#include "firmware/runtime/linear_histogram.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

namespace strider::firmware {
namespace {

TEST(LinearHistogramTest, BinsAreWholeMicrosecondsTruncated) {
  LinearHistogram<10> h;
  h.Add(0.0);
  h.Add(0.999);
  h.Add(1.0);
  h.Add(9.5);
  EXPECT_EQ(h.bin(0), 2U);
  EXPECT_EQ(h.bin(1), 1U);
  EXPECT_EQ(h.bin(9), 1U);
  EXPECT_EQ(h.overflow(), 0U);
  EXPECT_EQ(h.count(), 4U);
  EXPECT_DOUBLE_EQ(h.max(), 9.5);
  EXPECT_DOUBLE_EQ(h.min(), 0.0);
}

TEST(LinearHistogramTest, PercentilesMatchNearestRankOfTheTruncatedSamples) {
  LinearHistogram<5000> h;
  std::mt19937 rng(3);
  std::lognormal_distribution<double> d(4.0, 0.8);  // ~55 us median with a long tail
  std::vector<double> v;
  for (int i = 0; i < 20001; ++i) {
    const double x = d(rng);
    h.Add(x);
    v.push_back(std::floor(x));
  }
  std::sort(v.begin(), v.end());
  for (const double p : {1.0, 50.0, 90.0, 99.0, 99.9}) {
    const auto rank = static_cast<std::size_t>(std::ceil(p / 100.0 * static_cast<double>(v.size())));
    EXPECT_EQ(h.Percentile(p), v[rank - 1]) << "p" << p;
    EXPECT_FALSE(h.PercentileOverflows(p));
  }
  EXPECT_DOUBLE_EQ(h.Percentile(100), h.max());
}

TEST(LinearHistogramTest, SamplesAboveTheRangeOverflowAndPercentilesThereReportTheMax) {
  LinearHistogram<100> h;
  for (int i = 0; i < 98; ++i) h.Add(10.0);
  h.Add(250.0);
  h.Add(7000.0);
  EXPECT_EQ(h.overflow(), 2U);
  EXPECT_EQ(h.Percentile(98), 10.0);
  EXPECT_FALSE(h.PercentileOverflows(98));
  EXPECT_TRUE(h.PercentileOverflows(99));
  EXPECT_EQ(h.Percentile(99), 7000.0);  // only an upper bound
  EXPECT_EQ(h.max(), 7000.0);
}

TEST(LinearHistogramTest, NegativeSamplesCountInBinZeroAndNaNIsIgnored) {
  LinearHistogram<10> h;
  h.Add(-3.0);
  h.Add(std::nan(""));
  EXPECT_EQ(h.count(), 1U);
  EXPECT_EQ(h.negatives(), 1U);
  EXPECT_EQ(h.bin(0), 1U);
  EXPECT_EQ(h.min(), -3.0);
}

TEST(LinearHistogramTest, EmptyHistogramReportsZeros) {
  const LinearHistogram<10> h;
  EXPECT_EQ(h.Percentile(50), 0.0);
  EXPECT_EQ(h.max(), 0.0);
  EXPECT_EQ(h.mean(), 0.0);
}

}  // namespace
}  // namespace strider::firmware
