# A C++ pipeline meshing an implicit surface: find the installed package, link one target.
cmake_minimum_required(VERSION 3.18...4.5)
project(lisse_example_implicit LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(lisse REQUIRED)
add_executable(lisse_example_implicit main.cpp)
target_link_libraries(lisse_example_implicit PRIVATE lisse::lisse)
