# Code generation from the .lcm definitions at build time:
#   C (firmware-side, heap-free encoding of fixed-size records: host and
#   cross builds), and on the host C++ (sim, tools, tests), Python (log tools,
#   tests) and Java (lcm-spy types jar).
set(aa_lcm_files
  align_event_t.lcm align_status_t.lcm command_ack_t.lcm command_t.lcm
  fault_event_t.lcm fault_status_t.lcm link_budget_t.lcm link_quality_t.lcm
  plant_truth_t.lcm servo_status_t.lcm)
list(TRANSFORM aa_lcm_files PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/)

set(gen_dir ${PROJECT_BINARY_DIR}/lcmgen)
set(aa_lcm_host_outputs "")
if(AA_HOST)
  set(aa_lcm_host_outputs CPP_HEADERS aa_lcm_cpp_headers JAVA_SOURCES aa_lcm_java_sources PYTHON_SOURCES aa_lcm_python_sources)
endif()
lcm_wrap_types(DESTINATION ${gen_dir} C_HEADERS aa_lcm_c_headers C_SOURCES aa_lcm_c_sources C_NOPUBSUB
               ${aa_lcm_host_outputs} ${aa_lcm_files})

# C types: compiled without LCM's library, only its lcm_coretypes.h header
# (C99, as lcm-gen writes it).
add_library(aa_lcmtypes_c STATIC ${aa_lcm_c_sources} ${aa_lcm_c_headers})
target_include_directories(aa_lcmtypes_c SYSTEM PUBLIC ${gen_dir})
target_link_libraries(aa_lcmtypes_c PUBLIC lcm-coretypes)
set_target_properties(aa_lcmtypes_c PROPERTIES C_STANDARD 99)
if(NOT AA_HOST)
  return()
endif()

lcm_add_library(aa_lcmtypes_cpp CPP ${aa_lcm_cpp_headers})
target_include_directories(aa_lcmtypes_cpp INTERFACE $<BUILD_INTERFACE:${gen_dir}>)

add_custom_target(aa_lcmtypes_python ALL DEPENDS ${aa_lcm_python_sources})
set(AA_LCM_PYTHON_PATH ${gen_dir} CACHE INTERNAL "generated Python LCM types")

# Types jar for lcm-spy and the Java decode test.
get_target_property(lcm_jar lcm-java JAR_FILE)
set(AA_LCM_JAR ${lcm_jar} CACHE INTERNAL "lcm.jar of the LCM package")
add_jar(aa_lcmtypes_jar
  SOURCES ${aa_lcm_java_sources}
  INCLUDE_JARS ${lcm_jar}
  OUTPUT_NAME aa_lcmtypes
  OUTPUT_DIR ${PROJECT_BINARY_DIR}/share/java)
set(AA_TYPES_JAR ${PROJECT_BINARY_DIR}/share/java/aa_lcmtypes.jar CACHE INTERNAL "types jar")
