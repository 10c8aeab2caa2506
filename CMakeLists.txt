cmake_minimum_required(VERSION 3.25)
project(antenna_autoalign VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

list(APPEND CMAKE_MODULE_PATH ${PROJECT_SOURCE_DIR}/cmake)
include(Warnings)

# libFuzzer targets (fuzz/): clang only, built by the `fuzz` preset.
option(AA_FUZZ "Build the libFuzzer targets in fuzz/ (clang; see the fuzz preset)" OFF)

# One project, two kinds of build. Host presets (default, asan, fuzz): the
# firmware, the simulator's board, the simulator, gateway, tools and tests.
# The cortex-m4 preset (hal/cortex_m4/toolchain-arm-none-eabi.cmake): the
# same aa_firmware and aa_lcmtypes_c targets, cross-compiled, and the images
# of the boards in hal/cortex_m4 and hal/pil; nothing that needs the host's
# libraries (Eigen, LCM's runtime, GTest, ...) is configured there.
if(CMAKE_CROSSCOMPILING)
  set(AA_HOST OFF)
  # Size first: -Os, link-time optimisation (aa_cm4_image links with -flto:
  # 58.9 KB of text without it, 52.5 KB with it), every function and object
  # in its own section for --gc-sections. -ffat-lto-objects: the objects and
  # libaa_firmware.a also hold machine code, which tools/build-cortex-m4.sh
  # disassembles for its no-FPU check.
  add_compile_options(-Os -flto -ffat-lto-objects -ffunction-sections -fdata-sections)
else()
  set(AA_HOST ON)
endif()

# LCM from the project's .venv (tools/setup.sh) unless lcm_DIR says otherwise;
# a cross build takes only its lcm-gen program and its lcm_coretypes.h.
file(GLOB aa_venv_lcm_dirs ${PROJECT_SOURCE_DIR}/.venv/lib/python3*/site-packages/lib/lcm/cmake)
if(AA_HOST)
  find_package(lcm CONFIG REQUIRED HINTS ${aa_venv_lcm_dirs})
else()
  # The package is the host's (64-bit): its version file would refuse a
  # 32-bit target, and none of its libraries is linked here.
  block(PROPAGATE LCM_USE_FILE)
    unset(CMAKE_SIZEOF_VOID_P)
    find_package(lcm CONFIG REQUIRED HINTS ${aa_venv_lcm_dirs} NO_CMAKE_FIND_ROOT_PATH)
  endblock()
endif()
include(${LCM_USE_FILE})
if(AA_HOST)
  find_package(Java 11 REQUIRED COMPONENTS Development)
  include(UseJava)
  find_package(Python3 REQUIRED COMPONENTS Interpreter)
  find_package(Eigen3 3.4 REQUIRED NO_MODULE)
  find_package(GTest REQUIRED)
  find_package(CLI11 REQUIRED)
  find_package(nlohmann_json 3 REQUIRED)
  find_package(benchmark REQUIRED)
  find_package(tomlplusplus 3 REQUIRED)
endif()

if(AA_HOST AND AA_LTO_ACTIVE AND AA_SIM_PGO AND NOT AA_PGO_GENERATE_DIR)
  include(SimPgo)
endif()

enable_testing()

add_subdirectory(lcmtypes)
add_subdirectory(hal)
add_subdirectory(firmware)
if(AA_HOST)
  add_subdirectory(ground)
  add_subdirectory(sim)
  add_subdirectory(gateway)
  add_subdirectory(tools)
  add_subdirectory(tests)
  if(AA_FUZZ)
    if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
      message(FATAL_ERROR "AA_FUZZ needs clang (libFuzzer): use the fuzz preset")
    endif()
    add_subdirectory(fuzz)
  endif()
endif()
