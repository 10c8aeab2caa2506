include(GoogleTest)

# One gtest executable per *_test.cpp file, linked with the module it tests.
function(aa_gtest_dir dir)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/*_test.cpp)
  foreach(src ${sources})
    get_filename_component(name ${src} NAME_WE)
    add_executable(${name} ${src})
    target_link_libraries(${name} PRIVATE ${ARGN} GTest::gtest_main)
    aa_strict_warnings(${name})
    set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests)
    gtest_discover_tests(${name} TEST_PREFIX "${dir}." DISCOVERY_TIMEOUT 30)
  endforeach()
endfunction()

aa_gtest_dir(plant aa_plant)
aa_gtest_dir(firmware aa_firmware)
aa_gtest_dir(sim aa_sil aa_world aa_hal_sim)
aa_gtest_dir(gateway aa_gateway)
add_subdirectory(integration)

# Python tests of the programs (pytest from the project's .venv).
function(aa_pytest name file)
  add_test(NAME py.${name} COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/py/${file})
  set_tests_properties(py.${name} PROPERTIES ENVIRONMENT "AA_SIM=$<TARGET_FILE:aa-sim>;AA_GATEWAY=$<TARGET_FILE:aa-gateway>;AA_LCMGEN_DIR=${AA_LCM_PYTHON_PATH}"
                                           TIMEOUT 300)
endfunction()
aa_pytest(cli test_cli.py)
aa_pytest(key_ranges test_key_ranges.py)
aa_pytest(open_loop_vs_control test_open_loop_vs_control.py)

# CMSIS-DSP cross-check of the firmware PID (arm_pid_q31/q15/f32 via the cmsisdsp package).
add_executable(pid_reference firmware/tools/pid_reference_main.cpp)
target_link_libraries(pid_reference PRIVATE aa_firmware)
aa_strict_warnings(pid_reference)
set_target_properties(pid_reference PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests)
add_test(NAME firmware.cmsis_pid_crosscheck
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/firmware/cmsis_pid_crosscheck.py
                 $<TARGET_FILE:pid_reference>)
aa_pytest(goto_combined test_goto_combined.py)
add_subdirectory(cortex_m4)
aa_pytest(alignment_scenarios test_alignment_scenarios.py)
aa_pytest(fault_scenarios test_fault_scenarios.py)
# The fault campaign, small: exits 1 unless every seen fault is detected within
# its bound with the safe state reached, no hard stop, no hot switch, no crash or hang.
add_test(NAME bench.faults_campaign COMMAND $<TARGET_FILE:aa-bench> faults --runs 12 --seed 7)
set_tests_properties(bench.faults_campaign PROPERTIES TIMEOUT 300)

# A short soak: slips, rain, wind and power losses for an hour; aa-bench soak
# exits 1 when a check fails (memory growth, an alignment without an outcome,
# relay or G.826 counters that disagree, a hot switch, a hard-stop contact).
add_test(NAME sim.soak_one_hour COMMAND aa-bench soak --hours 1 --seed 3)
# The envelope Monte Carlo, two runs per class: it runs, draws and reports
# (a benchmark: exit 1 only when a run crashes).
add_test(NAME bench.envelope_smoke COMMAND aa-bench envelope --runs 2 --seed 5)
set_tests_properties(bench.envelope_smoke PROPERTIES TIMEOUT 120)
aa_pytest(envelope_scenarios test_envelope_scenarios.py)
# aa-gateway with real clients beside aa-sim --realtime on a private LCM URL:
# Hamlib's rotctl, a socket client (extended protocol, robustness), Prometheus and promtool.
aa_pytest(gateway_rotctl test_gateway_rotctl.py)
aa_pytest(gateway_protocol test_gateway_protocol.py)
aa_pytest(gateway_prometheus test_gateway_prometheus.py)
