# AA_SIM_PGO (cmake/Warnings.cmake): the training run, as a step of the
# build. An ExternalProject configures this same source tree in
# build/pgo-train with AA_PGO_GENERATE_DIR, builds only aa-bench and
# aa-sim there (instrumented), and runs them on the default scenario; the
# counts land in build/pgo-profile. The loop's libraries and the two
# programs of this tree wait for it (aa_pgo's add_dependencies). A fresh
# checkout needs nothing more than the usual configure and build.
include(ExternalProject)
# The training tree's build runs its own compiler jobs beside this build's.
set(AA_PGO_JOBS 2 CACHE STRING "parallel jobs of the PGO training tree's build")
set(aa_pgo_profile_dir ${PROJECT_BINARY_DIR}/pgo-profile)
set(aa_pgo_tree ${PROJECT_BINARY_DIR}/pgo-train)
ExternalProject_Add(aa_pgo_profile
  SOURCE_DIR ${PROJECT_SOURCE_DIR}
  BINARY_DIR ${aa_pgo_tree}
  STAMP_DIR ${PROJECT_BINARY_DIR}/pgo-stamp
  CMAKE_ARGS -DCMAKE_BUILD_TYPE=${CMAKE_BUILD_TYPE}
             -DCMAKE_CXX_COMPILER=${CMAKE_CXX_COMPILER} -DCMAKE_C_COMPILER=${CMAKE_C_COMPILER}
             -Dlcm_DIR=${lcm_DIR} -DPython3_EXECUTABLE=${Python3_EXECUTABLE}
             -DAA_SIM_LTO=ON -DAA_SIM_PGO=OFF -DAA_PGO_GENERATE_DIR=${aa_pgo_profile_dir}
  BUILD_COMMAND ${CMAKE_COMMAND} --build ${aa_pgo_tree} --target aa-bench aa-sim --parallel ${AA_PGO_JOBS}
  # The training: SIL and the world alone (aa-bench sim), and aa-sim with
  # its timeline and summary, the default scenario through its slip and
  # alignment into monitor. Fresh counts each time.
  INSTALL_COMMAND ${CMAKE_COMMAND} -E rm -rf ${aa_pgo_profile_dir}
          COMMAND ${aa_pgo_tree}/bin/aa-bench sim --seconds 120 --repeats 1
          COMMAND ${aa_pgo_tree}/bin/aa-sim -q --duration 150
  USES_TERMINAL_BUILD ON
)
