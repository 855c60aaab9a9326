# generated from templates/CMakeLists.txt.j2 by dcarc-gen 0.1.0, spec sha256 a5058fcbb130b2a0ab46f6bdeaf14b34be929203a12366839ead72492e7c1132; do not edit
# Static and shared library of this controller.
#   cmake -S . -B build && cmake --build build
# Cross-compiling (e.g. Cortex-M): pass a toolchain file, and skip the shared library:
#   cmake -S . -B build -DCMAKE_TOOLCHAIN_FILE=arm-none-eabi.cmake -DDCARC_LINEAR_MOTOR_FORCE_SHARED=OFF
cmake_minimum_required(VERSION 3.13)
project(dcarc_linear_motor_force C)

option(DCARC_LINEAR_MOTOR_FORCE_SHARED "Build the shared library as well" ON)
set(DCARC_LINEAR_MOTOR_FORCE_SOURCES dcarc_linear_motor_force.c dcarc_linear_motor_force_kernel.c)

add_library(dcarc_linear_motor_force_static STATIC ${DCARC_LINEAR_MOTOR_FORCE_SOURCES})
set_target_properties(dcarc_linear_motor_force_static PROPERTIES OUTPUT_NAME dcarc_linear_motor_force C_STANDARD 99
                      C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
target_include_directories(dcarc_linear_motor_force_static PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
if(NOT MSVC)
  target_compile_options(dcarc_linear_motor_force_static PRIVATE -Wall -Wextra -pedantic)
  target_link_libraries(dcarc_linear_motor_force_static PUBLIC m)
endif()

if(DCARC_LINEAR_MOTOR_FORCE_SHARED)
  add_library(dcarc_linear_motor_force_shared SHARED ${DCARC_LINEAR_MOTOR_FORCE_SOURCES})
  set_target_properties(dcarc_linear_motor_force_shared PROPERTIES OUTPUT_NAME dcarc_linear_motor_force C_STANDARD 99
                        C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
  target_include_directories(dcarc_linear_motor_force_shared PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
  if(NOT MSVC)
    target_compile_options(dcarc_linear_motor_force_shared PRIVATE -Wall -Wextra -pedantic)
    target_link_libraries(dcarc_linear_motor_force_shared PUBLIC m)
  endif()
endif()
