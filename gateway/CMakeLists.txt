# aa-gateway: rotctld protocol and Prometheus metrics over LCM (host only).
# The modules are a library so that tests and the fuzz target link them.
add_library(aa_gateway STATIC
  src/rotctl_protocol.cpp src/line_framer.cpp src/rotator.cpp src/mount_view.cpp
  src/pm_bins.cpp src/metrics.cpp src/http.cpp src/net.cpp src/gateway.cpp)
target_include_directories(aa_gateway PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(aa_gateway PUBLIC aa_lcmtypes_cpp lcm)
aa_strict_warnings(aa_gateway)

add_executable(aa-gateway src/main.cpp)
target_link_libraries(aa-gateway PRIVATE aa_gateway CLI11::CLI11)
aa_strict_warnings(aa-gateway)
