# Portable firmware: fixed point, no heap, no exceptions, no RTTI. The same
# target in the host build (linked by the simulator and the tests) and in the
# cortex-m4 cross build (linked into the images of hal/cortex_m4 and hal/pil).
add_library(aa_firmware STATIC
  src/align_context.cpp
  src/align_mode_acquire.cpp
  src/align_mode_common.cpp
  src/align_mode_monitor.cpp
  src/align_mode_peak.cpp
  src/align_mode_verify.cpp
  src/align_profile.cpp
  src/align_sweep.cpp
  src/alignment.cpp
  src/axis_servo.cpp
  src/command_handler.cpp
  src/commands.cpp
  src/config.cpp
  src/config_error.cpp
  src/fault_monitor.cpp
  src/filters.cpp
  src/firmware.cpp
  src/fixed_point.cpp
  src/motion_sequencer.cpp
  src/nv_position.cpp
  src/param_store.cpp
  src/params.cpp
  src/peak_fit.cpp
  src/pid.cpp
  src/relay_switch.cpp
  src/rsl_monitor.cpp
  src/rsl_noise.cpp
  src/step_detector.cpp
  src/telemetry_encoder.cpp
  src/lcm_record.cpp
  src/trajectory.cpp)
aa_firmware_flags(aa_firmware)
aa_lto_objects(aa_firmware)
target_include_directories(aa_firmware PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(aa_firmware PUBLIC aa_hal aa_lcmtypes_c)
