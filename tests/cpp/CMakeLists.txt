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
  add_test(NAME ${name} COMMAND ${name})
  set_tests_properties(${name} PROPERTIES ENVIRONMENT "LISSE_CORPUS=${LISSE_CORPUS}")
endfunction()

# One line per test program; a layer adds its own once it compiles.
lisse_cpp_test(test_mesh)
lisse_cpp_test(test_io)
lisse_cpp_test(test_opensubdiv_backend)
if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/test_subdiv.cpp")
  lisse_cpp_test(test_subdiv)
endif()
if("implicit" IN_LIST LISSE_LAYERS)
  lisse_cpp_test(test_implicit)
  lisse_cpp_test(test_hostile)
endif()

# Embedding: install the C++ package, then configure, build and run examples/cpp against it
# with find_package(lisse), exactly as a C++ pipeline would.
add_test(NAME cpp_example_find_package
  COMMAND ${CMAKE_COMMAND}
    -DBUILD_DIR=${PROJECT_BINARY_DIR}
    -DSOURCE_DIR=${PROJECT_SOURCE_DIR}/examples/cpp
    -DWORK_DIR=${PROJECT_BINARY_DIR}/example-cpp
    -DCORPUS=${LISSE_CORPUS}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/run_cpp_example.cmake)
