find_package(GTest REQUIRED CONFIG)
# Orocos KDL: the independent reference the serial chain is checked against (tests only).
find_package(orocos_kdl REQUIRED CONFIG)
include(GoogleTest)
set(FLEXPLAN_TEST_OPTIMIZATION "-O1" CACHE STRING "Optimization flags of the test programs' own sources")

# One test program per folder (sub-folders included); one test file per source file, mirrored
# names (<name>_test.cpp). Shared test helpers live in support/ and are included from tests/.
function(flexplan_layer_tests layer)
  file(GLOB_RECURSE sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${layer}/*_test.cpp)
  if(NOT sources)
    return()
  endif()
  add_executable(${layer}_tests ${sources})
  target_include_directories(${layer}_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${layer}_tests PRIVATE ${ARGN} GTest::gtest_main GTest::gmock flexplan_warnings)
  # The test bodies are checks, not hot paths (those are in the libraries, built as configured):
  # -O1 compiles them about a fifth faster than -O3.
  target_compile_options(${layer}_tests PRIVATE ${FLEXPLAN_TEST_OPTIMIZATION})
  target_compile_definitions(${layer}_tests PRIVATE
    FLEXPLAN_TEST_PROBLEMS="${PROJECT_SOURCE_DIR}/problems"
    FLEXPLAN_DOCS_DIR="${PROJECT_SOURCE_DIR}/docs"
    FLEXPLAN_COMMAND="$<TARGET_FILE:flexplan>")
  gtest_discover_tests(${layer}_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

flexplan_layer_tests(dynamics flexplan::dynamics flexplan::integrators flexplan::trajectory)
flexplan_layer_tests(integrators flexplan::integrators)
# Tests may reach below the registry: the loader and kind tests look at the kinds' own specs.
flexplan_layer_tests(planning flexplan::planning ${flexplan_kind_targets} flexplan::version yaml-cpp nlohmann_json::nlohmann_json)
flexplan_layer_tests(robots flexplan::planning ${flexplan_kind_targets} yaml-cpp nlohmann_json::nlohmann_json)
target_include_directories(dynamics_tests SYSTEM PRIVATE ${orocos_kdl_INCLUDE_DIRS})
target_link_libraries(dynamics_tests PRIVATE ${orocos_kdl_LIBRARIES})
flexplan_layer_tests(project)

# The build enforces the layers: a source linking only the kinds layer cannot include an io
# header (the first test); linking io it can (the second, so the first fails for that reason).
add_library(flexplan_upward_include_probe OBJECT EXCLUDE_FROM_ALL project/upward_include_probe.cpp)
target_link_libraries(flexplan_upward_include_probe PRIVATE flexplan::kinds)
add_library(flexplan_allowed_include_probe OBJECT EXCLUDE_FROM_ALL project/upward_include_probe.cpp)
target_link_libraries(flexplan_allowed_include_probe PRIVATE flexplan::io)
add_test(NAME architecture.upward_include_fails
  COMMAND ${CMAKE_COMMAND} --build ${PROJECT_BINARY_DIR} --target flexplan_upward_include_probe)
set_tests_properties(architecture.upward_include_fails PROPERTIES
  PASS_REGULAR_EXPRESSION "planning/io/problem_file.hpp: No such file|'planning/io/problem_file.hpp' file not found"
  RESOURCE_LOCK build_tree)
add_test(NAME architecture.declared_include_compiles
  COMMAND ${CMAKE_COMMAND} --build ${PROJECT_BINARY_DIR} --target flexplan_allowed_include_probe)
set_tests_properties(architecture.declared_include_compiles PROPERTIES RESOURCE_LOCK build_tree)

flexplan_layer_tests(apps flexplan::cli flexplan::version nlohmann_json::nlohmann_json)
if(TARGET apps_tests)
  add_dependencies(apps_tests flexplan)
  if(FLEXPLAN_HAVE_MPI)
    target_compile_definitions(apps_tests PRIVATE FLEXPLAN_TEST_MPIEXEC="${MPIEXEC_EXECUTABLE}")
  endif()
endif()

# The Python module's tests (unittest), against the package in the build tree.
if(TARGET flexplan_python)
  add_test(NAME python.flexplan
    COMMAND ${FLEXPLAN_PYTHON_EXECUTABLE} -m unittest discover -s ${CMAKE_CURRENT_SOURCE_DIR}/python -p "test_*.py" -v)
  set_tests_properties(python.flexplan PROPERTIES
    ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;PYTHONDONTWRITEBYTECODE=1"
    WORKING_DIRECTORY ${PROJECT_BINARY_DIR}
    TIMEOUT 600)
endif()
