# generated from templates/CMakeLists.txt.j2 by dcarc-gen 0.1.0, spec sha256 54c7a7c797cd73a68bed6c8cd3abae8c4cae52cea98f023c2392118f4537d13b; do not edit
# Static and shared library of this controller.
#   cmake -S . -B build && cmake --build build
# Cross-compiling (e.g. Cortex-M): pass a toolchain file, and skip the shared library:
#   cmake -S . -B build -DCMAKE_TOOLCHAIN_FILE=arm-none-eabi.cmake -DDCARC_FIRST_ORDER_SHARED=OFF
cmake_minimum_required(VERSION 3.13)
project(dcarc_first_order C)

option(DCARC_FIRST_ORDER_SHARED "Build the shared library as well" ON)
set(DCARC_FIRST_ORDER_SOURCES dcarc_first_order.c dcarc_first_order_kernel.c)

add_library(dcarc_first_order_static STATIC ${DCARC_FIRST_ORDER_SOURCES})
set_target_properties(dcarc_first_order_static PROPERTIES OUTPUT_NAME dcarc_first_order C_STANDARD 99
                      C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
target_include_directories(dcarc_first_order_static PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
if(NOT MSVC)
  target_compile_options(dcarc_first_order_static PRIVATE -Wall -Wextra -pedantic)
  target_link_libraries(dcarc_first_order_static PUBLIC m)
endif()

if(DCARC_FIRST_ORDER_SHARED)
  add_library(dcarc_first_order_shared SHARED ${DCARC_FIRST_ORDER_SOURCES})
  set_target_properties(dcarc_first_order_shared PROPERTIES OUTPUT_NAME dcarc_first_order C_STANDARD 99
                        C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
  target_include_directories(dcarc_first_order_shared PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
  if(NOT MSVC)
    target_compile_options(dcarc_first_order_shared PRIVATE -Wall -Wextra -pedantic)
    target_link_libraries(dcarc_first_order_shared PUBLIC m)
  endif()
endif()
