# generated from templates/CMakeLists.txt.j2 by dcarc-gen 0.1.0, spec sha256 f7c5c17915860109733bcdbced93dd5e0c31b20b0b50000b067667ff43074891; do not edit
# Static and shared library of this controller.
#   cmake -S . -B build && cmake --build build
# Cross-compiling (e.g. Cortex-M): pass a toolchain file, and skip the shared library:
#   cmake -S . -B build -DCMAKE_TOOLCHAIN_FILE=arm-none-eabi.cmake -DDCARC_PENDULUM_ACTUATOR_SHARED=OFF
cmake_minimum_required(VERSION 3.13)
project(dcarc_pendulum_actuator C)

option(DCARC_PENDULUM_ACTUATOR_SHARED "Build the shared library as well" ON)
set(DCARC_PENDULUM_ACTUATOR_SOURCES dcarc_pendulum_actuator.c)

set(DCARC_PENDULUM_ACTUATOR_KINDS static)
if(DCARC_PENDULUM_ACTUATOR_SHARED)
  list(APPEND DCARC_PENDULUM_ACTUATOR_KINDS shared)
endif()
foreach(kind IN LISTS DCARC_PENDULUM_ACTUATOR_KINDS)
  string(TOUPPER ${kind} KIND)
  add_library(dcarc_pendulum_actuator_${kind} ${KIND} ${DCARC_PENDULUM_ACTUATOR_SOURCES})
  set_target_properties(dcarc_pendulum_actuator_${kind} PROPERTIES OUTPUT_NAME dcarc_pendulum_actuator C_STANDARD 99
                        C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
  target_include_directories(dcarc_pendulum_actuator_${kind} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
  if(NOT MSVC)
    target_compile_options(dcarc_pendulum_actuator_${kind} PRIVATE -Wall -Wextra -pedantic)
    target_link_libraries(dcarc_pendulum_actuator_${kind} PUBLIC m)
  endif()
endforeach()
