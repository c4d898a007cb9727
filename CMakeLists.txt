cmake_minimum_required(VERSION 3.18...4.5)
# The version has one source, python/lisse/__init__.py (the wheel's metadata reads it too).
file(STRINGS "${CMAKE_CURRENT_SOURCE_DIR}/python/lisse/__init__.py" _lisse_version_line
     REGEX "^__version__ = \"[0-9]+\\.[0-9]+\\.[0-9]+\"")
string(REGEX MATCH "[0-9]+\\.[0-9]+\\.[0-9]+" _lisse_version "${_lisse_version_line}")
project(lisse VERSION ${_lisse_version} LANGUAGES CXX)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS python/lisse/__init__.py)

# lisse: smooth shapes in C++17 with a Python face. One static core library (lisse_core),
# linked by the Python extension (lisse._lisse), the C++ tests and any C++ pipeline through the
# installed CMake package (find_package(lisse) -> lisse::lisse).

option(LISSE_PYTHON "Build the Python extension" ON)
option(LISSE_TESTS "Build the C++ tests and reference programs" OFF)
option(LISSE_BENCH "Build the benchmark anchor programs" OFF)
option(LISSE_FUZZ "Build the libFuzzer targets in fuzz/ (clang only)" OFF)
set(LISSE_KNOWN_LAYERS subdiv schemes limit curves implicit surfaces)
# "all" (the default) follows LISSE_KNOWN_LAYERS, so a build folder configured before a layer was
# added still builds it; an explicit list is for C++ pipelines that embed only some layers.
set(LISSE_LAYERS "all" CACHE STRING
    "Layers beyond mesh/ to build: all, or a list of ${LISSE_KNOWN_LAYERS}")
if(LISSE_LAYERS STREQUAL "all")
  set(LISSE_LAYERS ${LISSE_KNOWN_LAYERS})
endif()
if(LISSE_PYTHON)
  foreach(layer ${LISSE_KNOWN_LAYERS})
    if(NOT layer IN_LIST LISSE_LAYERS)
      message(FATAL_ERROR "LISSE_LAYERS: the Python package needs every layer ('${layer}' is "
                          "missing); build a subset with -DLISSE_PYTHON=OFF")
    endif()
  endforeach()
endif()

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_FLAGS_RELEASE "-O2 -DNDEBUG")

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_CXX_COMPILER_LAUNCHER "${CCACHE_PROGRAM}")
endif()

add_subdirectory(third_party)
add_subdirectory(cpp)
if(LISSE_PYTHON)
  add_subdirectory(python/bindings)
endif()
if(LISSE_TESTS)
  enable_testing()
  add_subdirectory(tests/cpp)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/tests/reference/CMakeLists.txt")
    add_subdirectory(tests/reference)
  endif()
endif()
if(LISSE_FUZZ)
  add_subdirectory(fuzz)
endif()
if(LISSE_BENCH AND EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/benchmarks/CMakeLists.txt")
  add_subdirectory(benchmarks)
endif()
