# C++ tests of the core without Python (GoogleTest from Debian's libgtest-dev).
find_package(GTest REQUIRED)
# The OpenSubdiv regression shapes, carried in tests/data (-DLISSE_CORPUS=... points elsewhere).
if(NOT LISSE_CORPUS)
  set(LISSE_CORPUS "${PROJECT_SOURCE_DIR}/tests/data/opensubdiv")
endif()

function(lisse_cpp_test name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE lisse_core lisse::opensubdiv lisse::tbb GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE LISSE_CORPUS_DIR="${LISSE_CORPUS}")
  # (white-box tests may include a layer's private headers, as "limit/domain_crossing.hpp")
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/cpp/src)
  add_test(NAME ${name} COMMAND ${name})
  set_tests_properties(${name} PROPERTIES ENVIRONMENT "LISSE_CORPUS=${LISSE_CORPUS}")
endfunction()

# One line per test program; a layer adds its own once it compiles.
lisse_cpp_test(test_mesh)
lisse_cpp_test(test_io)
lisse_cpp_test(test_mesh_topology)
if("subdiv" IN_LIST LISSE_LAYERS)
  lisse_cpp_test(test_opensubdiv_backend)
  lisse_cpp_test(test_subdiv)
  lisse_cpp_test(test_subdiv_nonmanifold)
endif()
if("implicit" IN_LIST LISSE_LAYERS)
  lisse_cpp_test(test_implicit)
  lisse_cpp_test(test_implicit_trees)
  lisse_cpp_test(test_implicit_tiles)
  lisse_cpp_test(test_hostile)
endif()
if("curves" IN_LIST LISSE_LAYERS)
  lisse_cpp_test(test_curves)
endif()
if("limit" IN_LIST LISSE_LAYERS)
  lisse_cpp_test(test_limit)
  lisse_cpp_test(test_limit_nonmanifold)
endif()
if("schemes" IN_LIST LISSE_LAYERS)
  lisse_cpp_test(test_schemes)
endif()
if("surfaces" IN_LIST LISSE_LAYERS)
  lisse_cpp_test(test_surfaces)
endif()

# LISSE_LAYERS: unknown names and missing needs refused, a subset installs only its headers.
add_test(NAME cmake_layers
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
    -DWORK_DIR=${PROJECT_BINARY_DIR}/layers-check -P ${CMAKE_CURRENT_SOURCE_DIR}/check_layers.cmake)

# Embedding: install the C++ package, then configure, build and run examples/cpp against it
# with find_package(lisse), exactly as a C++ pipeline would.
if("limit" IN_LIST LISSE_LAYERS AND "curves" IN_LIST LISSE_LAYERS)  # examples/cpp uses them
add_test(NAME cpp_example_find_package
  COMMAND ${CMAKE_COMMAND}
    -DBUILD_DIR=${PROJECT_BINARY_DIR}
    -DSOURCE_DIR=${PROJECT_SOURCE_DIR}/examples/cpp
    -DWORK_DIR=${PROJECT_BINARY_DIR}/example-cpp
    -DCORPUS=${LISSE_CORPUS}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/run_cpp_example.cmake)
endif()
if("schemes" IN_LIST LISSE_LAYERS)
  add_test(NAME cpp_example_schemes_find_package
    COMMAND ${CMAKE_COMMAND}
      -DBUILD_DIR=${PROJECT_BINARY_DIR}
      -DSOURCE_DIR=${PROJECT_SOURCE_DIR}/examples/cpp/schemes
      -DWORK_DIR=${PROJECT_BINARY_DIR}/example-cpp-schemes
      -DCORPUS=${LISSE_CORPUS}
      -DEXE=lisse_example_schemes
      -DARG=${LISSE_CORPUS}/loop_toroidal_tet.obj
      -P ${CMAKE_CURRENT_SOURCE_DIR}/run_cpp_example.cmake)
endif()
if("implicit" IN_LIST LISSE_LAYERS)
  add_test(NAME cpp_example_implicit_find_package
    COMMAND ${CMAKE_COMMAND}
      -DBUILD_DIR=${PROJECT_BINARY_DIR}
      -DSOURCE_DIR=${PROJECT_SOURCE_DIR}/examples/cpp/implicit
      -DWORK_DIR=${PROJECT_BINARY_DIR}/example-cpp-implicit
      -DCORPUS=${LISSE_CORPUS}
      -DEXE=lisse_example_implicit
      -P ${CMAKE_CURRENT_SOURCE_DIR}/run_cpp_example.cmake)
endif()
