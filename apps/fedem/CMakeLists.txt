# fedem: command-line front end of the FE solver (subcommands, see `fedem --help`).
add_executable(fedem main.cc compare_tangents.cc ${CMAKE_SOURCE_DIR}/apps/rve/cli.cc)
target_link_libraries(fedem fem coupling rve_lab)
target_compile_definitions(fedem PRIVATE FEDEM_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
deal_ii_setup_target(fedem)
