# Cross build of the firmware for a bare-metal Cortex-M4F with
# arm-none-eabi-g++ (gcc-arm-none-eabi, libnewlib-arm-none-eabi and
# libstdc++-arm-none-eabi-dev from tools/setup.sh) and the checks of the image:
# no heap, no exception/RTTI support, no floating point; the boot test on QEMU.
# Prints text/data/bss. tools/build-cortex-m4.sh configures this project with
# the cortex-m4 preset into <this build>/cortex-m4 (build/cortex-m4 for the
# default preset), with this build's LCM package.
add_test(NAME firmware.cortex_m4_build
         COMMAND ${PROJECT_SOURCE_DIR}/tools/build-cortex-m4.sh ${PROJECT_BINARY_DIR}/cortex-m4 -Dlcm_DIR=${lcm_DIR})
# It also builds fw-pil.elf, which the pil.* tests run (tests/CMakeLists.txt).
set_tests_properties(firmware.cortex_m4_build PROPERTIES TIMEOUT 300 LABELS "cross;cortex" FIXTURES_SETUP cortex_m4_image)
