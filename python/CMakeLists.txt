# The Python module `flexplan` (pybind11 over flexplan::planning). The build tree holds an
# importable package: <build>/python/flexplan/{__init__.py, _flexplan*.so}, so
#   PYTHONPATH=<build>/python /usr/bin/python3 -c 'import flexplan'
# works without installing. `cmake --install <build> [--component python] [--prefix DIR]` puts
# the package into DIR/lib/python3.X/dist-packages (Debian; site-packages elsewhere).
find_package(Python3 COMPONENTS Interpreter Development.Module NumPy)
if(Python3_FOUND)
  find_package(pybind11 CONFIG)  # after Python3: pybind11 then uses that interpreter
endif()
if(NOT Python3_FOUND OR NOT pybind11_FOUND)
  # E.g. a pyenv python3 without numpy first on PATH: the libraries and the command still build.
  message(WARNING "flexplan: Python module skipped: it needs Python3 (Interpreter, "
    "Development.Module, NumPy) and pybind11; configure with "
    "-DPython3_EXECUTABLE=/usr/bin/python3 (scripts/build.sh does), or -DFLEXPLAN_BUILD_PYTHON=OFF")
  return()
endif()
# For tests/ (a directory-scoped result here): the interpreter the module is built for.
set(FLEXPLAN_PYTHON_EXECUTABLE ${Python3_EXECUTABLE} CACHE INTERNAL "Python the module is built for")

file(GLOB python_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
# NO_EXTRAS: no LTO (a serial LTO link costs minutes on a 2-core machine and buys nothing
# here: the time is spent in the flexplan libraries, which are not LTO-compiled).
pybind11_add_module(flexplan_python MODULE NO_EXTRAS ${python_sources})
set(package_dir ${CMAKE_CURRENT_BINARY_DIR}/flexplan)
set_target_properties(flexplan_python PROPERTIES
  OUTPUT_NAME _flexplan
  LIBRARY_OUTPUT_DIRECTORY ${package_dir})
target_link_libraries(flexplan_python PRIVATE flexplan::planning flexplan::version yaml-cpp flexplan_warnings)
# Named problems are found as the command finds them: in the source tree when built, in the
# installed share directory when installed.
target_compile_definitions(flexplan_python PRIVATE
  FLEXPLAN_SOURCE_PROBLEMS="${PROJECT_SOURCE_DIR}/problems"
  FLEXPLAN_INSTALLED_PROBLEMS="${CMAKE_INSTALL_FULL_DATADIR}/flexplan/problems")

# The pure-Python layer next to the compiled module, refreshed when it changes.
file(GLOB python_files CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/flexplan/*.py)
foreach(file ${python_files})
  get_filename_component(name ${file} NAME)
  configure_file(${file} ${package_dir}/${name} COPYONLY)
endforeach()

# Relative to the install prefix, so `cmake --install build --prefix DIR` follows DIR. Debian's
# interpreters look in dist-packages (/usr/local/lib/python3.X/dist-packages for /usr/local).
if(Python3_SITEARCH MATCHES "dist-packages")
  set(site_dir_name dist-packages)
else()
  set(site_dir_name site-packages)
endif()
set(FLEXPLAN_PYTHON_INSTALL_DIR
  "lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/${site_dir_name}"
  CACHE STRING "Where `cmake --install` puts the flexplan Python package (relative: under the prefix)")
install(TARGETS flexplan_python LIBRARY DESTINATION ${FLEXPLAN_PYTHON_INSTALL_DIR}/flexplan COMPONENT python)
install(FILES ${python_files} DESTINATION ${FLEXPLAN_PYTHON_INSTALL_DIR}/flexplan COMPONENT python)
