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

# Each layer is a library of the sources below its folder (sub-folders included), with the
# headers beside them. Includes name the path from the repository root ("planning/nlp/nlp.hpp"),
# which is also the installed layout below include/flexplan.
function(flexplan_layer name)
  cmake_parse_arguments(ARG "" "" "PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  file(GLOB_RECURSE sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${name}/*.cpp)
  add_library(flexplan_${name} ${sources})
  add_library(flexplan::${name} ALIAS flexplan_${name})
  set_target_properties(flexplan_${name} PROPERTIES EXPORT_NAME ${name} OUTPUT_NAME flexplan_${name})
  target_include_directories(flexplan_${name} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}>
    $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}/generated>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/flexplan>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_link_libraries(flexplan_${name} PUBLIC ${ARG_PUBLIC_DEPS} PRIVATE ${ARG_PRIVATE_DEPS} $<BUILD_INTERFACE:flexplan_warnings>)
  install(DIRECTORY ${name}/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/flexplan/${name}
    FILES_MATCHING PATTERN "*.hpp")
endfunction()

configure_file(cmake/version.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/flexplan/version.hpp @ONLY)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/generated/flexplan/version.hpp DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/flexplan)

# Dependencies point downward only: apps/python -> planning -> integrators, dynamics.
flexplan_layer(dynamics PUBLIC_DEPS Eigen3::Eigen)
flexplan_layer(integrators PUBLIC_DEPS Eigen3::Eigen
  PRIVATE_DEPS SUNDIALS::cvodes SUNDIALS::nvecserial SUNDIALS::sunmatrixdense SUNDIALS::sunlinsoldense)
flexplan_layer(planning PUBLIC_DEPS flexplan::dynamics flexplan::integrators Eigen3::Eigen
  PRIVATE_DEPS yaml-cpp fmt::fmt nlohmann_json::nlohmann_json NLopt::nlopt PkgConfig::IPOPT Threads::Threads)

# Optional components, on by default when their libraries are found; flexplan builds without them.
option(FLEXPLAN_WITH_PAGMO "pagmo2's optimizers as pagmo:<algorithm> (when pagmo is found)" ON)
set(FLEXPLAN_HAVE_PAGMO OFF)
if(FLEXPLAN_WITH_PAGMO)
  find_package(Pagmo CONFIG QUIET)
  if(TARGET Pagmo::pagmo)
    set(FLEXPLAN_HAVE_PAGMO ON)
    # Only planning/solvers/pagmo_solver.cpp includes pagmo's (heavy) headers.
    target_link_libraries(flexplan_planning PRIVATE Pagmo::pagmo)
    target_compile_definitions(flexplan_planning PRIVATE FLEXPLAN_HAVE_PAGMO=1)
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

file(GLOB app_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/apps/*.cpp)
if(NOT app_sources)
  set(app_sources ${CMAKE_CURRENT_BINARY_DIR}/generated/empty_main.cpp)
  file(WRITE ${app_sources} "int main() { return 0; }\n")
endif()
add_executable(flexplan ${app_sources})
# MPI first: Ipopt's sequential MUMPS exports dummy MPI_Comm_rank / MPI_Init / MPI_Finalize, and
# the library named first on the link line is the one whose symbols the loader binds.
set(flexplan_mpi_target)
if(FLEXPLAN_HAVE_MPI)
  set(flexplan_mpi_target MPI::MPI_CXX)
endif()
target_link_libraries(flexplan PRIVATE ${flexplan_mpi_target} flexplan::planning CLI11::CLI11 fmt::fmt nlohmann_json::nlohmann_json flexplan_warnings)
# The command finds named problems next to itself when installed, or in the source tree when built.
if(FLEXPLAN_HAVE_MPI)
  target_compile_definitions(flexplan PRIVATE FLEXPLAN_HAVE_MPI=1)
endif()
target_compile_definitions(flexplan PRIVATE
  FLEXPLAN_SOURCE_PROBLEMS="${CMAKE_CURRENT_SOURCE_DIR}/problems"
  FLEXPLAN_INSTALLED_PROBLEMS="${CMAKE_INSTALL_FULL_DATADIR}/flexplan/problems")

install(TARGETS flexplan_dynamics flexplan_integrators flexplan_planning flexplan_warnings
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
