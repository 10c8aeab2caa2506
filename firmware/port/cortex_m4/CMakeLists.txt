# Cross build of the firmware for a bare-metal Cortex-M4F: a project of its
# own, configured with toolchain-arm-none-eabi.cmake by
# tools/build-cortex-m4.sh (which also runs the checks on the result).
#
#   fw.elf   firmware/src + this port, linked without libstdc++, libsupc++,
#            start files or syscalls: only newlib-nano's string functions and
#            libgcc's 64-bit division. fw.map next to it.
#   fw-selftest.elf  its boot test under QEMU (selftest.cpp).
cmake_minimum_required(VERSION 3.25)
project(aa_firmware_cortex_m4 LANGUAGES C CXX)

if(NOT CMAKE_CROSSCOMPILING)
  message(FATAL_ERROR "configure with -DCMAKE_TOOLCHAIN_FILE=${CMAKE_CURRENT_SOURCE_DIR}/toolchain-arm-none-eabi.cmake")
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_C_STANDARD 99)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

get_filename_component(AA_ROOT ${CMAKE_CURRENT_SOURCE_DIR}/../../.. ABSOLUTE)
include(${AA_ROOT}/cmake/Warnings.cmake)  # aa_firmware_flags: the host's firmware flags

set(AA_LCM_GEN "" CACHE FILEPATH "lcm-gen program")
set(AA_LCM_INCLUDE_DIR "" CACHE PATH "directory holding lcm/lcm_coretypes.h")
if(NOT EXISTS "${AA_LCM_GEN}" OR NOT EXISTS "${AA_LCM_INCLUDE_DIR}/lcm/lcm_coretypes.h")
  message(FATAL_ERROR "AA_LCM_GEN='${AA_LCM_GEN}' / AA_LCM_INCLUDE_DIR='${AA_LCM_INCLUDE_DIR}' not found (tools/setup.sh)")
endif()

# Size first, every function and object in its own section for --gc-sections.
set(cm4_opt -Os -ffunction-sections -fdata-sections)

# ---- LCM C types (lcm-gen's C output, as the host's aa_lcmtypes_c) ------------
file(GLOB lcm_files CONFIGURE_DEPENDS ${AA_ROOT}/lcmtypes/*.lcm)
set(gen_dir ${CMAKE_CURRENT_BINARY_DIR}/lcmgen)
set(lcm_c_sources "")
set(lcm_c_headers "")
foreach(f ${lcm_files})
  file(STRINGS ${f} package_line REGEX "^[ \t]*package[ \t]+[A-Za-z0-9_]+[ \t]*;")
  string(REGEX REPLACE "^[ \t]*package[ \t]+([A-Za-z0-9_]+).*" "\\1" package "${package_line}")
  get_filename_component(type ${f} NAME_WE)
  list(APPEND lcm_c_sources ${gen_dir}/${package}_${type}.c)
  list(APPEND lcm_c_headers ${gen_dir}/${package}_${type}.h)
endforeach()
add_custom_command(
  OUTPUT ${lcm_c_sources} ${lcm_c_headers}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${gen_dir}
  COMMAND ${AA_LCM_GEN} --c --c-no-pubsub --c-cpath ${gen_dir} --c-hpath ${gen_dir} ${lcm_files}
  DEPENDS ${lcm_files}
  COMMENT "lcm-gen --c for the Cortex-M4 build"
  VERBATIM)
add_library(cm4_lcmtypes STATIC ${lcm_c_sources} ${lcm_c_headers})
target_include_directories(cm4_lcmtypes SYSTEM PUBLIC ${gen_dir} ${AA_LCM_INCLUDE_DIR})
target_compile_options(cm4_lcmtypes PRIVATE ${cm4_opt})

# ---- The firmware: the same sources and flags as the host's aa_firmware ------
file(GLOB fw_sources CONFIGURE_DEPENDS ${AA_ROOT}/firmware/src/*.cpp)
add_library(cm4_firmware STATIC ${fw_sources})
target_include_directories(cm4_firmware PUBLIC ${AA_ROOT}/firmware/include ${AA_ROOT}/hal/include)
target_link_libraries(cm4_firmware PUBLIC cm4_lcmtypes)
aa_firmware_flags(cm4_firmware)  # -Wall -Wextra -Wpedantic -Werror -Wconversion ... -fno-exceptions -fno-rtti
target_compile_options(cm4_firmware PRIVATE ${cm4_opt} -fstack-usage)

# ---- The images ---------------------------------------------------------------------
#   fw.elf           the firmware image (main.cpp)
#   fw-selftest.elf  the same with selftest.cpp's main(): a scripted session
#                    reported over semihosting, run under QEMU (mps2-an386)
add_library(cm4_port OBJECT startup.cpp board.cpp)
target_link_libraries(cm4_port PUBLIC cm4_firmware)
aa_firmware_flags(cm4_port)
target_compile_options(cm4_port PRIVATE ${cm4_opt} -fstack-usage)

set(linker_script ${CMAKE_CURRENT_SOURCE_DIR}/cortex_m4.ld)
function(cm4_image name main_source)
  add_executable(${name} ${main_source})
  set_target_properties(${name} PROPERTIES SUFFIX .elf LINK_DEPENDS ${linker_script})
  aa_firmware_flags(${name})
  target_compile_options(${name} PRIVATE ${cm4_opt} -fstack-usage)
  # -nostdlib: no crt0/crti/crtbegin, no libstdc++/libsupc++ (so no operator
  # new, __cxa_*, personality routines or RTTI support can be resolved) and
  # no libnosys (no _sbrk: a reachable malloc does not link). What is left is
  # spelled out: newlib-nano for mem*/str*, libgcc for 64-bit division.
  target_link_options(${name} PRIVATE
    -nostdlib -T ${linker_script}
    -Wl,--gc-sections -Wl,-Map=${CMAKE_CURRENT_BINARY_DIR}/${name}.map -Wl,--cref
    -Wl,--print-memory-usage -Wl,--fatal-warnings)
  target_link_libraries(${name} PRIVATE cm4_port cm4_firmware cm4_lcmtypes -Wl,--start-group c_nano gcc -Wl,--end-group)
endfunction()
cm4_image(fw main.cpp)
cm4_image(fw-selftest selftest.cpp)

# ---- Processor in the loop (docs/pil.md) ---------------------------------------
#   fw-pil.elf  the same firmware on PilBoard: every HAL interface backed by
#               the UART link to the host's simulated plant (aa-sim --board qemu)
add_library(cm4_pil OBJECT pil_board.cpp ${AA_ROOT}/hal/pil/src/wire.cpp)
target_include_directories(cm4_pil PUBLIC ${AA_ROOT}/hal/pil/include)
target_link_libraries(cm4_pil PUBLIC cm4_firmware)
aa_firmware_flags(cm4_pil)
target_compile_options(cm4_pil PRIVATE ${cm4_opt} -fstack-usage)
cm4_image(fw-pil pil_main.cpp)
target_link_libraries(fw-pil PRIVATE cm4_pil)
