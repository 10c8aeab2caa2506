# libFuzzer targets: everything is compiled with -fsanitize=fuzzer-no-link
# (the fuzz preset); only these executables link libFuzzer's main.
# tools/run-fuzz runs them for a while; ctest runs the committed corpus once.
# aa_fuzz_target(name SEEDS dir... LIBS lib...): SEEDS are the corpus
# directories (source-relative), the same as tools/run-fuzz uses.
function(aa_fuzz_target name)
  cmake_parse_arguments(PARSE_ARGV 1 arg "" "" "SEEDS;LIBS")
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE ${arg_LIBS})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  aa_strict_warnings(${name})
  list(TRANSFORM arg_SEEDS PREPEND ${PROJECT_SOURCE_DIR}/)
  # Every committed input once: no mutation, nothing written to the corpus.
  add_test(NAME fuzz.${name}.corpus COMMAND ${name} -runs=0 -timeout=10 -rss_limit_mb=2048 ${arg_SEEDS})
  set_tests_properties(fuzz.${name}.corpus PROPERTIES LABELS fuzz TIMEOUT 300)
endfunction()

aa_fuzz_target(command_fuzz SEEDS fuzz/corpus/command LIBS aa_sil aa_lcmtypes_cpp)
# The repository's scenarios seed it as they are, plus the broken ones.
aa_fuzz_target(scenario_fuzz SEEDS fuzz/corpus/scenario scenarios LIBS aa_sil aa_world)
# A rotctld client stream into the gateway's framer, parser, rotator and renderer.
aa_fuzz_target(rotctl_fuzz SEEDS fuzz/corpus/rotctl LIBS aa_gateway)
add_custom_target(aa_fuzz_targets DEPENDS command_fuzz scenario_fuzz rotctl_fuzz)
