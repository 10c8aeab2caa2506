# aa-params-doc: docs/parameters.md from the firmware's parameter table.
add_executable(aa-params-doc ${CMAKE_CURRENT_SOURCE_DIR}/params_doc/main.cpp)
target_link_libraries(aa-params-doc PRIVATE aa_firmware aa_ground_text CLI11::CLI11)
target_include_directories(aa-params-doc PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
aa_strict_warnings(aa-params-doc)
add_test(NAME params.doc_current COMMAND aa-params-doc --check ${PROJECT_SOURCE_DIR}/docs/parameters.md)

# aa-reasons-doc: docs/reasons.md from the firmware's reason codes.
add_executable(aa-reasons-doc ${CMAKE_CURRENT_SOURCE_DIR}/reasons_doc/main.cpp)
target_link_libraries(aa-reasons-doc PRIVATE aa_firmware CLI11::CLI11)
target_include_directories(aa-reasons-doc PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
aa_strict_warnings(aa-reasons-doc)
add_test(NAME reasons.doc_current COMMAND aa-reasons-doc --check ${PROJECT_SOURCE_DIR}/docs/reasons.md)
