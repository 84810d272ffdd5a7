# Tests of the coupling library. Labels: unit, regression, mpi, slow.
fedem_add_test(NAME test_dem_rve_material
               SOURCES test_dem_rve_material.cc
               LIBS coupling LABELS unit TIMEOUT 120)

fedem_add_test(NAME test_coupling_solver
               SOURCES test_coupling_solver.cc
               LIBS coupling LABELS unit TIMEOUT 120)

# 1 vs 2 ranks within the RVE noise; only meaningful under mpirun -np 2 (label mpi).
add_executable(test_coupling_ranks test_coupling_ranks.cc)
target_link_libraries(test_coupling_ranks PRIVATE coupling GTest::gtest GTest::gtest_main)
set_target_properties(test_coupling_ranks PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
find_program(COUPLING_MPIEXEC NAMES mpirun mpiexec)
if(COUPLING_MPIEXEC)
  add_test(NAME test_coupling_ranks_np2
           COMMAND ${COUPLING_MPIEXEC} --allow-run-as-root --oversubscribe -np 2
                   $<TARGET_FILE:test_coupling_ranks>
           WORKING_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  set_tests_properties(test_coupling_ranks_np2 PROPERTIES LABELS mpi TIMEOUT 180)
endif()
