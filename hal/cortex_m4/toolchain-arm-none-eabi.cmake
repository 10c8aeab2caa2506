# CMake toolchain for the bare-metal Cortex-M4F port: GNU Arm Embedded
# (Debian's gcc-arm-none-eabi + libnewlib-arm-none-eabi +
# libstdc++-arm-none-eabi-dev, installed by tools/setup.sh).
set(CMAKE_SYSTEM_NAME Generic)
set(CMAKE_SYSTEM_PROCESSOR cortex-m4)

set(CMAKE_C_COMPILER arm-none-eabi-gcc)
set(CMAKE_CXX_COMPILER arm-none-eabi-g++)
set(CMAKE_ASM_COMPILER arm-none-eabi-gcc)
set(CMAKE_OBJDUMP arm-none-eabi-objdump)
set(CMAKE_SIZE arm-none-eabi-size)

# The compiler checks build a static library: no start files or syscalls needed.
set(CMAKE_TRY_COMPILE_TARGET_TYPE STATIC_LIBRARY)

# Cortex-M4 with its single-precision FPU, hard-float ABI (the multilib every
# STM32F4-class part uses). Used on compile and link lines, so the driver also
# picks the matching newlib/libgcc multilib (thumb/v7e-m+fp/hard).
# The FPU flags only choose that ABI and multilib: the firmware computes in
# fixed point and has no floating point at all, on the control path or off
# it; tools/build-cortex-m4.sh fails the build on any VFP instruction in the
# firmware's objects, the boards' objects (hal/) or fw.elf.
set(AA_CPU_FLAGS "-mcpu=cortex-m4 -mthumb -mfloat-abi=hard -mfpu=fpv4-sp-d16")
set(CMAKE_C_FLAGS_INIT "${AA_CPU_FLAGS}")
set(CMAKE_CXX_FLAGS_INIT "${AA_CPU_FLAGS}")
set(CMAKE_ASM_FLAGS_INIT "${AA_CPU_FLAGS}")

# Nothing of the host may leak in.
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)
