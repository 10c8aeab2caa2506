include(GoogleTest)

# One gtest executable per *_test.cpp file, linked with the module it tests.
# aa_gtest_dir(dir lib... [LABELS label...]): the tests of dir/ get the labels.
function(aa_gtest_dir dir)
  cmake_parse_arguments(PARSE_ARGV 1 arg "" "" "LABELS")
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/*_test.cpp)
  foreach(src ${sources})
    get_filename_component(name ${src} NAME_WE)
    add_executable(${name} ${src})
    target_link_libraries(${name} PRIVATE ${arg_UNPARSED_ARGUMENTS} GTest::gtest_main)
    aa_strict_warnings(${name})
    set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests)
    set(labels ${arg_LABELS})
    # *_abuse_test.cpp: hostile inputs (issue 10); `ctest -L abuse` runs them with the other abuse tests.
    if(name MATCHES "_abuse_test$")
      list(APPEND labels abuse)
    endif()
    if(labels)
      gtest_discover_tests(${name} TEST_PREFIX "${dir}." DISCOVERY_TIMEOUT 30 PROPERTIES LABELS "${labels}")
    else()
      gtest_discover_tests(${name} TEST_PREFIX "${dir}." DISCOVERY_TIMEOUT 30)
    endif()
  endforeach()
endfunction()

aa_gtest_dir(plant aa_plant)
aa_gtest_dir(firmware aa_firmware aa_hal_testing)
aa_gtest_dir(hal aa_firmware aa_hal_testing)
aa_gtest_dir(sim aa_sil aa_world aa_hal_sim)
# Hostile inputs (issue 10): ctest -L abuse runs them, with the other abuse tests.
aa_gtest_dir(abuse aa_sil aa_world aa_hal_sim LABELS abuse)
aa_gtest_dir(gateway aa_gateway)
add_subdirectory(integration)

# Python tests of the programs (pytest from the project's .venv).
function(aa_pytest name file)
  add_test(NAME py.${name} COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/py/${file})
  set_tests_properties(py.${name} PROPERTIES
    ENVIRONMENT "AA_SIM=$<TARGET_FILE:aa-sim>;AA_BENCH=$<TARGET_FILE:aa-bench>;AA_GATEWAY=$<TARGET_FILE:aa-gateway>;AA_LCMGEN_DIR=${AA_LCM_PYTHON_PATH};PYTHONPATH=${PROJECT_BINARY_DIR}/lcmgen"
    TIMEOUT 300)
endfunction()
aa_pytest(cli test_cli.py)
aa_pytest(key_ranges test_key_ranges.py)
aa_pytest(command_abuse test_command_abuse.py)
set_tests_properties(py.command_abuse PROPERTIES LABELS abuse TIMEOUT 60)
aa_pytest(open_loop_vs_control test_open_loop_vs_control.py)
aa_pytest(determinism test_determinism.py)
# Gains set by command are in force after a power loss (scenarios/params_persist_power_loss.toml).
aa_pytest(params_persist test_params_persist.py)
# Hostile inputs for the world (issue 10, items 14-16): huge event lists, overlapping power losses.
aa_pytest(abuse_world test_abuse_world.py)
# 20 s: the 10^5-event run took 33 s when every step rescanned the events. Sanitizers
# (the asan preset) slow aa-sim several-fold: there the timeout only catches a hang.
if(CMAKE_CXX_FLAGS MATCHES "sanitize")
  set_tests_properties(py.abuse_world PROPERTIES LABELS abuse TIMEOUT 120)
else()
  set_tests_properties(py.abuse_world PROPERTIES LABELS abuse TIMEOUT 20)
endif()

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
# Processor in the loop (docs/pil.md): the Cortex-M4 image under QEMU against
# the host plant. One short scenario compared with the host build bit for bit
# (CSV, timeline, summary, the firmware's LCM records); and the link's
# checks: damaged frames are detected, counted and reported.
add_test(NAME pil.identity_goto_combined
         COMMAND ${PROJECT_SOURCE_DIR}/tools/pil-compare ${PROJECT_SOURCE_DIR}/scenarios/goto_combined.toml)
set_tests_properties(pil.identity_goto_combined PROPERTIES
  ENVIRONMENT "AA_SIM=$<TARGET_FILE:aa-sim>;AA_LCMGEN=${PROJECT_BINARY_DIR}/lcmgen"
  LABELS pil FIXTURES_REQUIRED cortex_m4_image TIMEOUT 180)
# The image keeps the parameters set before a power loss as the host build
# does (py.params_persist asserts the values): acks and timeline identical.
# Its SET_GAINS ran 3.2 M instructions in one tick while set_pid() tabulated
# the limit guard's braking curve (issue 13): every tick within the budget
# (25 % of 1 ms at 80 MHz), and the stack reserve 25 % over its mark.
add_test(NAME pil.identity_params_persist
         COMMAND ${PROJECT_SOURCE_DIR}/tools/pil-compare --max-tick-instructions 20000 --stack-margin-pct 25
                 ${PROJECT_SOURCE_DIR}/scenarios/params_persist_power_loss.toml)
set_tests_properties(pil.identity_params_persist PROPERTIES
  ENVIRONMENT "AA_SIM=$<TARGET_FILE:aa-sim>;AA_LCMGEN=${PROJECT_BINARY_DIR}/lcmgen"
  LABELS pil FIXTURES_REQUIRED cortex_m4_image TIMEOUT 180)
aa_pytest(pil_link test_pil_link.py)
set_tests_properties(py.pil_link PROPERTIES LABELS pil FIXTURES_REQUIRED cortex_m4_image TIMEOUT 180)
aa_pytest(alignment_scenarios test_alignment_scenarios.py)
aa_pytest(commission test_commission.py)
aa_pytest(path_plot test_path_plot.py)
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
# aa-campaign: spec expansion, a LocalCluster campaign with failing, crashing, hanging and flaky runs,
# resumption (a rerun, Ctrl-C) and a dask scheduler + worker pair on loopback, started and stopped by the test.
aa_pytest(campaign test_campaign.py)
set_tests_properties(py.campaign PROPERTIES TIMEOUT 900)
# aa-campaign report of a real campaign; headless Chromium's screenshot of its index.html shows the plots.
aa_pytest(campaign_report test_campaign_report.py)
# The cluster path as separate processes: a scheduler and two workers on loopback, one killed mid-campaign.
aa_pytest(campaign_cluster test_campaign_cluster.py)
# aa-bench envelope as an [envelope] campaign: 3 runs per class both ways, the same per-run outcomes and figures.
aa_pytest(campaign_envelope test_campaign_envelope.py)
set_tests_properties(py.campaign_envelope PROPERTIES TIMEOUT 900)

# The hostile cases of issue 10: one ctest per test function of test_abuse.py
# (read from the file, so none is left out), labelled "abuse": `tools/abuse`
# runs every test with that label, whichever file adds it.
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/py/test_abuse.py)
file(STRINGS ${CMAKE_CURRENT_SOURCE_DIR}/py/test_abuse.py aa_abuse_defs REGEX "^def test_")
foreach(def ${aa_abuse_defs})
  string(REGEX REPLACE "^def test_([a-z0-9_]+)\\(.*" "\\1" case "${def}")
  add_test(NAME abuse.${case}
           COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/py/test_abuse.py::test_${case})
  set_tests_properties(abuse.${case} PROPERTIES LABELS abuse TIMEOUT 60
                       ENVIRONMENT "AA_SIM=$<TARGET_FILE:aa-sim>;AA_BENCH=$<TARGET_FILE:aa-bench>")
endforeach()
# aa-gateway with real clients beside aa-sim --realtime on a private LCM URL:
# Hamlib's rotctl, a socket client (extended protocol, robustness), Prometheus and promtool.
aa_pytest(gateway_rotctl test_gateway_rotctl.py)
aa_pytest(gateway_protocol test_gateway_protocol.py)
aa_pytest(gateway_prometheus test_gateway_prometheus.py)
