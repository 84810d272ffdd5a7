# fedem: command-line front end of the FE solver and the FE × DEM coupling (subcommands, see
# `fedem --help`); links coupling so that Material/Type = dem rve is available.
# fedem_commands: the command lines of the FE-level studies (studies/), linked by the program
# and by the tests that run a command.
add_library(fedem_commands STATIC compare_tangents.cc mesh_study.cc pareto.cc size_scatter.cc
            study_command.cc through_peak.cc)
target_link_libraries(fedem_commands PUBLIC studies apps_cli)
add_executable(fedem main.cc)
target_link_libraries(fedem fedem_commands coupling fem dem lab apps_cli)
deal_ii_setup_target(fedem)
