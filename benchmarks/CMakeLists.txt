# The benchmark's anchor programs (built when LISSE_BENCH=ON). Each reads a mesh in the simple
# text format of tests/reference/simple_mesh.hpp on stdin (or builds the benchmark torus with
# --torus) and prints one JSON line of median seconds; the Python benchmark scripts run them in
# the same session as our kernels and print the ratios.
include(${PROJECT_SOURCE_DIR}/third_party/dependencies.cmake)  # lisse::opensubdiv, ::openmesh

set(_anchor_includes ${CMAKE_CURRENT_SOURCE_DIR}/anchors ${PROJECT_SOURCE_DIR}/tests/reference)

add_executable(osd_bench anchors/osd_bench.cpp)
target_include_directories(osd_bench PRIVATE ${_anchor_includes})
target_link_libraries(osd_bench PRIVATE lisse::opensubdiv)

add_executable(osd_tessellate_bench anchors/osd_tessellate_bench.cpp)
target_include_directories(osd_tessellate_bench PRIVATE ${_anchor_includes})
target_link_libraries(osd_tessellate_bench PRIVATE lisse::opensubdiv)

add_executable(openmesh_bench anchors/openmesh_bench.cpp)
target_include_directories(openmesh_bench PRIVATE ${_anchor_includes})
target_link_libraries(openmesh_bench PRIVATE lisse::openmesh)

find_package(CGAL QUIET)
if(CGAL_FOUND)
  add_executable(cgal_bench anchors/cgal_bench.cpp)
  target_include_directories(cgal_bench PRIVATE ${_anchor_includes})
  target_link_libraries(cgal_bench PRIVATE CGAL::CGAL)
else()
  message(STATUS "lisse: CGAL not found; skipping benchmarks/anchors/cgal_bench")
endif()

foreach(_t osd_bench osd_tessellate_bench openmesh_bench cgal_bench)
  if(TARGET ${_t})
    target_compile_features(${_t} PRIVATE cxx_std_17)
  endif()
endforeach()

# Not an anchor: the phases of our own implicit surface methods (bench_implicit.py prints them).
if(TARGET lisse_core)
  add_executable(implicit_phases implicit_phases.cpp)
  target_link_libraries(implicit_phases PRIVATE lisse_core)
endif()
