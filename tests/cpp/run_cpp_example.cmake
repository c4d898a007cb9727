# Installs lisse's C++ package into WORK_DIR/prefix, builds the example project SOURCE_DIR with
# find_package(lisse) and runs its programs: EXE with the argument ARG when given (a project of
# one program, such as examples/cpp/schemes), else the programs of examples/cpp. Fails on any
# step's non-zero exit.
function(run)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "failed (${rc}): ${ARGN}")
  endif()
endfunction()
run(${CMAKE_COMMAND} --install ${BUILD_DIR} --component cpp --prefix ${WORK_DIR}/prefix)
run(${CMAKE_COMMAND} -S ${SOURCE_DIR} -B ${WORK_DIR}/build -G Ninja
    -DCMAKE_PREFIX_PATH=${WORK_DIR}/prefix -DCMAKE_BUILD_TYPE=Release)
run(${CMAKE_COMMAND} --build ${WORK_DIR}/build)
if(EXE)
  run(${WORK_DIR}/build/${EXE} ${ARG})
else()
  run(${WORK_DIR}/build/lisse_example ${CORPUS}/catmark_cube_creases1.obj)
  run(${WORK_DIR}/build/lisse_curves_example)
  run(${WORK_DIR}/build/lisse_limit_example ${CORPUS}/catmark_cube_creases1.obj)
endif()
