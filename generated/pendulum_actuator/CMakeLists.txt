# generated from templates/CMakeLists.txt.j2 by dcarc-gen 0.1.0, spec sha256 fca426a48ad9c7f66c761a42f4ebaea8c5ac5eb3084e879954f0a7e816b1deed; do not edit
# Static and shared library of this controller.
#   cmake -S . -B build && cmake --build build
# Cross-compiling (e.g. Cortex-M): pass a toolchain file, and skip the shared library:
#   cmake -S . -B build -DCMAKE_TOOLCHAIN_FILE=arm-none-eabi.cmake -DDCARC_PENDULUM_ACTUATOR_SHARED=OFF
cmake_minimum_required(VERSION 3.13)
project(dcarc_pendulum_actuator C)

option(DCARC_PENDULUM_ACTUATOR_SHARED "Build the shared library as well" ON)
set(DCARC_PENDULUM_ACTUATOR_SOURCES dcarc_pendulum_actuator.c dcarc_pendulum_actuator_kernel.c)

add_library(dcarc_pendulum_actuator_static STATIC ${DCARC_PENDULUM_ACTUATOR_SOURCES})
set_target_properties(dcarc_pendulum_actuator_static PROPERTIES OUTPUT_NAME dcarc_pendulum_actuator C_STANDARD 99
                      C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
target_include_directories(dcarc_pendulum_actuator_static PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
if(NOT MSVC)
  target_compile_options(dcarc_pendulum_actuator_static PRIVATE -Wall -Wextra -pedantic)
  target_link_libraries(dcarc_pendulum_actuator_static PUBLIC m)
endif()

if(DCARC_PENDULUM_ACTUATOR_SHARED)
  add_library(dcarc_pendulum_actuator_shared SHARED ${DCARC_PENDULUM_ACTUATOR_SOURCES})
  set_target_properties(dcarc_pendulum_actuator_shared PROPERTIES OUTPUT_NAME dcarc_pendulum_actuator C_STANDARD 99
                        C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
  target_include_directories(dcarc_pendulum_actuator_shared PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
  if(NOT MSVC)
    target_compile_options(dcarc_pendulum_actuator_shared PRIVATE -Wall -Wextra -pedantic)
    target_link_libraries(dcarc_pendulum_actuator_shared PUBLIC m)
  endif()
endif()
