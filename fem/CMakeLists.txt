# fem: the deal.II plane-strain quasi-static solver (knows nothing about grains).
add_library(fem
  band_analysis.cc
  checkpoint.cc
  elastoplastic.cc
  fitted_envelope_law.cc
  hdf5_io.cc
  hypoplastic.cc
  linear_elastic.cc
  load_programme.cc
  load_stepper.cc
  localization.cc
  material_pass.cc
  parameters.cc
  point_output.cc
  response_table.cc
  run_summary.cc
  solver.cc)
# deal_ii_setup_target() uses the plain target_link_libraries signature and adds
# deal.II's include directories PRIVATE; consumers (fedem, tests, bench) get them
# through the SYSTEM PUBLIC include below and the transitive plain link interface.
target_include_directories(fem PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_include_directories(fem SYSTEM PUBLIC ${DEAL_II_INCLUDE_DIRS})
target_link_libraries(fem util fedem_flags fedem_hdf5)
deal_ii_setup_target(fem)
