// SPDX-License-Identifier: MIT
// Fixed-size latency histogram with 1 us bins (cyclictest -h style): exact count/min/max/mean, percentiles to the
// microsecond up to the tracked range, and an overflow count above it. Allocation-free after construction.
#pragma once

#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>

namespace strider::firmware {

/// Histogram of non-negative durations in 1 us bins; bin i holds samples in [i, i + 1) us, as cyclictest counts
/// them (it truncates to whole microseconds). `Bins` bins are tracked; larger samples count as overflow but still
/// set max(). Negative samples count in bin 0 (and in negatives()).
template <std::size_t Bins>
class LinearHistogram {
  static_assert(Bins >= 1, "at least one bin");

 public:
  /// Records one sample [us]. @rt safe
  void Add(double us) noexcept {
    if (std::isnan(us)) return;  // not a duration
    if (count_ == 0 || us < min_) min_ = us;
    if (count_ == 0 || us > max_) max_ = us;
    ++count_;
    sum_ += us;
    if (us < 0.0) {
      ++negatives_;
      us = 0.0;
    }
    const double b = std::floor(us);
    if (b >= static_cast<double>(Bins)) {
      ++overflow_;
    } else {
      ++bins_[static_cast<std::size_t>(b)];
    }
  }

  std::uint64_t count() const noexcept { return count_; }
  std::uint64_t overflow() const noexcept { return overflow_; }
  std::uint64_t negatives() const noexcept { return negatives_; }
  double min() const noexcept { return count_ ? min_ : 0.0; }
  double max() const noexcept { return count_ ? max_ : 0.0; }
  double mean() const noexcept { return count_ ? sum_ / static_cast<double>(count_) : 0.0; }
  std::uint64_t bin(std::size_t i) const noexcept { return i < Bins ? bins_[i] : 0; }
  static constexpr std::size_t bins() noexcept { return Bins; }

  /// Nearest-rank percentile p in [0, 100] [us]: the lower edge of the bin holding the ceil(p/100 n)-th smallest
  /// sample (whole microseconds, as cyclictest reports); max() when that sample overflowed or p >= 100; 0 when
  /// empty.
  double Percentile(double p) const noexcept {
    if (count_ == 0) return 0.0;
    if (p >= 100.0) return max_;
    std::uint64_t target = static_cast<std::uint64_t>(std::ceil(p / 100.0 * static_cast<double>(count_)));
    if (target == 0) target = 1;
    std::uint64_t seen = 0;
    for (std::size_t i = 0; i < Bins; ++i) {
      seen += bins_[i];
      if (seen >= target) return static_cast<double>(i);
    }
    return max_;
  }
  /// True when Percentile(p) fell into the overflow (then it is max(), an upper bound only).
  bool PercentileOverflows(double p) const noexcept {
    if (count_ == 0 || p >= 100.0) return false;
    const auto target = static_cast<std::uint64_t>(std::ceil(p / 100.0 * static_cast<double>(count_)));
    return target > count_ - overflow_;
  }

 private:
  std::uint64_t count_ = 0, overflow_ = 0, negatives_ = 0;
  double sum_ = 0.0, min_ = 0.0, max_ = 0.0;
  std::array<std::uint32_t, Bins> bins_{};
};

}  // namespace strider::firmware
