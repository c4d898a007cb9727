# lisse._lisse: the nanobind extension over lisse_core.
# SKBUILD_SABI_COMPONENT is Development.SABIModule when scikit-build-core builds the stable-ABI
# (cp312-abi3) wheel, empty otherwise; STABLE_ABI below takes effect only then.
find_package(Python 3.10 REQUIRED COMPONENTS Interpreter Development.Module ${SKBUILD_SABI_COMPONENT})
execute_process(COMMAND "${Python_EXECUTABLE}" -m nanobind --cmake_dir
                OUTPUT_STRIP_TRAILING_WHITESPACE OUTPUT_VARIABLE nanobind_ROOT)
find_package(nanobind CONFIG REQUIRED)

nanobind_add_module(_lisse NB_STATIC NOMINSIZE STABLE_ABI
  module.cpp
  bind_mesh.cpp
  bind_io.cpp
)
# Each later layer adds bind_<layer>.cpp; module.cpp calls its bind function when it exists.
foreach(layer ${LISSE_LAYERS})
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/bind_${layer}.cpp")
    target_sources(_lisse PRIVATE bind_${layer}.cpp)
    # A large layer splits its binding into bind_<layer>_<part>.cpp files.
    file(GLOB parts CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bind_${layer}_*.cpp)
    target_sources(_lisse PRIVATE ${parts})
    string(TOUPPER ${layer} LAYER)
    target_compile_definitions(_lisse PRIVATE LISSE_BIND_${LAYER})
  endif()
endforeach()
target_link_libraries(_lisse PRIVATE lisse_core)
install(TARGETS _lisse LIBRARY DESTINATION lisse COMPONENT python)

# Type stubs, generated from the built module: the bindings live in submodules _lisse.<layer>
# (core, mesh, io and each built layer with a bind_<layer>.cpp), so the stubs are a package,
# lisse/_lisse/__init__.pyi and lisse/_lisse/<layer>.pyi.
set(_lisse_stubs ${CMAKE_CURRENT_BINARY_DIR}/stubs/_lisse/__init__.pyi)
foreach(submodule core mesh io ${LISSE_LAYERS})
  if(submodule MATCHES "^(core|mesh|io)$" OR EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/bind_${submodule}.cpp")
    list(APPEND _lisse_stubs ${CMAKE_CURRENT_BINARY_DIR}/stubs/_lisse/${submodule}.pyi)
  endif()
endforeach()
nanobind_add_stub(_lisse_stub
  MODULE _lisse
  RECURSIVE
  OUTPUT_PATH ${CMAKE_CURRENT_BINARY_DIR}/stubs
  OUTPUT ${_lisse_stubs}
  PYTHON_PATH $<TARGET_FILE_DIR:_lisse>
  DEPENDS _lisse)
add_custom_command(TARGET _lisse_stub POST_BUILD
  COMMAND "${Python_EXECUTABLE}" "${CMAKE_CURRENT_SOURCE_DIR}/package_stubs.py"
          "${CMAKE_CURRENT_BINARY_DIR}/stubs/_lisse"
  VERBATIM)
install(DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/stubs/_lisse DESTINATION lisse COMPONENT python)
