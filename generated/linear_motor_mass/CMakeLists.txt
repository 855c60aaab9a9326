# generated from templates/CMakeLists.txt.j2 by dcarc-gen 0.1.0, spec sha256 c6365a38e7053fb8255fd4bc41f4033d04c135a14b0f9d095ada2d064a7e2a83; do not edit
# Static and shared library of this controller.
#   cmake -S . -B build && cmake --build build
# Cross-compiling (e.g. Cortex-M): pass a toolchain file, and skip the shared library:
#   cmake -S . -B build -DCMAKE_TOOLCHAIN_FILE=arm-none-eabi.cmake -DDCARC_LINEAR_MOTOR_MASS_SHARED=OFF
cmake_minimum_required(VERSION 3.13)
project(dcarc_linear_motor_mass C)

option(DCARC_LINEAR_MOTOR_MASS_SHARED "Build the shared library as well" ON)
set(DCARC_LINEAR_MOTOR_MASS_SOURCES dcarc_linear_motor_mass.c)

set(DCARC_LINEAR_MOTOR_MASS_KINDS static)
if(DCARC_LINEAR_MOTOR_MASS_SHARED)
  list(APPEND DCARC_LINEAR_MOTOR_MASS_KINDS shared)
endif()
foreach(kind IN LISTS DCARC_LINEAR_MOTOR_MASS_KINDS)
  string(TOUPPER ${kind} KIND)
  add_library(dcarc_linear_motor_mass_${kind} ${KIND} ${DCARC_LINEAR_MOTOR_MASS_SOURCES})
  set_target_properties(dcarc_linear_motor_mass_${kind} PROPERTIES OUTPUT_NAME dcarc_linear_motor_mass C_STANDARD 99
                        C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
  target_include_directories(dcarc_linear_motor_mass_${kind} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
  if(NOT MSVC)
    target_compile_options(dcarc_linear_motor_mass_${kind} PRIVATE -Wall -Wextra -pedantic)
    target_link_libraries(dcarc_linear_motor_mass_${kind} PUBLIC m)
  endif()
endforeach()
