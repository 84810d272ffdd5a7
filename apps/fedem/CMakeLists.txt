# fedem: command-line front end of the FE solver (subcommands, see `fedem --help`).
add_executable(fedem main.cc)
target_link_libraries(fedem fem)
deal_ii_setup_target(fedem)
