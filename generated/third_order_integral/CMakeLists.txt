# generated from templates/CMakeLists.txt.j2 by dcarc-gen 0.1.0, spec sha256 609525d48754f896b4300a1dac5c0064dff8df1506af11f1a689f5093eba24c5; do not edit
# Static and shared library of this controller.
#   cmake -S . -B build && cmake --build build
# Cross-compiling (e.g. Cortex-M): pass a toolchain file, and skip the shared library:
#   cmake -S . -B build -DCMAKE_TOOLCHAIN_FILE=arm-none-eabi.cmake -DDCARC_THIRD_ORDER_INTEGRAL_SHARED=OFF
cmake_minimum_required(VERSION 3.13)
project(dcarc_third_order_integral C)

option(DCARC_THIRD_ORDER_INTEGRAL_SHARED "Build the shared library as well" ON)
set(DCARC_THIRD_ORDER_INTEGRAL_SOURCES dcarc_third_order_integral.c)

set(DCARC_THIRD_ORDER_INTEGRAL_KINDS static)
if(DCARC_THIRD_ORDER_INTEGRAL_SHARED)
  list(APPEND DCARC_THIRD_ORDER_INTEGRAL_KINDS shared)
endif()
foreach(kind IN LISTS DCARC_THIRD_ORDER_INTEGRAL_KINDS)
  string(TOUPPER ${kind} KIND)
  add_library(dcarc_third_order_integral_${kind} ${KIND} ${DCARC_THIRD_ORDER_INTEGRAL_SOURCES})
  set_target_properties(dcarc_third_order_integral_${kind} PROPERTIES OUTPUT_NAME dcarc_third_order_integral C_STANDARD 99
                        C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
  target_include_directories(dcarc_third_order_integral_${kind} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
  if(NOT MSVC)
    target_compile_options(dcarc_third_order_integral_${kind} PRIVATE -Wall -Wextra -pedantic)
    target_link_libraries(dcarc_third_order_integral_${kind} PUBLIC m)
  endif()
endforeach()
