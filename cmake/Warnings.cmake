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

# Profile-guided optimisation of the same code (AA_SIM_PGO, GCC, with LTO;
# cmake/SimPgo.cmake): the build first builds aa-bench and aa-sim
# instrumented in a tree of its own (build/pgo-train, AA_PGO_GENERATE_DIR
# set), runs them on the default scenario, and then compiles the loop's
# libraries and the two programs with that profile. The code's arithmetic
# is the same (no fast-math: every double and every output bit for bit as
# without); only the layout, inlining and branch order follow the profile.
# The profile's file names are relative to each tree (-fprofile-prefix-path),
# so the training tree's counts reach this tree's objects.
option(AA_SIM_PGO "profile-guided optimisation of aa-sim and aa-bench's loop (GCC host builds with AA_SIM_LTO)" OFF)
set(AA_PGO_GENERATE_DIR "" CACHE PATH "internal: the training tree's profile directory (set by cmake/SimPgo.cmake)")
set(AA_PGO_FLAGS "")
set(AA_PGO_LINK_FLAGS "")
if(AA_LTO_ACTIVE AND AA_PGO_GENERATE_DIR)
  set(AA_PGO_FLAGS -fprofile-generate=${AA_PGO_GENERATE_DIR} -fprofile-update=single
                   -fprofile-prefix-path=${PROJECT_BINARY_DIR})
  set(AA_PGO_LINK_FLAGS -fprofile-generate=${AA_PGO_GENERATE_DIR})
elseif(AA_LTO_ACTIVE AND AA_SIM_PGO)
  set(AA_PGO_USE_DIR ${PROJECT_BINARY_DIR}/pgo-profile)
  # Code the training did not run stays optimised as without a profile;
  # a source changed since the training (an incremental build) compiles
  # with the counts that still match, or none.
  set(AA_PGO_FLAGS -fprofile-use=${AA_PGO_USE_DIR} -fprofile-partial-training
                   -fprofile-prefix-path=${PROJECT_BINARY_DIR} -Wno-missing-profile -Wno-coverage-mismatch)
endif()

function(aa_pgo target)
  if(AA_PGO_FLAGS)
    target_compile_options(${target} PRIVATE ${AA_PGO_FLAGS})
    if(AA_PGO_LINK_FLAGS)
      target_link_options(${target} INTERFACE ${AA_PGO_LINK_FLAGS})
    endif()
    if(AA_SIM_PGO AND NOT AA_PGO_GENERATE_DIR)
      add_dependencies(${target} aa_pgo_profile)
    endif()
  endif()
endfunction()

function(aa_lto_objects target)
  if(AA_LTO_ACTIVE)
    target_compile_options(${target} PRIVATE -flto=auto -ffat-lto-objects)
    target_link_options(${target} INTERFACE $<IF:$<BOOL:$<TARGET_PROPERTY:AA_LTO_LINK>>,-flto=auto,-fno-lto>)
    aa_pgo(${target})
  endif()
endfunction()

function(aa_lto_program target)
  if(AA_LTO_ACTIVE)
    set_target_properties(${target} PROPERTIES AA_LTO_LINK ON)
    target_compile_options(${target} PRIVATE -flto=auto)
    target_link_options(${target} PRIVATE -flto=auto)
    aa_pgo(${target})
  endif()
endfunction()
