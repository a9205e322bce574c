# Cortex-M4F bare metal (GNU Arm Embedded, newlib-nano): single-precision FPU,
# hard-float ABI, no exceptions or RTTI. For the core-only build (tests are
# off by default on bare metal; the firmware label runs the code under
# qemu-arm instead):
#   cmake -S . -B build/m4 -DPROBECAL_CORE_ONLY=ON \
#     -DCMAKE_TOOLCHAIN_FILE=cmake/toolchains/arm-none-eabi-cortex-m4f.cmake
# Debian: gcc-arm-none-eabi, libstdc++-arm-none-eabi-newlib.
set(CMAKE_SYSTEM_NAME Generic)
set(CMAKE_SYSTEM_PROCESSOR cortex-m4)

set(CMAKE_C_COMPILER arm-none-eabi-gcc)
set(CMAKE_CXX_COMPILER arm-none-eabi-g++)
set(CMAKE_ASM_COMPILER arm-none-eabi-gcc)
# No linker script here: the firmware supplies its own. try_compile builds a
# static library instead of an executable that could not link without one.
set(CMAKE_TRY_COMPILE_TARGET_TYPE STATIC_LIBRARY)

set(_probecal_m4 "-mcpu=cortex-m4 -mthumb -mfpu=fpv4-sp-d16 -mfloat-abi=hard")
set(CMAKE_C_FLAGS_INIT "${_probecal_m4}")
set(CMAKE_CXX_FLAGS_INIT "${_probecal_m4} -fno-exceptions -fno-rtti")
set(CMAKE_ASM_FLAGS_INIT "${_probecal_m4}")
set(CMAKE_EXE_LINKER_FLAGS_INIT "--specs=nano.specs")

set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)
