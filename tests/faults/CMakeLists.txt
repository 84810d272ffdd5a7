# Fault tests (issue 17, README "Reliability"): kill at any moment and the bad-input corpus.
if(EXISTS /usr/bin/python3)
  set(FAULTS_PYTHON /usr/bin/python3)
else()
  find_program(FAULTS_PYTHON NAMES python3 REQUIRED)
endif()
set(FAULTS_PRM ${CMAKE_CURRENT_SOURCE_DIR}/tiny_coupled.prm)
set(FAULTS_WORK ${CMAKE_BINARY_DIR}/tests/faults)
set(FAULTS_ENV "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;HDF5_USE_FILE_LOCKING=FALSE")

# SIGKILL a checkpointed coupled run at seeded random moments, restart, compare.
add_test(NAME faults_kill_restart
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/kill_restart.sh $<TARGET_FILE:fedem> ${FAULTS_PRM}
                 ${FAULTS_WORK}/kill 2 1)
set_tests_properties(faults_kill_restart PROPERTIES LABELS regression TIMEOUT 240
                     ENVIRONMENT "${FAULTS_ENV}")
add_test(NAME faults_kill_restart_20
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/kill_restart.sh $<TARGET_FILE:fedem> ${FAULTS_PRM}
                 ${FAULTS_WORK}/kill_20 20 17)
set_tests_properties(faults_kill_restart_20 PROPERTIES LABELS slow TIMEOUT 2400
                     ENVIRONMENT "${FAULTS_ENV}")

# The bad-input corpus: one ctest case per row of bad_input.table; the good state and
# checkpoints it damages are those of the fuzz corpus (fuzz/README.md).
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS
             ${CMAKE_CURRENT_SOURCE_DIR}/bad_input.table)
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/bad_input.table table)
string(REGEX MATCHALL "\n[a-z][a-z0-9_]* \\|" rows "\n${table}")
foreach(row ${rows})
  string(REGEX REPLACE "[\n |]" "" name "${row}")
  add_test(NAME faults_bad_input_${name}
           COMMAND ${FAULTS_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/check_bad_input.py
                   ${CMAKE_CURRENT_SOURCE_DIR}/bad_input.table ${name}
                   --fedem $<TARGET_FILE:fedem> --rve $<TARGET_FILE:rve>
                   --replay $<TARGET_FILE:fuzz_replay> --prm ${FAULTS_PRM}
                   --state ${PROJECT_SOURCE_DIR}/fuzz/corpus/state/valid_prepared_3x3.h5
                   --checkpoint ${PROJECT_SOURCE_DIR}/fuzz/corpus/checkpoint/valid_elastic_step1.h5
                   --dem-checkpoint ${PROJECT_SOURCE_DIR}/fuzz/corpus/checkpoint/valid_dem_rve_step1.h5
                   --work ${FAULTS_WORK}/bad_input --timeout 50)
  set_tests_properties(faults_bad_input_${name} PROPERTIES LABELS unit TIMEOUT 60
                       ENVIRONMENT "${FAULTS_ENV}")
endforeach()
list(LENGTH rows n_rows)
message(STATUS "bad-input corpus: ${n_rows} cases")

# A checkpoint write failing half-way (injected): the previous checkpoint stays intact.
add_test(NAME faults_checkpoint_write_failure
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/write_failure.sh $<TARGET_FILE:fedem> ${FAULTS_PRM}
                 ${FAULTS_WORK}/write_failure)
set_tests_properties(faults_checkpoint_write_failure PROPERTIES LABELS unit TIMEOUT 120
                     ENVIRONMENT "${FAULTS_ENV}")

# Write failures in the output directory (injected and a real full device): a clear message
# naming the file, a non-zero exit, no summary.json.
add_test(NAME faults_output_write_failure
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/output_write_failure.sh $<TARGET_FILE:fedem>
                 ${FAULTS_PRM} ${FAULTS_WORK}/output_write_failure)
set_tests_properties(faults_output_write_failure PROPERTIES LABELS unit TIMEOUT 120
                     ENVIRONMENT "${FAULTS_ENV}")

# `rve cyclic` (per-run checkpoints) and `rve reproduce` (stages) killed at seeded random
# moments and continued (kill_rve.sh): a short version in the default suite, 20 kills each
# (slow). The smallest runs: a 6 x 6-cell frame, one sample of 3 quick cycles with a 1-cycle
# control and the rate check (3 runs, 4 s of CPU), a mid-run state after every cycle; the
# quick reproduction.
set(KILL_CYCLIC $<TARGET_FILE:rve> cyclic --quick --cells 6 --rve-radius 1.5 --samples 1
    --control-cycles 1 --state-interval 1 --no-plot --threads 1)
set(KILL_CYCLIC_WATCH checkpoints/run_%K.json.tmp 3 checkpoints/run_0.json)
add_test(NAME faults_kill_rve_cyclic
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/kill_rve.sh ${FAULTS_WORK}/kill_cyclic 2 5
                 ${KILL_CYCLIC_WATCH} -- ${KILL_CYCLIC})
set_tests_properties(faults_kill_rve_cyclic PROPERTIES LABELS regression TIMEOUT 150)
add_test(NAME faults_kill_rve_cyclic_20
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/kill_rve.sh ${FAULTS_WORK}/kill_cyclic_20 20 23
                 ${KILL_CYCLIC_WATCH} -- ${KILL_CYCLIC})
set_tests_properties(faults_kill_rve_cyclic_20 PROPERTIES LABELS slow TIMEOUT 1800)
# the reproduction with its three cheapest stages (voronoi, the membrane and the periodic
# envelope: 7 s of CPU); a stage finished before the kill is reused, the killed one run
# again. The kill during the write of envelope/stage.json needs a stage after it: the report
# written after the last stage takes less than the 3 ms of that kind of kill.
set(KILL_REPRODUCE $<TARGET_FILE:rve> reproduce --quick --samples 1 --no-plot --threads 1
    --stages voronoi,envelope,envelope_periodic)
set(KILL_REPRODUCE_WATCH envelope/stage.json.tmp 1 voronoi/stage.json)
add_test(NAME faults_kill_rve_reproduce
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/kill_rve.sh ${FAULTS_WORK}/kill_reproduce 2 7
                 ${KILL_REPRODUCE_WATCH} -- ${KILL_REPRODUCE})
set_tests_properties(faults_kill_rve_reproduce PROPERTIES LABELS regression TIMEOUT 240)
add_test(NAME faults_kill_rve_reproduce_20
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/kill_rve.sh ${FAULTS_WORK}/kill_reproduce_20 20 29
                 ${KILL_REPRODUCE_WATCH} -- ${KILL_REPRODUCE})
set_tests_properties(faults_kill_rve_reproduce_20 PROPERTIES LABELS slow TIMEOUT 3600)
