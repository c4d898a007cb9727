# A C++ pipeline embedding lisse: find the installed package, link one target.
cmake_minimum_required(VERSION 3.18...4.5)
project(lisse_example LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(lisse REQUIRED)
add_executable(lisse_example main.cpp)
target_link_libraries(lisse_example PRIVATE lisse::lisse)
add_executable(lisse_limit_example limit_surface.cpp)
target_link_libraries(lisse_limit_example PRIVATE lisse::lisse)
