# libFuzzer targets, one per parser (configure with clang and -DLISSE_FUZZ=ON; `make fuzz`).
# The library itself is compiled with -fsanitize=fuzzer-no-link (coverage) plus the sanitizers
# given in CMAKE_CXX_FLAGS; each target links libFuzzer's main.
foreach(target fuzz_obj fuzz_off fuzz_ply fuzz_stl fuzz_expression fuzz_svg)
  add_executable(${target} ${target}.cpp)
  target_link_libraries(${target} PRIVATE lisse_core lisse::opensubdiv lisse::tbb)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
endforeach()
