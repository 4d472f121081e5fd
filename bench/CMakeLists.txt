# Google Benchmark programs (DESIGN.md, "Performance stance"): each prints ratios against a
# baseline measured in the same run. Not tests: no thresholds, run by scripts/run-benchmarks.sh.
find_package(benchmark CONFIG)
if(NOT benchmark_FOUND)
  message(STATUS "Google Benchmark not found: the bench/ programs are not built")
  return()
endif()

add_executable(seed_benchmark seed_benchmark.cpp)
target_link_libraries(seed_benchmark PRIVATE flexplan::planning benchmark::benchmark fmt::fmt flexplan_warnings)
target_compile_definitions(seed_benchmark PRIVATE
  FLEXPLAN_BENCH_SEED_PROBLEM="${PROJECT_SOURCE_DIR}/problems/yue2002-frm3.yaml")
