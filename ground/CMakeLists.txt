# The ground side of the firmware's codes (aa/fw/reasons.hpp): their texts,
# the parameters' keys, and the records' `string reason` filled from the
# codes. Host builds only: nothing here is linked into an image, which sends
# the codes and keeps no text (issue 13, flash).
add_library(aa_ground_text STATIC src/reason_text.cpp)
target_include_directories(aa_ground_text PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(aa_ground_text PUBLIC aa_firmware aa_lcmtypes_cpp)
aa_strict_warnings(aa_ground_text)
