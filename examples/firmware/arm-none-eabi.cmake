# CMake toolchain file for the generated CMakeLists.txt on Cortex-M4 (hard float):
#   cmake -S gen/linear_motor -B build-m4 -DCMAKE_TOOLCHAIN_FILE=examples/firmware/arm-none-eabi.cmake \
#         -DDCARC_LINEAR_MOTOR_SHARED=OFF
set(CMAKE_SYSTEM_NAME Generic)
set(CMAKE_SYSTEM_PROCESSOR arm)
set(CMAKE_C_COMPILER arm-none-eabi-gcc)
set(CMAKE_TRY_COMPILE_TARGET_TYPE STATIC_LIBRARY)
set(CMAKE_C_FLAGS_INIT "-mcpu=cortex-m4 -mthumb -mfloat-abi=hard -mfpu=fpv4-sp-d16")
