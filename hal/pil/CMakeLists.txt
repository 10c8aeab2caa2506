# The processor-in-the-loop board's image (cortex-m4 preset only; docs/pil.md):
#   fw-pil.elf  the firmware on PilBoard, every HAL interface backed by the
#               UART link to the host's simulated plant (aa-sim --board qemu),
#               on hal/cortex_m4's start-up code and linker script
# The link's wire format, aa_hal_pil_wire, is defined in hal/CMakeLists.txt:
# the host's end (sim/pil) uses it too.
add_library(aa_hal_pil OBJECT src/pil_board.cpp)
target_link_libraries(aa_hal_pil PUBLIC aa_hal_cortex_m4 aa_hal_pil_wire aa_firmware)
aa_firmware_flags(aa_hal_pil)
aa_cm4_image(fw-pil src/pil_main.cpp aa_hal_pil aa_hal_pil_wire)
