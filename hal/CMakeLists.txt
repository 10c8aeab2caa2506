# The HAL interfaces (include/aa/hal) and the boards that implement them, side
# by side:
#   sim/        SimBoard: the simulated world (host builds; aa-sim --board sim)
#   cortex_m4/  the bare-metal Cortex-M4F: start-up, linker script, core
#               peripherals, a register-stub board; fw.elf, fw-selftest.elf
#   pil/        the processor-in-the-loop board: every interface backed by a
#               UART link to the host's plant (fw-pil.elf, on cortex_m4's
#               start-up), and that link's wire format, shared with the host
#   testing/    test doubles: a recording fake of every interface (host tests)
# The interfaces: header-only, freestanding C++ (no host headers), shared by
# the firmware and by every board implementation.
add_library(aa_hal INTERFACE)
target_include_directories(aa_hal INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)

# The PIL link's wire format (framing, CRC, messages): both ends of the link
# (objects, so that the image links them in with its board's).
add_library(aa_hal_pil_wire OBJECT pil/src/wire.cpp)
target_include_directories(aa_hal_pil_wire PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/pil/include)
target_link_libraries(aa_hal_pil_wire PUBLIC aa_hal)
aa_firmware_flags(aa_hal_pil_wire)
aa_lto_objects(aa_hal_pil_wire)

if(AA_HOST)
  # The simulator's board: every interface implemented on the simulated world.
  add_library(aa_hal_sim STATIC sim/src/sim_board.cpp)
  target_include_directories(aa_hal_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/sim/include)
  target_link_libraries(aa_hal_sim PUBLIC aa_hal aa_world PRIVATE aa_ground_text)
  aa_strict_warnings(aa_hal_sim)
  aa_lto_objects(aa_hal_sim)
  # Test doubles: one recording fake per interface, time stamped (host tests).
  add_library(aa_hal_testing INTERFACE)
  target_include_directories(aa_hal_testing INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/testing/include)
  target_link_libraries(aa_hal_testing INTERFACE aa_hal aa_ground_text)
else()
  add_subdirectory(cortex_m4)
  add_subdirectory(pil)
endif()
