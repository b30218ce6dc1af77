cmake_minimum_required(VERSION 3.18)
project(vmtruss LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

find_package(Python 3.11 COMPONENTS Interpreter Development.Module REQUIRED)
# nanobind ships its CMake package inside the Python package.
execute_process(
  COMMAND "${Python_EXECUTABLE}" -m nanobind --cmake_dir
  OUTPUT_STRIP_TRAILING_WHITESPACE OUTPUT_VARIABLE nanobind_ROOT)
find_package(nanobind CONFIG REQUIRED)

# Portable optimisation only: no -march=native, results must not depend on the build machine.
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  add_compile_options(-O3 -fno-fast-math -Wall -Wextra)
endif()

# Outside scikit-build (a developer's `cmake -S . -B build/dev`), put the modules next to the
# Python sources so that `PYTHONPATH=.` finds them.
if(NOT SKBUILD)
  set(VMT_DEV_OUT "${CMAKE_CURRENT_SOURCE_DIR}/truss")
endif()

function(vmt_module name dest)
  # NOMINSIZE: nanobind would otherwise compile the module at -Os, overriding -O3 above
  nanobind_add_module(${name} NB_STATIC NOMINSIZE ${ARGN})
  target_include_directories(${name} PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}/cpp")
  install(TARGETS ${name} LIBRARY DESTINATION ${dest})
  if(NOT SKBUILD)
    set_target_properties(${name} PROPERTIES LIBRARY_OUTPUT_DIRECTORY "${VMT_DEV_OUT}")
  endif()
endfunction()

# Discrete elastic rod solver for the arch (cpp/rod).
file(GLOB VMT_ROD_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/cpp/rod/*.cpp")
vmt_module(_rodcore truss ${VMT_ROD_SOURCES})

# Compiled integrators for the generated reduced/exact truss equations (cpp/ode, cpp/generated).
# Every generated model is compiled in (cpp/ode/models.h): a missing header is an error here.
foreach(vmt_model IN ITEMS linear quartic exact)
  if(NOT EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/cpp/generated/${vmt_model}.h")
    message(FATAL_ERROR "cpp/generated/${vmt_model}.h is missing: regenerate the generated "
                        "sources with `python -m truss.codegen`")
  endif()
endforeach()
file(GLOB VMT_ODE_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/cpp/ode/*.cpp")
vmt_module(_odecore truss ${VMT_ODE_SOURCES})
