# The bare-metal Cortex-M4F board (cortex-m4 preset only): start-up code, the
# linker script, the core peripherals (SysTick, DWT) and a board whose own
# peripherals are register stubs (board.hpp). Its images:
#   fw.elf           the firmware on CortexM4Board (main.cpp); fw.map beside it
#   fw-selftest.elf  the same with selftest.cpp's main(): a scripted session
#                    reported over semihosting, run under QEMU (mps2-an386)
# hal/pil links its image, fw-pil.elf, with aa_cm4_image too.
add_library(aa_hal_cortex_m4 OBJECT startup.cpp board.cpp libc_min.cpp)
# The C library functions: machine code, not link-time IR (the compiler's own
# calls to memset and memcpy appear only after link-time optimisation, when an
# IR definition nothing named has already been dropped), and no loop of them
# turned into a call to themselves.
set_source_files_properties(libc_min.cpp PROPERTIES COMPILE_OPTIONS "-fno-lto;-fno-tree-loop-distribute-patterns")
target_include_directories(aa_hal_cortex_m4 PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(aa_hal_cortex_m4 PUBLIC aa_firmware)
aa_firmware_flags(aa_hal_cortex_m4)

# aa_cm4_image(name main_source [board_library...]): ${name}.elf and
# ${name}.map in the build directory's top, from main_source, the start-up
# code and the firmware.
function(aa_cm4_image name main_source)
  set(linker_script ${CMAKE_CURRENT_FUNCTION_LIST_DIR}/cortex_m4.ld)
  add_executable(${name} ${main_source})
  set_target_properties(${name} PROPERTIES SUFFIX .elf LINK_DEPENDS ${linker_script}
                        RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
  aa_firmware_flags(${name})
  # -nostdlib: no crt0/crti/crtbegin, no libstdc++/libsupc++ (so no operator
  # new, __cxa_*, personality routines or RTTI support can be resolved) and
  # no libnosys (no _sbrk: a reachable malloc does not link). What is left is
  # spelled out: newlib-nano for mem*/str*, libgcc for 64-bit division.
  # -flto: the whole image optimised as one unit (-flto-partition=one: one
  # unit, 0.2 KB smaller than the default partitions); -fstack-usage then
  # writes ${name}.elf.ltrans0.ltrans.su, the frames tools/build-cortex-m4.sh
  # reports. --undefined=main: Reset_Handler's "bl main" is inline assembly,
  # which the link-time optimiser does not see. -fno-ipa-cp-clone
  # -fno-ipa-sra: no specialised copies of functions for their constant or
  # split arguments (24 B smaller).
  target_link_options(${name} PRIVATE
    -Os -fno-ipa-cp-clone -fno-ipa-sra -flto -flto-partition=one -fstack-usage -Wl,--undefined=main
    -nostdlib -T ${linker_script}
    -Wl,--gc-sections -Wl,-Map=${PROJECT_BINARY_DIR}/${name}.map -Wl,--cref
    -Wl,--print-memory-usage -Wl,--fatal-warnings)
  target_link_libraries(${name} PRIVATE aa_hal_cortex_m4 ${ARGN} aa_firmware aa_lcmtypes_c
                        -Wl,--start-group c_nano gcc -Wl,--end-group)
endfunction()

aa_cm4_image(fw main.cpp)
aa_cm4_image(fw-selftest selftest.cpp)
