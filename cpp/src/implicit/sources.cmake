# lisse::implicit — expressions, rigorous intervals, enumeration, marching squares / cubes.
list(APPEND LISSE_CORE_SOURCES
  implicit/tape.cpp
  implicit/eval_point.cpp
  implicit/tile_program.cpp
  implicit/eval_interval.cpp
  implicit/eval_interval_ad.cpp
  implicit/enclose.cpp
  implicit/curve.cpp
  implicit/four_eight.cpp
  implicit/polylines.cpp
  implicit/region_tree.cpp
  implicit/exact_sum.cpp
  implicit/tools.cpp
  implicit/mc_table.cpp
  implicit/surface.cpp
)
# Bit-identical values between evaluators (no FMA contraction); the interval TU needs the
# rounding mode respected (no constant folding or reordering across fesetround).
set_source_files_properties(
  ${CMAKE_CURRENT_SOURCE_DIR}/src/implicit/curve.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/implicit/four_eight.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/implicit/polylines.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/implicit/tools.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/implicit/surface.cpp
  PROPERTIES COMPILE_OPTIONS "-ffp-contract=off;-O3")
# The point evaluator: sqrt without the errno branch (same results; lets the loops vectorise).
set_source_files_properties(
  ${CMAKE_CURRENT_SOURCE_DIR}/src/implicit/eval_point.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/implicit/tile_program.cpp
  PROPERTIES COMPILE_OPTIONS "-ffp-contract=off;-fno-math-errno;-O3")
set_source_files_properties(
  ${CMAKE_CURRENT_SOURCE_DIR}/src/implicit/eval_interval.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/implicit/eval_interval_ad.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/implicit/enclose.cpp
  PROPERTIES COMPILE_OPTIONS "-ffp-contract=off;-frounding-math;-O3")
