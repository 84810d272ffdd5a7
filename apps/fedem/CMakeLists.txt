# fedem: command-line front end of the FE solver and the FE × DEM coupling (subcommands, see
# `fedem --help`); links coupling so that Material/Type = dem rve is available.
add_executable(fedem main.cc compare_tangents.cc)
target_link_libraries(fedem coupling fem dem lab apps_cli)
target_compile_definitions(fedem PRIVATE FEDEM_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
deal_ii_setup_target(fedem)
