# Command-line programs; they land in build/bin/.
# apps/rve: the program is rve_main.cc + cli.cc + the subcommands cmd_*.cc (they register
# themselves at static initialisation, so they must be linked as objects, not from an
# archive); the experiments live in the library `lab` (lab/).
add_executable(rve
  rve/rve_main.cc
  rve/cli.cc
  rve/cmd_biaxial.cc
  rve/cmd_critical_state.cc
  rve/cmd_cyclic.cc
  rve/cmd_envelope.cc
  rve/cmd_reproduce.cc
  rve/cmd_response.cc
  rve/cmd_stability.cc
  rve/cmd_strain_path.cc
  rve/cmd_superposition.cc
  rve/cmd_yield_probe.cc)
target_link_libraries(rve PRIVATE lab)

if(FEDEM_WITH_DEALII AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/fedem/CMakeLists.txt)
  add_subdirectory(fedem)
endif()
