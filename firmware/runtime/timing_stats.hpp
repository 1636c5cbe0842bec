// SPDX-License-Identifier: MIT
// Allocation-free timing statistics: exact count/max/mean and percentiles from a log-spaced histogram (0.5 %
// relative bin width), so an RT thread can record every tick of an arbitrarily long run.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>

namespace strider::firmware {

class TimingStats {
 public:
  /// Records one sample [any unit; the histogram covers 1e-3 .. 1e7 of it]. @rt safe
  void Add(double x) noexcept {
    if (!(x >= 0.0)) x = 0.0;
    ++count_;
    sum_ += x;
    if (x > max_) max_ = x;
    ++bins_[Bin(x)];
  }
  std::uint64_t count() const noexcept { return count_; }
  double max() const noexcept { return max_; }
  double mean() const noexcept { return count_ ? sum_ / static_cast<double>(count_) : 0.0; }
  /// Percentile p in [0, 100] (bin centre; max() for p = 100). 0 when empty.
  double Percentile(double p) const noexcept {
    if (count_ == 0) return 0.0;
    if (p >= 100.0) return max_;
    const auto target = static_cast<std::uint64_t>(std::ceil(p / 100.0 * static_cast<double>(count_)));
    std::uint64_t seen = 0;
    for (std::size_t i = 0; i < bins_.size(); ++i) {
      seen += bins_[i];
      if (seen >= target && seen > 0) {
        const double centre = i == 0 ? 0.0 : kLo * std::pow(kRatio, static_cast<double>(i) - 0.5);
        return centre < max_ ? centre : max_;
      }
    }
    return max_;
  }
  void Clear() noexcept { *this = TimingStats{}; }

 private:
  static constexpr double kLo = 1e-3;
  static constexpr double kRatio = 1.01;
  static constexpr std::size_t kBins = 2400;  // 1e-3 * 1.01^2400 ~ 2e7
  static std::size_t Bin(double x) noexcept {
    if (x < kLo) return 0;
    const double b = std::log(x / kLo) / std::log(kRatio) + 1.0;
    return b >= static_cast<double>(kBins - 1) ? kBins - 1 : static_cast<std::size_t>(b);
  }
  std::uint64_t count_ = 0;
  double sum_ = 0.0;
  double max_ = 0.0;
  std::array<std::uint32_t, kBins> bins_{};
};

}  // namespace strider::firmware
