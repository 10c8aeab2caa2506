# Warnings as errors on our own code (not on generated or third-party code).
# Firmware targets add -Wconversion and the embedded flags on top of this.
function(aa_strict_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Werror)
endfunction()

function(aa_firmware_flags target)
  aa_strict_warnings(${target})
  target_compile_options(${target} PRIVATE
    -Wconversion -Wsign-conversion -Wshadow -Wdouble-promotion
    $<$<COMPILE_LANGUAGE:CXX>:-fno-exceptions -fno-rtti>)
endfunction()

# Link-time optimisation of the simulator's loop (issue 14: aa-sim and
# aa-bench, 12 % fewer instructions a step, 18 % less CPU time). The
# libraries on that loop compile with -ffat-lto-objects: GCC's IR beside
# the usual machine code. A program that sets AA_LTO_LINK (aa_lto_program)
# links them with -flto; every other one (the tests, the gateway, tools)
# gets -fno-lto from them and links the machine code as before, so a test's
# link stays an ordinary link. GCC only (clang 14 has no fat objects), and
# not with sanitizers (AA_SIM_LTO=OFF in the asan preset).
option(AA_SIM_LTO "link aa-sim and aa-bench with link-time optimisation (GCC host builds)" ON)
set(AA_LTO_ACTIVE OFF)
if(AA_SIM_LTO AND NOT CMAKE_CROSSCOMPILING AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  set(AA_LTO_ACTIVE ON)
endif()

function(aa_lto_objects target)
  if(AA_LTO_ACTIVE)
    target_compile_options(${target} PRIVATE -flto=auto -ffat-lto-objects)
    target_link_options(${target} INTERFACE $<IF:$<BOOL:$<TARGET_PROPERTY:AA_LTO_LINK>>,-flto=auto,-fno-lto>)
  endif()
endfunction()

function(aa_lto_program target)
  if(AA_LTO_ACTIVE)
    set_target_properties(${target} PROPERTIES AA_LTO_LINK ON)
    target_compile_options(${target} PRIVATE -flto=auto)
    target_link_options(${target} PRIVATE -flto=auto)
  endif()
endfunction()
