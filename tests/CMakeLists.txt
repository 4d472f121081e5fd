find_package(GTest REQUIRED CONFIG)
# Orocos KDL: the independent reference the serial chain is checked against (tests only).
find_package(orocos_kdl REQUIRED CONFIG)
include(GoogleTest)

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
  target_compile_definitions(${layer}_tests PRIVATE
    FLEXPLAN_TEST_PROBLEMS="${PROJECT_SOURCE_DIR}/problems"
    FLEXPLAN_DOCS_DIR="${PROJECT_SOURCE_DIR}/docs"
    FLEXPLAN_COMMAND="$<TARGET_FILE:flexplan>")
  gtest_discover_tests(${layer}_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

flexplan_layer_tests(integrators flexplan::integrators)
flexplan_layer_tests(planning flexplan::planning yaml-cpp nlohmann_json::nlohmann_json)
flexplan_layer_tests(robots flexplan::planning yaml-cpp nlohmann_json::nlohmann_json ${orocos_kdl_LIBRARIES})
target_include_directories(robots_tests SYSTEM PRIVATE ${orocos_kdl_INCLUDE_DIRS})
flexplan_layer_tests(apps flexplan::planning nlohmann_json::nlohmann_json)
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
