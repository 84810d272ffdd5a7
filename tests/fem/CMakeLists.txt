# Tests of the fem library and the fedem front end. Labels: unit, regression, mpi, slow.
set(FEM_EXAMPLES_DIR ${PROJECT_SOURCE_DIR}/examples/fem)

fedem_add_test(NAME fem_test_materials
               SOURCES test_materials.cc test_localization.cc test_fitted_envelope_law.cc
               LIBS fem LABELS unit TIMEOUT 60)

fedem_add_test(NAME fem_test_load_stepper SOURCES test_load_stepper.cc
               LIBS fem LABELS unit TIMEOUT 30)

fedem_add_test(NAME fem_test_checkpoint_file SOURCES test_checkpoint_file.cc
               LIBS fem LABELS unit TIMEOUT 60)
set_tests_properties(fem_test_checkpoint_file PROPERTIES ENVIRONMENT "HDF5_USE_FILE_LOCKING=FALSE")

fedem_add_test(NAME fem_test_discretisation
               SOURCES mpi_environment.cc test_patch.cc test_convergence.cc test_parameters.cc
               LIBS fem LABELS unit TIMEOUT 120)

fedem_add_test(NAME fem_test_newton
               SOURCES mpi_environment.cc test_newton.cc
               LIBS fem LABELS regression TIMEOUT 400)
target_compile_definitions(fem_test_newton PRIVATE FEM_EXAMPLES_DIR="${FEM_EXAMPLES_DIR}")

# Built once, run on 1 rank (unit) and under mpirun -np 2 (mpi).
fedem_add_test(NAME fem_test_rank_agreement
               SOURCES mpi_environment.cc test_rank_agreement.cc
               LIBS fem LABELS unit TIMEOUT 120)
target_compile_definitions(fem_test_rank_agreement PRIVATE FEM_EXAMPLES_DIR="${FEM_EXAMPLES_DIR}")
# On one rank RankAgreement.* would compare a run with itself: only under mpirun.
set_tests_properties(fem_test_rank_agreement PROPERTIES ENVIRONMENT "GTEST_FILTER=-RankAgreement.*")
find_program(FEM_MPIEXEC NAMES mpirun mpiexec)
if(FEM_MPIEXEC)
  add_test(NAME fem_test_rank_agreement_np2
           COMMAND ${FEM_MPIEXEC} --allow-run-as-root --oversubscribe -np 2
                   $<TARGET_FILE:fem_test_rank_agreement>
           WORKING_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
else()
  # Without mpirun the rank tests fail with the reason instead of vanishing from the suite.
  add_test(NAME fem_test_rank_agreement_np2
           COMMAND sh -c "echo 'fem_test_rank_agreement_np2: neither mpirun nor mpiexec was found at configure time' >&2; exit 1")
endif()
set_tests_properties(fem_test_rank_agreement_np2 PROPERTIES LABELS mpi TIMEOUT 180)

# Bad .prm files: non-zero exit and a message naming the entry.
foreach(case
    "bad_youngs_modulus|Young's modulus"
    "bad_degree|Degree"
    "bad_footing_width|Footing width"
    "bad_table|no_such_table.csv")
  string(REPLACE "|" ";" parts "${case}")
  list(GET parts 0 file)
  list(GET parts 1 expect)
  add_test(NAME fem_fedem_rejects_${file}
           COMMAND ${CMAKE_COMMAND} -DFEDEM=$<TARGET_FILE:fedem>
                   -DPRM=${CMAKE_CURRENT_SOURCE_DIR}/data/${file}.prm "-DEXPECT=${expect}"
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/check_bad_prm.cmake)
  set_tests_properties(fem_fedem_rejects_${file} PROPERTIES LABELS unit TIMEOUT 30)
endforeach()

# Examples against committed reference summaries.
foreach(example biaxial_elastic biaxial_elastoplastic biaxial_hypoplastic footing_elastoplastic)
  add_test(NAME fem_example_${example}
           COMMAND ${CMAKE_COMMAND} -DFEDEM=$<TARGET_FILE:fedem>
                   -DPRM=${FEM_EXAMPLES_DIR}/${example}.prm
                   -DOUT=${CMAKE_BINARY_DIR}/tests/fem_example_${example}
                   -DREFERENCE=${CMAKE_CURRENT_SOURCE_DIR}/data/${example}.summary.json
                   -DRTOL=1e-6
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/check_example.cmake)
  set_tests_properties(fem_example_${example} PROPERTIES LABELS regression TIMEOUT 120)
endforeach()

# Kill (SIGKILL) a checkpointed run of an example, restart it, compare with the uninterrupted run.
add_test(NAME fem_kill_restart
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_kill_restart.sh $<TARGET_FILE:fedem>
                 ${FEM_EXAMPLES_DIR}/biaxial_elastoplastic.prm
                 ${FEM_EXAMPLES_DIR}/elastoplastic_table.csv
                 ${CMAKE_BINARY_DIR}/tests/fem_kill_restart)
set_tests_properties(fem_kill_restart PROPERTIES LABELS regression TIMEOUT 180
                     ENVIRONMENT "HDF5_USE_FILE_LOCKING=FALSE")
