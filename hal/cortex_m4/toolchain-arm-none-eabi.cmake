# CMake toolchain for the bare-metal Cortex-M4 port: GNU Arm Embedded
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

# Cortex-M4, soft-float ABI (the thumb/v7e-m/nofp newlib/libgcc multilib,
# picked by the driver from these flags on compile and link lines). The
# firmware computes in fixed point and has no floating point at all, so the
# FPU would be used only for moving integers: with link-time optimisation
# (the top CMakeLists.txt) and the hard-float ABI, GCC stored 64-bit zeros
# through d8. The soft-float ABI gives the compiler no VFP register to use,
# so the image runs on an M4 with or without an FPU (an M4F then leaves it
# off: no CPACR set-up, no lazy FP stacking on interrupts).
# tools/build-cortex-m4.sh fails the build on any VFP instruction in the
# firmware's objects, the boards' objects (hal/) or fw.elf.
set(AA_CPU_FLAGS "-mcpu=cortex-m4 -mthumb -mfloat-abi=soft")
set(CMAKE_C_FLAGS_INIT "${AA_CPU_FLAGS}")
set(CMAKE_CXX_FLAGS_INIT "${AA_CPU_FLAGS}")
set(CMAKE_ASM_FLAGS_INIT "${AA_CPU_FLAGS}")

# Nothing of the host may leak in.
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)
