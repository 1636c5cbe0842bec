# SPDX-License-Identifier: MIT
# strider-bench: the Google Benchmark binary for the hot paths (names are a contract, ../shared/DESIGN.md §6).
# Each module adds one block: target_sources(strider-bench PRIVATE <module>_bench.cpp) + its link libraries.
add_executable(strider-bench bench_main.cpp)
target_link_libraries(strider-bench PRIVATE strider::warnings strider::test_support benchmark::benchmark)
