// SPDX-License-Identifier: MIT
// strider-tick-floor: the timing floor of this machine for a bounded RT tick. Runs blocks of `--ticks` chunks of
// fixed, deterministic arithmetic (a 55 x 55 matrix-vector product and update, repeated to ~50-65 us: the size and
// the typical time of one walking tick's compute) back to back, as the lockstep simulation runs its ticks, and
// prints per block the chunk's wall-clock and thread-CPU time p50 / p99 / max and how many chunks exceeded
// --limit-us. Every chunk does the same work, so whatever exceeds its p50 is the machine (preemption by other
// processes, the hypervisor's time billed to the thread), not the code: a tick_compute_us maximum of a campaign run
// is only attributable to the controller where it stands out above this floor.
//
//   strider-tick-floor [--ticks 16000] [--blocks 10] [--limit-us 400]
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <vector>

namespace {

double NowUs(clockid_t clock) {
  timespec t{};
  clock_gettime(clock, &t);
  return static_cast<double>(t.tv_sec) * 1e6 + static_cast<double>(t.tv_nsec) * 1e-3;
}

struct Summary {
  double p50, p99, max;
  int over;
};

Summary Summarise(std::vector<double> v, double limit) {
  std::sort(v.begin(), v.end());
  int over = 0;
  for (double d : v) over += d > limit ? 1 : 0;
  return {v[v.size() / 2], v[v.size() * 99 / 100], v.back(), over};
}

}  // namespace

int main(int argc, char** argv) {
  int ticks = 16000;
  int blocks = 10;
  double limit = 400.0;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (std::strcmp(argv[i], "--ticks") == 0) ticks = std::atoi(argv[i + 1]);
    else if (std::strcmp(argv[i], "--blocks") == 0) blocks = std::atoi(argv[i + 1]);
    else if (std::strcmp(argv[i], "--limit-us") == 0) limit = std::atof(argv[i + 1]);
    else {
      std::fprintf(stderr, "usage: strider-tick-floor [--ticks N] [--blocks N] [--limit-us US]\n");
      return 2;
    }
  }
  if (ticks < 100 || blocks < 1) return 2;
  constexpr int n = 55;
  std::vector<double> a(n * n), x(n, 1.0), y(n);
  for (std::size_t i = 0; i < a.size(); ++i) a[i] = 1e-3 * static_cast<double>(i % 17);
  std::vector<double> wall(static_cast<std::size_t>(ticks)), cpu(static_cast<std::size_t>(ticks));
  int blocks_over = 0;
  double checksum = 0.0;
  std::printf("{\"ticks_per_block\": %d, \"limit_us\": %g, \"blocks\": [\n", ticks, limit);
  for (int b = 0; b < blocks; ++b) {
    for (std::size_t k = 0; k < wall.size(); ++k) {
      const double w0 = NowUs(CLOCK_MONOTONIC);
      const double c0 = NowUs(CLOCK_THREAD_CPUTIME_ID);
      for (int r = 0; r < 60; ++r) {
        for (int i = 0; i < n; ++i) {
          double s = 0.0;
          for (int j = 0; j < n; ++j) s += a[static_cast<std::size_t>(i * n + j)] * x[static_cast<std::size_t>(j)];
          y[static_cast<std::size_t>(i)] = s;
        }
        for (int i = 0; i < n; ++i)
          x[static_cast<std::size_t>(i)] = 0.5 * x[static_cast<std::size_t>(i)] + 1e-3 * y[static_cast<std::size_t>(i)];
      }
      checksum += x[0];
      wall[k] = NowUs(CLOCK_MONOTONIC) - w0;
      cpu[k] = NowUs(CLOCK_THREAD_CPUTIME_ID) - c0;
    }
    const Summary w = Summarise(wall, limit);
    const Summary c = Summarise(cpu, limit);
    blocks_over += (w.max > limit) ? 1 : 0;
    std::printf("  {\"wall_us\": {\"p50\": %.1f, \"p99\": %.1f, \"max\": %.1f, \"over\": %d}, "
                "\"cpu_us\": {\"p50\": %.1f, \"p99\": %.1f, \"max\": %.1f, \"over\": %d}}%s\n",
                w.p50, w.p99, w.max, w.over, c.p50, c.p99, c.max, c.over, b + 1 < blocks ? "," : "");
  }
  std::printf("], \"blocks_with_wall_max_over_limit\": %d, \"checksum\": %g}\n", blocks_over, checksum);
  return 0;
}
