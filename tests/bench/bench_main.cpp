// SPDX-License-Identifier: MIT
// strider-bench entry point; the benchmarks live in the <module>_bench.cpp files next to it.
#include <benchmark/benchmark.h>

BENCHMARK_MAIN();
