# lisse_core: the whole C++ library, compiled once and linked by everything else.
# core/ and mesh/ are always built; each layer of LISSE_LAYERS lists its sources in
# src/<layer>/sources.cmake (owned by that layer, relative to src/) and declares the layers it
# needs with lisse_layer_needs().
set(LISSE_CORE_SOURCES
  core/huge_pages.cpp
  core/memory.cpp
  core/options.cpp
  mesh/crease_angle.cpp
  mesh/crease_chains.cpp
  mesh/edges.cpp
  mesh/half_edges.cpp
  mesh/manifold.cpp
  mesh/io.cpp
  mesh/io_obj.cpp
  mesh/io_off.cpp
  mesh/io_ply.cpp
  mesh/io_stl.cpp
  mesh/weld.cpp
  mesh/mesh.cpp
  mesh/openmesh.cpp
  mesh/split_non_manifold.cpp
)
set(_lisse_needs "")
macro(lisse_layer_needs layer)
  foreach(_need ${ARGN})
    if(NOT _need IN_LIST LISSE_LAYERS)
      message(FATAL_ERROR "LISSE_LAYERS: layer '${layer}' needs '${_need}' (add it to LISSE_LAYERS)")
    endif()
  endforeach()
endmacro()
foreach(layer ${LISSE_LAYERS})
  if(NOT layer IN_LIST LISSE_KNOWN_LAYERS)
    message(FATAL_ERROR "LISSE_LAYERS: unknown layer '${layer}' (known: ${LISSE_KNOWN_LAYERS})")
  endif()
  include("${CMAKE_CURRENT_SOURCE_DIR}/src/${layer}/sources.cmake")
endforeach()
list(TRANSFORM LISSE_CORE_SOURCES PREPEND src/)
add_library(lisse_core STATIC ${LISSE_CORE_SOURCES})
add_library(lisse::lisse ALIAS lisse_core)
set_target_properties(lisse_core PROPERTIES EXPORT_NAME lisse OUTPUT_NAME lisse)
target_include_directories(lisse_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
# The kernels' internal headers (e.g. subdiv/topology.hpp, shared by subdiv and limit), never
# installed.
target_include_directories(lisse_core PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(lisse_core PUBLIC lisse::openmesh lisse::glm PRIVATE lisse::opensubdiv lisse::tbb)
# Static library: its private dependencies must still be linked by consumers.
target_link_libraries(lisse_core INTERFACE $<INSTALL_INTERFACE:lisse::opensubdiv;lisse::tbb>)
target_compile_options(lisse_core PRIVATE -Wall -Wextra)

# The C++ package: `cmake --install <build> --component cpp --prefix P`, then
# find_package(lisse) with CMAKE_PREFIX_PATH=P and target_link_libraries(app lisse::lisse).
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
install(TARGETS lisse_core EXPORT lisseTargets COMPONENT cpp
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
# The headers of core/, mesh/ and the built layers only.
foreach(dir core mesh ${LISSE_LAYERS})
  install(DIRECTORY include/lisse/${dir} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/lisse COMPONENT cpp)
endforeach()
install(EXPORT lisseTargets NAMESPACE lisse:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/lisse
        COMPONENT cpp)
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/lisseConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/lisseConfig.cmake INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/lisse)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/lisseConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/lisseConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/lisseConfigVersion.cmake
              ${PROJECT_SOURCE_DIR}/third_party/dependencies.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/lisse COMPONENT cpp)
