# dem_demo: isotropic then axial wall compression of a Voronoi perfect packing.
add_executable(dem_demo wall_compression.cc)
target_link_libraries(dem_demo PRIVATE dem apps_cli)

# Smoke run of a tiny sample: the program must finish and write summary.json with status ok.
set(DEMO_SMOKE_DIR ${CMAKE_BINARY_DIR}/tests/demo_smoke)
add_test(NAME demo_smoke
         COMMAND sh -c "rm -rf '${DEMO_SMOKE_DIR}' && '$<TARGET_FILE:dem_demo>' --out '${DEMO_SMOKE_DIR}' --cells 6 --iso-max 0.01 --iso-ramp 0.005 --axial-strain 0.002 --rate 0.5 --steps-per-frame 100 --no-plot && test -s '${DEMO_SMOKE_DIR}/summary.json' && grep -q '\"status\": \"ok\"' '${DEMO_SMOKE_DIR}/summary.json' && test -s '${DEMO_SMOKE_DIR}/history.csv' && test -s '${DEMO_SMOKE_DIR}/snapshot.svg'")
set_tests_properties(demo_smoke PROPERTIES LABELS regression TIMEOUT 120)

# A bad command line is rejected with exit code 2 and a message naming the argument.
add_test(NAME demo_bad_arguments
         COMMAND sh -c "('$<TARGET_FILE:dem_demo>' --cells x 2> bad.txt; test $? -eq 2) && grep -q -- '--cells' bad.txt && ('$<TARGET_FILE:dem_demo>' --integrator euler 2> bad.txt; test $? -eq 2) && grep -q integrator bad.txt")
set_tests_properties(demo_bad_arguments PROPERTIES LABELS unit TIMEOUT 30
                     WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
