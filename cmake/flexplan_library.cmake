# flexplan_library(<name> DIR <folder> [INTERNAL] [EXCLUDE <file names>...] [PUBLIC <deps>...]
#                  [PRIVATE <deps>...])
#
# One layer of flexplan: the sources and headers directly in <folder> (sub-folders are layers
# of their own), except the EXCLUDE'd ones (e.g. a program's main), become the library
# flexplan_<name> (alias flexplan::<name>), or an INTERFACE library when the folder has headers only.
#
# Includes name the path from the repository root ("planning/nlp/nlp.hpp"), but the root is on
# no include path: each layer's headers are staged (symlinked) under
# <build>/include/<name>/<folder>/, and only that directory is the layer's include directory.
# A source therefore reaches exactly the headers of its own layer and of the layers it links,
# PUBLIC or PRIVATE: an include of a layer it does not depend on fails to compile, naming the
# header. Installed, the headers keep the same layout below include/flexplan/; an INTERNAL layer
# (the command's verbs) is not installed.
option(FLEXPLAN_UNITY_BUILD "Compile each library's sources as unity batches of up to 8" ON)

function(flexplan_library name)
  cmake_parse_arguments(ARG "INTERNAL" "DIR" "EXCLUDE;PUBLIC;PRIVATE" ${ARGN})
  set(dir ${PROJECT_SOURCE_DIR}/${ARG_DIR})
  file(GLOB sources CONFIGURE_DEPENDS ${dir}/*.cpp)
  file(GLOB headers CONFIGURE_DEPENDS ${dir}/*.hpp)
  foreach(excluded ${ARG_EXCLUDE})
    list(REMOVE_ITEM sources ${dir}/${excluded})
  endforeach()
  set(stage ${PROJECT_BINARY_DIR}/include/${name})
  file(REMOVE_RECURSE ${stage})
  file(MAKE_DIRECTORY ${stage}/${ARG_DIR})
  foreach(header ${headers})
    get_filename_component(file_name ${header} NAME)
    file(CREATE_LINK ${header} ${stage}/${ARG_DIR}/${file_name} SYMBOLIC)
  endforeach()

  set(target flexplan_${name})
  if(sources)
    add_library(${target} ${sources})
    set(scope PUBLIC)
    target_link_libraries(${target} PRIVATE ${ARG_PRIVATE} $<BUILD_INTERFACE:flexplan_warnings>)
    # One translation unit per folder instead of one per source: Eigen, fmt, CLI11 and the
    # standard headers are parsed once per layer (FLEXPLAN_UNITY_BUILD; the code is the same).
    set_target_properties(${target} PROPERTIES UNITY_BUILD ${FLEXPLAN_UNITY_BUILD} UNITY_BUILD_BATCH_SIZE 8)
  else()
    add_library(${target} INTERFACE)
    set(scope INTERFACE)
  endif()
  add_library(flexplan::${name} ALIAS ${target})
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${name} OUTPUT_NAME ${target})
  target_include_directories(${target} ${scope}
    $<BUILD_INTERFACE:${stage}>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/flexplan>)
  target_link_libraries(${target} ${scope} ${ARG_PUBLIC})
  if(NOT ARG_INTERNAL)
    install(FILES ${headers} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/flexplan/${ARG_DIR})
    set_property(GLOBAL APPEND PROPERTY FLEXPLAN_LIBRARIES ${target})
  endif()
endfunction()

# flexplan_group(<name> <targets>...): an INTERFACE library flexplan::<name> linking them, for
# users who want a whole layer (flexplan::dynamics, flexplan::planning).
function(flexplan_group name)
  add_library(flexplan_${name} INTERFACE)
  add_library(flexplan::${name} ALIAS flexplan_${name})
  set_target_properties(flexplan_${name} PROPERTIES EXPORT_NAME ${name})
  target_link_libraries(flexplan_${name} INTERFACE ${ARGN})
  set_property(GLOBAL APPEND PROPERTY FLEXPLAN_LIBRARIES flexplan_${name})
endfunction()
