# libFuzzer targets: everything is compiled with -fsanitize=fuzzer-no-link
# (the fuzz preset); only these executables link libFuzzer's main.
# tools/run-fuzz runs them for a while; ctest runs the committed corpus once.
function(aa_fuzz_target name corpus)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE ${ARGN})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  aa_strict_warnings(${name})
  # Every committed input once: no mutation, nothing written to the corpus.
  add_test(NAME fuzz.${name}.corpus
           COMMAND ${name} -runs=0 -timeout=10 -rss_limit_mb=2048 ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${corpus})
  set_tests_properties(fuzz.${name}.corpus PROPERTIES LABELS fuzz TIMEOUT 300)
endfunction()

aa_fuzz_target(command_fuzz command aa_sil aa_lcmtypes_cpp)
aa_fuzz_target(scenario_fuzz scenario aa_sil aa_world)
add_custom_target(aa_fuzz_targets DEPENDS command_fuzz scenario_fuzz)
