# Cross build of the firmware for a bare-metal Cortex-M4F with
# arm-none-eabi-g++ (gcc-arm-none-eabi, libnewlib-arm-none-eabi and
# libstdc++-arm-none-eabi-dev from tools/setup.sh) and the checks of the image:
# no heap, no exception/RTTI support, no floating point. Prints text/data/bss.
# The image is built out of tree, in its own CMake build: build/cortex-m4/.
get_target_property(aa_lcm_include lcm-coretypes INTERFACE_INCLUDE_DIRECTORIES)
list(GET aa_lcm_include 0 aa_lcm_include)
add_test(NAME firmware.cortex_m4_build
         COMMAND ${PROJECT_SOURCE_DIR}/tools/build-cortex-m4.sh ${PROJECT_BINARY_DIR}/cortex-m4
                 --lcm-gen $<TARGET_FILE:lcm-gen> --lcm-include ${aa_lcm_include})
# It also builds fw-pil.elf, which the pil.* tests run (tests/CMakeLists.txt).
set_tests_properties(firmware.cortex_m4_build PROPERTIES TIMEOUT 300 LABELS cross FIXTURES_SETUP cortex_m4_image)
