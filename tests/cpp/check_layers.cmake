# LISSE_LAYERS as a C++ pipeline uses it (configure only, in WORK_DIR): an unknown layer name is
# an error, a layer without the layers it needs is an error, and a subset installs the headers of
# core/, mesh/ and its own layers only. Fails on the first surprise.
function(configure layers out_rc out_log)
  file(REMOVE_RECURSE ${WORK_DIR})
  execute_process(COMMAND ${CMAKE_COMMAND} -S ${SOURCE_DIR} -B ${WORK_DIR} -G Ninja
                          -DLISSE_PYTHON=OFF -DLISSE_TESTS=OFF "-DLISSE_LAYERS=${layers}"
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  set(${out_rc} ${rc} PARENT_SCOPE)
  set(${out_log} "${out}${err}" PARENT_SCOPE)
endfunction()

function(expect_refusal layers words)
  configure("${layers}" rc log)
  string(REPLACE "\n" " " log "${log}")
  string(REGEX REPLACE " +" " " log "${log}")
  if(rc EQUAL 0 OR NOT log MATCHES "${words}")
    message(FATAL_ERROR "LISSE_LAYERS=${layers}: expected a refusal matching '${words}', got "
                        "rc ${rc}: ${log}")
  endif()
endfunction()

expect_refusal("curves;nurbs" "unknown layer 'nurbs'")
expect_refusal("limit" "layer 'limit' needs 'subdiv'")
expect_refusal("surfaces" "layer 'surfaces' needs 'curves'")

configure("curves" rc log)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "LISSE_LAYERS=curves: configure failed: ${log}")
endif()
file(READ ${WORK_DIR}/cpp/cmake_install.cmake script)
string(REGEX MATCHALL "cpp/include/lisse/[a-z_]+\"" dirs "${script}")
list(REMOVE_DUPLICATES dirs)
list(SORT dirs)
string(REPLACE "\"" "" dirs "${dirs}")
set(expected cpp/include/lisse/core cpp/include/lisse/curves cpp/include/lisse/mesh)
if(NOT dirs STREQUAL expected)
  message(FATAL_ERROR "LISSE_LAYERS=curves installs the headers of ${dirs}, expected ${expected}")
endif()
file(REMOVE_RECURSE ${WORK_DIR})
