# Plant models: motors, gears, encoders, relay, end stops, kinematics, antenna,
# link and RSL sensor. Double precision with Eigen; host only.
file(GLOB aa_plant_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/plant/src/*.cpp)
add_library(aa_plant STATIC ${aa_plant_sources})
target_include_directories(aa_plant PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/plant/include)
target_link_libraries(aa_plant PUBLIC Eigen3::Eigen aa_hal)
aa_strict_warnings(aa_plant)
aa_lto_objects(aa_plant)

# The world: scenario loading, disturbances, the stepper that wires the plant.
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/scenarios/default.toml)
file(READ ${PROJECT_SOURCE_DIR}/scenarios/default.toml AA_DEFAULT_SCENARIO)
configure_file(world/src/default_scenario.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/default_scenario.cpp @ONLY)
file(GLOB aa_world_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/world/src/*.cpp)
add_library(aa_world STATIC ${aa_world_sources} ${CMAKE_CURRENT_BINARY_DIR}/default_scenario.cpp)
target_include_directories(aa_world PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/world/include)
target_link_libraries(aa_world PUBLIC aa_plant PRIVATE aa_firmware aa_ground_text tomlplusplus::tomlplusplus)  # the parameter keys of [[command]]
aa_strict_warnings(aa_world)
aa_lto_objects(aa_world)

# Option checks and one-line parse errors shared by aa-sim and aa-bench.
add_library(aa_cli STATIC ${CMAKE_CURRENT_SOURCE_DIR}/cli/src/checks.cpp)
target_include_directories(aa_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/cli/include)
target_link_libraries(aa_cli PUBLIC CLI11::CLI11 PRIVATE aa_world)
aa_strict_warnings(aa_cli)
aa_lto_objects(aa_cli)

# The aa-sim program: CLI, outputs (LCM live and log, CSV, JSON summary).
file(GLOB aa_sim_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/app/*.cpp)
add_executable(aa-sim ${aa_sim_sources})
target_link_libraries(aa-sim PRIVATE aa_cli aa_sil aa_ground_text aa_world aa_lcmtypes_cpp lcm CLI11::CLI11 nlohmann_json::nlohmann_json)
aa_strict_warnings(aa-sim)
aa_lto_program(aa-sim)

# aa-bench: benchmark figures for the README.
file(GLOB aa_bench_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench/*.cpp)
add_executable(aa-bench ${aa_bench_sources})
target_link_libraries(aa-bench PRIVATE aa_cli aa_sil aa_world CLI11::CLI11 nlohmann_json::nlohmann_json)
# --compare-python runs tools/servo_loop_python.py with the project's .venv.
target_compile_definitions(aa-bench PRIVATE AA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
aa_strict_warnings(aa-bench)
aa_lto_program(aa-bench)

# Processor in the loop: the host's end of the UART link to the Cortex-M4
# image under QEMU (docs/pil.md), over the wire format of hal/pil.
add_library(aa_pil STATIC ${CMAKE_CURRENT_SOURCE_DIR}/pil/src/pil_link.cpp ${CMAKE_CURRENT_SOURCE_DIR}/pil/src/qemu_process.cpp)
target_include_directories(aa_pil PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/pil/include)
target_link_libraries(aa_pil PUBLIC aa_hal_pil_wire aa_hal_sim aa_firmware)
aa_strict_warnings(aa_pil)
aa_lto_objects(aa_pil)

# Software in the loop: the firmware on the simulator's board.
file(GLOB aa_sil_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/sil/src/*.cpp)
add_library(aa_sil STATIC ${aa_sil_sources})
target_include_directories(aa_sil PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/sil/include)
target_link_libraries(aa_sil PUBLIC aa_firmware aa_ground_text aa_hal_sim aa_pil aa_world aa_lcmtypes_cpp)
aa_strict_warnings(aa_sil)
aa_lto_objects(aa_sil)
