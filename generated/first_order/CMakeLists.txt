# generated from templates/CMakeLists.txt.j2 by dcarc-gen 0.1.0, spec sha256 48fe2912d379d3268750ef61d8c5617ac198ae6d86456e365bbdb351bf19c80b; do not edit
# Static and shared library of this controller.
#   cmake -S . -B build && cmake --build build
# Cross-compiling (e.g. Cortex-M): pass a toolchain file, and skip the shared library:
#   cmake -S . -B build -DCMAKE_TOOLCHAIN_FILE=arm-none-eabi.cmake -DDCARC_FIRST_ORDER_SHARED=OFF
cmake_minimum_required(VERSION 3.13)
project(dcarc_first_order C)

option(DCARC_FIRST_ORDER_SHARED "Build the shared library as well" ON)
set(DCARC_FIRST_ORDER_SOURCES dcarc_first_order.c)

set(DCARC_FIRST_ORDER_KINDS static)
if(DCARC_FIRST_ORDER_SHARED)
  list(APPEND DCARC_FIRST_ORDER_KINDS shared)
endif()
foreach(kind IN LISTS DCARC_FIRST_ORDER_KINDS)
  string(TOUPPER ${kind} KIND)
  add_library(dcarc_first_order_${kind} ${KIND} ${DCARC_FIRST_ORDER_SOURCES})
  set_target_properties(dcarc_first_order_${kind} PROPERTIES OUTPUT_NAME dcarc_first_order C_STANDARD 99
                        C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
  target_include_directories(dcarc_first_order_${kind} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
  if(NOT MSVC)
    target_compile_options(dcarc_first_order_${kind} PRIVATE -Wall -Wextra -pedantic)
    target_link_libraries(dcarc_first_order_${kind} PUBLIC m)
  endif()
endforeach()
