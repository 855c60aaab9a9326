# generated from templates/CMakeLists.txt.j2 by dcarc-gen 0.1.0, spec sha256 2b210bb89e386e41f0ed658a3650cf95ab2426302a3cb80feaf7dcc329185cc7; do not edit
# Static and shared library of this controller.
#   cmake -S . -B build && cmake --build build
# Cross-compiling (e.g. Cortex-M): pass a toolchain file, and skip the shared library:
#   cmake -S . -B build -DCMAKE_TOOLCHAIN_FILE=arm-none-eabi.cmake -DDCARC_THIRD_ORDER_INTEGRAL_SHARED=OFF
cmake_minimum_required(VERSION 3.13)
project(dcarc_third_order_integral C)

option(DCARC_THIRD_ORDER_INTEGRAL_SHARED "Build the shared library as well" ON)
set(DCARC_THIRD_ORDER_INTEGRAL_SOURCES dcarc_third_order_integral.c dcarc_third_order_integral_kernel.c)

add_library(dcarc_third_order_integral_static STATIC ${DCARC_THIRD_ORDER_INTEGRAL_SOURCES})
set_target_properties(dcarc_third_order_integral_static PROPERTIES OUTPUT_NAME dcarc_third_order_integral C_STANDARD 99
                      C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
target_include_directories(dcarc_third_order_integral_static PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
if(NOT MSVC)
  target_compile_options(dcarc_third_order_integral_static PRIVATE -Wall -Wextra -pedantic)
  target_link_libraries(dcarc_third_order_integral_static PUBLIC m)
endif()

if(DCARC_THIRD_ORDER_INTEGRAL_SHARED)
  add_library(dcarc_third_order_integral_shared SHARED ${DCARC_THIRD_ORDER_INTEGRAL_SOURCES})
  set_target_properties(dcarc_third_order_integral_shared PROPERTIES OUTPUT_NAME dcarc_third_order_integral C_STANDARD 99
                        C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
  target_include_directories(dcarc_third_order_integral_shared PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
  if(NOT MSVC)
    target_compile_options(dcarc_third_order_integral_shared PRIVATE -Wall -Wextra -pedantic)
    target_link_libraries(dcarc_third_order_integral_shared PUBLIC m)
  endif()
endif()
