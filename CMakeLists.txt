cmake_minimum_required(VERSION 3.22)
project(flexplan VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(FLEXPLAN_BUILD_TESTS "Build the GoogleTest suite" ON)
option(FLEXPLAN_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
find_package(PkgConfig REQUIRED)

find_package(Eigen3 3.3 REQUIRED CONFIG)
find_package(SUNDIALS 6 REQUIRED CONFIG COMPONENTS cvodes nvecserial sunmatrixdense sunlinsoldense)
find_package(yaml-cpp REQUIRED CONFIG)
find_package(fmt REQUIRED CONFIG)
find_package(nlohmann_json REQUIRED CONFIG)
find_package(CLI11 REQUIRED CONFIG)
find_package(NLopt REQUIRED CONFIG)
find_package(Threads REQUIRED)
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)

# Warnings on for our own targets only (no -Werror: GCC 12 -O3 emits false positives).
add_library(flexplan_warnings INTERFACE)
target_compile_options(flexplan_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor)

include(cmake/flexplan_library.cmake)

configure_file(cmake/version.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/flexplan/version.hpp @ONLY)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/generated/flexplan/version.hpp DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/flexplan/flexplan)
add_library(flexplan_version INTERFACE)
add_library(flexplan::version ALIAS flexplan_version)
set_target_properties(flexplan_version PROPERTIES EXPORT_NAME version)
target_include_directories(flexplan_version INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}/generated>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/flexplan>)
set_property(GLOBAL APPEND PROPERTY FLEXPLAN_LIBRARIES flexplan_version)

# The layers, bottom up; docs/architecture.md draws this graph. Each links only what it
# includes, so an include that goes up (or sideways into another robot kind) does not compile.
#
# Robot models: Eigen only, one library per model.
foreach(model flexible_chain differential_drive serial_chain gough_stewart h4)
  flexplan_library(dynamics_${model} DIR dynamics/${model} PUBLIC Eigen3::Eigen)
endforeach()
flexplan_library(dynamics_hybrid_serial_parallel DIR dynamics/hybrid_serial_parallel
  PUBLIC flexplan::dynamics_serial_chain flexplan::dynamics_gough_stewart)
flexplan_group(dynamics flexplan::dynamics_flexible_chain flexplan::dynamics_differential_drive
  flexplan::dynamics_serial_chain flexplan::dynamics_gough_stewart flexplan::dynamics_h4
  flexplan::dynamics_hybrid_serial_parallel)

# ODE integration: SUNDIALS stays private (no SUNDIALS header in ours).
flexplan_library(integrators DIR integrators PUBLIC Eigen3::Eigen
  PRIVATE SUNDIALS::cvodes SUNDIALS::nvecserial SUNDIALS::sunmatrixdense SUNDIALS::sunlinsoldense)

# Planning, generic: the NLP contract, trajectories, terms, solver back-ends, the document
# model, output formats, and the robot-kind contract.
flexplan_library(nlp DIR planning/nlp PUBLIC Eigen3::Eigen PRIVATE fmt::fmt Threads::Threads)
flexplan_library(trajectory DIR planning/trajectory PUBLIC Eigen3::Eigen)
flexplan_library(terms DIR planning/terms PUBLIC flexplan::nlp flexplan::trajectory)
flexplan_library(solvers DIR planning/solvers PUBLIC flexplan::nlp
  PRIVATE fmt::fmt NLopt::nlopt PkgConfig::IPOPT Threads::Threads)
flexplan_library(spec DIR planning/spec PUBLIC flexplan::nlp yaml-cpp)
flexplan_library(output DIR planning/output PUBLIC Eigen3::Eigen PRIVATE fmt::fmt)
flexplan_library(kinds DIR planning/kinds
  PUBLIC flexplan::spec flexplan::terms flexplan::output flexplan::integrators PRIVATE fmt::fmt Threads::Threads)

# One library per robot kind (planning/robots/<kind>/), and the DH-chain section two kinds share.
flexplan_library(dh_chain DIR planning/robots/dh_chain
  PUBLIC flexplan::spec flexplan::dynamics_serial_chain PRIVATE flexplan::terms flexplan::trajectory)
set(flexplan_kind_deps flexplan::kinds flexplan::terms flexplan::trajectory flexplan::integrators)
flexplan_library(kind_planar_flexible_chain DIR planning/robots/planar_flexible_chain
  PUBLIC ${flexplan_kind_deps} flexplan::dynamics_flexible_chain PRIVATE fmt::fmt)
flexplan_library(kind_differential_drive DIR planning/robots/differential_drive
  PUBLIC ${flexplan_kind_deps} flexplan::dynamics_differential_drive PRIVATE fmt::fmt)
flexplan_library(kind_serial_chain DIR planning/robots/serial_chain
  PUBLIC ${flexplan_kind_deps} flexplan::dh_chain PRIVATE fmt::fmt)
flexplan_library(kind_gough_stewart DIR planning/robots/gough_stewart
  PUBLIC ${flexplan_kind_deps} flexplan::dynamics_gough_stewart PRIVATE fmt::fmt)
flexplan_library(kind_h4 DIR planning/robots/h4
  PUBLIC ${flexplan_kind_deps} flexplan::dynamics_h4 PRIVATE fmt::fmt)
flexplan_library(kind_hybrid_serial_parallel DIR planning/robots/hybrid_serial_parallel
  PUBLIC ${flexplan_kind_deps} flexplan::dh_chain flexplan::dynamics_hybrid_serial_parallel
  PRIVATE fmt::fmt nlohmann_json::nlohmann_json)
set(flexplan_kinds kind_planar_flexible_chain kind_differential_drive kind_serial_chain
  kind_gough_stewart kind_h4 kind_hybrid_serial_parallel)
list(TRANSFORM flexplan_kinds PREPEND flexplan:: OUTPUT_VARIABLE flexplan_kind_targets)

# The kind registry: links every kind privately, so code above it reaches kinds only through it.
flexplan_library(robots DIR planning/robots PUBLIC flexplan::kinds
  PRIVATE ${flexplan_kind_targets} flexplan::solvers)

# Problem files, --set, run folders; then the studies (compare, sweep) on top.
flexplan_library(io DIR planning/io PUBLIC flexplan::kinds flexplan::robots flexplan::solvers
  PRIVATE flexplan::version fmt::fmt nlohmann_json::nlohmann_json yaml-cpp)
flexplan_library(studies DIR planning/studies PUBLIC flexplan::io
  PRIVATE flexplan::version fmt::fmt nlohmann_json::nlohmann_json Threads::Threads)
flexplan_group(planning flexplan::studies flexplan::io flexplan::robots flexplan::solvers)

# Optional components, on by default when their libraries are found; flexplan builds without them.
option(FLEXPLAN_WITH_PAGMO "pagmo2's optimizers as pagmo:<algorithm> (when pagmo is found)" ON)
set(FLEXPLAN_HAVE_PAGMO OFF)
if(FLEXPLAN_WITH_PAGMO)
  find_package(Pagmo CONFIG QUIET)
  if(TARGET Pagmo::pagmo)
    set(FLEXPLAN_HAVE_PAGMO ON)
    # Only planning/solvers/pagmo_solver.cpp includes pagmo's (heavy) headers.
    target_link_libraries(flexplan_solvers PRIVATE Pagmo::pagmo)
    target_compile_definitions(flexplan_solvers PRIVATE FLEXPLAN_HAVE_PAGMO=1)
  endif()
endif()
message(STATUS "flexplan: pagmo2 optimizers ${FLEXPLAN_HAVE_PAGMO}")

option(FLEXPLAN_WITH_MPI "MPI-distributed sweep and compare (when MPI is found)" ON)
set(FLEXPLAN_HAVE_MPI OFF)
if(FLEXPLAN_WITH_MPI)
  find_package(MPI COMPONENTS CXX QUIET)
  if(MPI_CXX_FOUND)
    set(FLEXPLAN_HAVE_MPI ON)
  endif()
endif()
message(STATUS "flexplan: MPI ${FLEXPLAN_HAVE_MPI}")

# The command: its verbs as the library flexplan_cli (apps/, so that tests/apps/ can test them
# one by one) and the program, apps/flexplan.cpp, its main().
# MPI first: Ipopt's sequential MUMPS exports dummy MPI_Comm_rank / MPI_Init / MPI_Finalize, and
# the library named first on the link line is the one whose symbols the loader binds.
set(flexplan_mpi_target)
if(FLEXPLAN_HAVE_MPI)
  set(flexplan_mpi_target MPI::MPI_CXX)
endif()
flexplan_library(cli DIR apps INTERNAL EXCLUDE flexplan.cpp
  PUBLIC flexplan::planning CLI11::CLI11 ${flexplan_mpi_target}
  PRIVATE flexplan::version fmt::fmt nlohmann_json::nlohmann_json)
if(FLEXPLAN_HAVE_MPI)
  target_compile_definitions(flexplan_cli PRIVATE FLEXPLAN_HAVE_MPI=1)
endif()
# The command finds named problems next to itself when installed, or in the source tree when built.
target_compile_definitions(flexplan_cli PRIVATE
  FLEXPLAN_SOURCE_PROBLEMS="${CMAKE_CURRENT_SOURCE_DIR}/problems"
  FLEXPLAN_INSTALLED_PROBLEMS="${CMAKE_INSTALL_FULL_DATADIR}/flexplan/problems")
add_executable(flexplan apps/flexplan.cpp)
target_link_libraries(flexplan PRIVATE ${flexplan_mpi_target} flexplan::cli flexplan::version fmt::fmt flexplan_warnings)
if(FLEXPLAN_HAVE_MPI)
  target_compile_definitions(flexplan PRIVATE FLEXPLAN_HAVE_MPI=1)
endif()

get_property(flexplan_libraries GLOBAL PROPERTY FLEXPLAN_LIBRARIES)
install(TARGETS ${flexplan_libraries} flexplan_warnings
  EXPORT flexplanTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS flexplan RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY problems/ DESTINATION ${CMAKE_INSTALL_DATADIR}/flexplan/problems)
install(EXPORT flexplanTargets NAMESPACE flexplan:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/flexplan)
configure_package_config_file(cmake/flexplanConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/flexplanConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/flexplan)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/flexplanConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/flexplanConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/flexplanConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/flexplan)

# Helpers shared by the tests and the benchmarks (tests/support/: e.g. the allocation counter
# behind the "no allocation in the hot path" checks), included as "support/<name>.hpp".
add_library(flexplan_test_support INTERFACE)
add_library(flexplan::test_support ALIAS flexplan_test_support)
target_include_directories(flexplan_test_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/tests)

# Before tests/, which registers the Python tests when the module target exists.
option(FLEXPLAN_BUILD_PYTHON "Build the Python module (pybind11) into <build>/python" ON)
if(FLEXPLAN_BUILD_PYTHON AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/python/CMakeLists.txt)
  add_subdirectory(python)
endif()
if(FLEXPLAN_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
option(FLEXPLAN_BUILD_FUZZERS "Build the libFuzzer targets in fuzz/ (clang only)" OFF)
if(FLEXPLAN_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()
# Benchmarks are programs, not tests: outside `all`, so the test command does not pay for them;
# the scripts that run them (scripts/run-*benchmark*.sh, run-palida-control.sh) build their own.
if(FLEXPLAN_BUILD_BENCHMARKS AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bench/CMakeLists.txt)
  add_subdirectory(bench EXCLUDE_FROM_ALL)
endif()
