# Google Benchmark programs: each prints ratios against a
# baseline measured in the same run. Not tests: no thresholds, run by scripts/run-benchmarks.sh.
# The hexapod's control and identification study (a plain program, run by
# scripts/run-palida-control.sh; independent of Google Benchmark).
add_executable(palida_control_study palida_control_study.cpp)
target_link_libraries(palida_control_study PRIVATE flexplan::planning flexplan::kind_gough_stewart flexplan_warnings)

find_package(benchmark CONFIG)
if(NOT benchmark_FOUND)
  message(STATUS "Google Benchmark not found: the bench/ programs are not built")
  return()
endif()

add_executable(seed_benchmark seed_benchmark.cpp simulation_accuracy.cpp)
target_link_libraries(seed_benchmark PRIVATE flexplan::planning flexplan::kind_planar_flexible_chain benchmark::benchmark fmt::fmt flexplan_warnings)
target_compile_definitions(seed_benchmark PRIVATE
  FLEXPLAN_BENCH_SEED_PROBLEM="${PROJECT_SOURCE_DIR}/problems/yue2002-frm3.yaml")

# Our RNEA against Orocos KDL's ChainIdSolver_RNE on the same chain and states.
find_package(orocos_kdl CONFIG)
if(orocos_kdl_FOUND AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/serial_chain_benchmark.cpp)
  add_executable(serial_chain_benchmark serial_chain_benchmark.cpp)
  target_include_directories(serial_chain_benchmark SYSTEM PRIVATE ${orocos_kdl_INCLUDE_DIRS})
  target_link_libraries(serial_chain_benchmark PRIVATE flexplan::dynamics ${orocos_kdl_LIBRARIES}
    benchmark::benchmark flexplan_warnings)
endif()

# The serial chain's planning problem: exact gradients against finite differences, per value.
add_executable(serial_chain_gradient_benchmark serial_chain_gradient_benchmark.cpp)
target_link_libraries(serial_chain_gradient_benchmark PRIVATE flexplan::planning benchmark::benchmark flexplan_warnings)
target_compile_definitions(serial_chain_gradient_benchmark PRIVATE
  FLEXPLAN_BENCH_PUMA_PROBLEM="${PROJECT_SOURCE_DIR}/problems/puma-point-to-point.yaml")

# The hexapod's inverse dynamics: recursive 19-body form vs the regressor form, allocations.
add_executable(gough_stewart_benchmark gough_stewart_benchmark.cpp)
target_link_libraries(gough_stewart_benchmark PRIVATE flexplan::dynamics flexplan::test_support benchmark::benchmark flexplan_warnings)
# Our GA against pagmo's algorithms (CEC 2006 and the flagship case), when built with pagmo.
if(FLEXPLAN_HAVE_PAGMO)
  add_executable(ga_vs_pagmo_benchmark ga_vs_pagmo_benchmark.cpp)
  target_link_libraries(ga_vs_pagmo_benchmark PRIVATE flexplan::planning Pagmo::pagmo fmt::fmt flexplan_warnings)
  target_compile_definitions(ga_vs_pagmo_benchmark PRIVATE
    FLEXPLAN_BENCH_SEED_PROBLEM="${PROJECT_SOURCE_DIR}/problems/yue2002-frm3.yaml")
endif()
