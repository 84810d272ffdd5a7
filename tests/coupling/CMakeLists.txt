# Tests of the coupling library. Labels: unit, regression, mpi, slow.
fedem_add_test(NAME test_dem_rve_material
               SOURCES test_dem_rve_material.cc mpi_environment.cc
               LIBS coupling LABELS unit TIMEOUT 120)
if(TARGET fedem)
  add_test(NAME test_compare_tangents
           COMMAND ${CMAKE_COMMAND} -DFEDEM=$<TARGET_FILE:fedem>
                   -DOUT=${CMAKE_BINARY_DIR}/tests/compare_tangents
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/test_compare_tangents.cmake)
  set_tests_properties(test_compare_tangents PROPERTIES LABELS unit TIMEOUT 300
    ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;HDF5_USE_FILE_LOCKING=FALSE")
endif()
fedem_add_test(NAME test_compare_tangents_unit
               SOURCES test_compare_tangents_unit.cc
               LIBS studies LABELS unit TIMEOUT 60)
fedem_add_test(NAME test_through_peak_unit
               SOURCES test_through_peak_unit.cc
               LIBS studies LABELS unit TIMEOUT 60)
# compare-tangents at a point of a tiny coupled run's checkpoint (the command line included).
if(TARGET fedem_commands)
  fedem_add_test(NAME test_compare_tangents_checkpoint
                 SOURCES test_compare_tangents_checkpoint.cc mpi_environment.cc
                 LIBS fedem_commands coupling LABELS regression TIMEOUT 120)
endif()

fedem_add_test(NAME test_adaptive_material
               SOURCES test_adaptive_material.cc mpi_environment.cc
               LIBS coupling LABELS unit TIMEOUT 300)
fedem_add_test(NAME test_coupling_solver
               SOURCES test_coupling_solver.cc mpi_environment.cc
               LIBS coupling LABELS unit TIMEOUT 300
               ARGS --gtest_filter=-CouplingSolver.PerPointSeeds*)
# The per-point seed test (four RVE preparations per run) as its own entry, so that the two
# halves run side by side under ctest -j and each stays well inside its timeout.
add_test(NAME test_coupling_solver_per_point_seeds
         COMMAND test_coupling_solver --gtest_filter=CouplingSolver.PerPointSeeds*
         WORKING_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
set_tests_properties(test_coupling_solver_per_point_seeds PROPERTIES LABELS unit TIMEOUT 300)

# 1 vs 2 ranks within the RVE noise; only meaningful under mpirun -np 2 (label mpi).
add_executable(test_coupling_ranks test_coupling_ranks.cc mpi_environment.cc)
target_link_libraries(test_coupling_ranks PRIVATE coupling GTest::gtest GTest::gtest_main)
set_target_properties(test_coupling_ranks PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
find_program(COUPLING_MPIEXEC NAMES mpirun mpiexec)
if(COUPLING_MPIEXEC)
  add_test(NAME test_coupling_ranks_np2
           COMMAND ${COUPLING_MPIEXEC} --allow-run-as-root --oversubscribe -np 2
                   $<TARGET_FILE:test_coupling_ranks>
           WORKING_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
else()
  # Without mpirun the rank test fails with the reason instead of vanishing from the suite.
  add_test(NAME test_coupling_ranks_np2
           COMMAND sh -c "echo 'test_coupling_ranks_np2: neither mpirun nor mpiexec was found at configure time' >&2; exit 1")
endif()
set_tests_properties(test_coupling_ranks_np2 PROPERTIES LABELS mpi TIMEOUT 180)

fedem_add_test(NAME test_coupling_parameters
               SOURCES test_coupling_parameters.cc
               LIBS coupling LABELS unit TIMEOUT 60)
fedem_add_test(NAME test_size_scatter
               SOURCES test_size_scatter.cc
               LIBS coupling LABELS unit TIMEOUT 120)
set_tests_properties(test_size_scatter PROPERTIES ENVIRONMENT "FEDEM_SOURCE_DIR=${CMAKE_SOURCE_DIR}")
fedem_add_test(NAME test_cross_check
               SOURCES test_cross_check.cc mpi_environment.cc
               LIBS coupling lab LABELS regression TIMEOUT 300)

# DEM RVE runs against their committed summaries (scripts/regenerate-references.sh), as the
# fem examples are checked: status, n_dofs, n_steps, the RVE counts and the Newton iterations
# exactly; the reaction history, the RVE updates and DEM steps, void ratio and initial stress
# within 1e-6; EXACT and CLOSE add keys.
function(coupling_example name prm reference timeout)
  cmake_parse_arguments(PARSE_ARGV 4 arg "" "" "EXACT;CLOSE")
  set(exact n_rves grains_per_rve newton_iterations step_cuts tangent_method ${arg_EXACT})
  set(close reaction_force_history_N_per_m rve_updates rve_dem_steps rve_void_ratio
            rve_initial_stress_xx_Pa rve_initial_stress_yy_Pa ${arg_CLOSE})
  add_test(NAME coupling_example_${name}
           COMMAND ${CMAKE_COMMAND} -DFEDEM=$<TARGET_FILE:fedem> -DPRM=${prm}
                   -DOUT=${CMAKE_BINARY_DIR}/tests/coupling_example_${name}
                   -DREFERENCE=${reference} -DRTOL=1e-6 "-DEXACT=${exact}" "-DCLOSE=${close}"
                   -P ${CMAKE_SOURCE_DIR}/tests/fem/check_example.cmake)
  set_tests_properties(coupling_example_${name} PROPERTIES LABELS regression TIMEOUT ${timeout}
    ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;HDF5_USE_FILE_LOCKING=FALSE")
endfunction()
if(TARGET fedem)
  # one element, 4 RVEs of 25 grains, 2 axial steps
  coupling_example(one_element_dem ${CMAKE_CURRENT_SOURCE_DIR}/data/one_element_dem.prm
                   ${CMAKE_CURRENT_SOURCE_DIR}/data/one_element_dem.summary.json 300)
  # the main job itself (examples/coupling/biaxial_dem.prm, README "Quick start"); its RVEs
  # are copies of one template and the mesh is homogeneous, so it localises nowhere: the onset
  # keys are compared as null
  coupling_example(former_main_job ${CMAKE_SOURCE_DIR}/examples/coupling/biaxial_dem.prm
                   ${CMAKE_CURRENT_SOURCE_DIR}/data/biaxial_dem.summary.json 600
                   EXACT localization_onset_step negative_second_order_work_qps_per_step
                   CLOSE min_normalized_det_acoustic_per_step)
  # the main job (examples/coupling/biaxial_band.prm, README "Quick start") reduced to 1 x 2
  # elements, 8 RVEs of 100 grains from a pool of 4 templates, 2 steps: the peak and band keys
  # exactly, the per-step localisation minimum within 1e-6
  coupling_example(main_job ${CMAKE_CURRENT_SOURCE_DIR}/data/main_job_reduced.prm
                   ${CMAKE_CURRENT_SOURCE_DIR}/data/main_job_reduced.summary.json 600
                   EXACT localization_onset_step negative_second_order_work_qps_per_step
                         peak_step band_detected band_kind band_arms band_reason rve_seed_policy
                         noise_floor_steps
                   CLOSE min_normalized_det_acoustic_per_step peak_reaction_force_N_per_m
                         rve_dem_steps_per_step)
  # the strip footing on DEM RVEs (examples/coupling/footing_dem.prm) reduced to 8 x 2
  # elements, 16 RVEs of 100 grains from a pool of 4 templates, 2 steps
  coupling_example(footing ${CMAKE_CURRENT_SOURCE_DIR}/data/footing_reduced.prm
                   ${CMAKE_CURRENT_SOURCE_DIR}/data/footing_reduced.summary.json 600
                   EXACT rve_seed_policy noise_floor_steps)
  # the speed-accuracy chart in its quick version (2 x 2 elements), on the main job's input
  add_test(NAME fedem_pareto_quick
           COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_pareto.py $<TARGET_FILE:fedem>
                   ${CMAKE_SOURCE_DIR}/examples/coupling/biaxial_band.prm
                   ${CMAKE_BINARY_DIR}/tests/fedem_pareto_quick)
  set_tests_properties(fedem_pareto_quick PROPERTIES LABELS regression TIMEOUT 900
    ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;HDF5_USE_FILE_LOCKING=FALSE")
  # the tangent methods through the peak (studies/through_peak.h): the quick version of the
  # example (1 element, 4 RVEs of 5 x 5 grains, 5 steps per method), the checker shown to
  # fail on its output with a row dropped, and the full example against its committed
  # summary (slow)
  # fedem size-scatter --quick on the main job's material, the scatter recomputed from the
  # samples by the checker; the checker fails on a tampered copy
  add_test(NAME fedem_size_scatter_quick
           COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_size_scatter.py quick
                   $<TARGET_FILE:fedem> ${CMAKE_SOURCE_DIR}/examples/coupling/biaxial_band.prm
                   ${CMAKE_SOURCE_DIR}/examples/fem/biaxial_elastic.prm
                   ${CMAKE_BINARY_DIR}/tests/fedem_size_scatter_quick)
  set_tests_properties(fedem_size_scatter_quick PROPERTIES LABELS regression TIMEOUT 300
    FIXTURES_SETUP size_scatter_quick
    ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;HDF5_USE_FILE_LOCKING=FALSE")
  add_test(NAME fedem_size_scatter_checker_fails_on_a_changed_stress
           COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_size_scatter.py tampered
                   ${CMAKE_BINARY_DIR}/tests/fedem_size_scatter_quick)
  set_tests_properties(fedem_size_scatter_checker_fails_on_a_changed_stress PROPERTIES
    LABELS unit TIMEOUT 30 FIXTURES_REQUIRED size_scatter_quick)
  add_test(NAME fedem_through_peak_quick
           COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_through_peak.py quick
                   $<TARGET_FILE:fedem> ${CMAKE_SOURCE_DIR}/examples/stability/through_peak.prm
                   ${CMAKE_BINARY_DIR}/tests/fedem_through_peak_quick)
  set_tests_properties(fedem_through_peak_quick PROPERTIES LABELS regression TIMEOUT 300
    FIXTURES_SETUP through_peak_quick
    ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;HDF5_USE_FILE_LOCKING=FALSE")
  add_test(NAME fedem_through_peak_checker_fails_on_a_dropped_row
           COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_through_peak.py tampered
                   ${CMAKE_BINARY_DIR}/tests/fedem_through_peak_quick)
  set_tests_properties(fedem_through_peak_checker_fails_on_a_dropped_row PROPERTIES
    LABELS unit TIMEOUT 30 FIXTURES_REQUIRED through_peak_quick)
  add_test(NAME fedem_through_peak_example
           COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_through_peak.py full
                   $<TARGET_FILE:fedem> ${CMAKE_SOURCE_DIR}/examples/stability/through_peak.prm
                   ${CMAKE_BINARY_DIR}/tests/fedem_through_peak_example
                   ${CMAKE_SOURCE_DIR}/examples/stability/through_peak/summary.json)
  set_tests_properties(fedem_through_peak_example PROPERTIES LABELS slow TIMEOUT 1800
    ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;HDF5_USE_FILE_LOCKING=FALSE")
  # the band's mesh dependence with DEM RVEs and the adaptive layer (studies/mesh_study.h on
  # examples/stability/mesh_dependence_adaptive.prm, whose includes are relative to the
  # repository's root): --quick (2 x 4, 3 x 6, 4 x 8 cells, 10 steps to 2 %) checked against
  # its own run directories; the full study (slow, about an hour on 2 cores) against the
  # committed examples/stability/mesh_dependence_adaptive/summary.json
  set(MESH_STUDY_ADAPTIVE_PRM ${CMAKE_SOURCE_DIR}/examples/stability/mesh_dependence_adaptive.prm)
  add_test(NAME fedem_mesh_study_adaptive_quick
           COMMAND /usr/bin/python3 ${CMAKE_SOURCE_DIR}/tests/fem/check_mesh_study.py quick
                   $<TARGET_FILE:fedem> ${MESH_STUDY_ADAPTIVE_PRM}
                   ${CMAKE_BINARY_DIR}/tests/fedem_mesh_study_adaptive_quick
           WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
  set_tests_properties(fedem_mesh_study_adaptive_quick PROPERTIES LABELS regression TIMEOUT 600
    ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;HDF5_USE_FILE_LOCKING=FALSE")
  add_test(NAME fedem_mesh_study_adaptive
           COMMAND /usr/bin/python3 ${CMAKE_SOURCE_DIR}/tests/fem/check_mesh_study.py full
                   $<TARGET_FILE:fedem> ${MESH_STUDY_ADAPTIVE_PRM}
                   ${CMAKE_BINARY_DIR}/tests/fedem_mesh_study_adaptive
                   ${CMAKE_SOURCE_DIR}/examples/stability/mesh_dependence_adaptive
           WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
  set_tests_properties(fedem_mesh_study_adaptive PROPERTIES LABELS "regression;slow" TIMEOUT 10800
    ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;HDF5_USE_FILE_LOCKING=FALSE")
  # the load-displacement comparison of the studies' READMEs (scripts/compare_curves.py)
  add_test(NAME compare_curves_analytic
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_compare_curves.py
                   ${CMAKE_SOURCE_DIR}/scripts/compare_curves.py
                   ${CMAKE_BINARY_DIR}/tests/compare_curves_analytic)
  set_tests_properties(compare_curves_analytic PROPERTIES LABELS unit TIMEOUT 30)
  # the committed stability report is the assembly of its committed parts
  add_test(NAME stability_report_up_to_date
           COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_stability_report.py
                   ${CMAKE_SOURCE_DIR}/scripts/stability_report.py
                   ${CMAKE_SOURCE_DIR}/examples/stability)
  set_tests_properties(stability_report_up_to_date PROPERTIES LABELS unit TIMEOUT 30)
  # ... and the reduced input follows the main job's (only the listed entries differ)
  add_test(NAME coupling_main_job_reduced_follows_main_job
           COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_band_run.py reduced
                   ${CMAKE_SOURCE_DIR}/examples/coupling/biaxial_band.prm
                   ${CMAKE_CURRENT_SOURCE_DIR}/data/main_job_reduced.prm)
  set_tests_properties(coupling_main_job_reduced_follows_main_job PROPERTIES LABELS unit TIMEOUT 30)
endif()

# `fedem run` refuses bad DEM RVE entries (non-zero exit, message naming the entry).
if(TARGET fedem)
  foreach(case "bad_probe_size|Probe size" "bad_seed_policy|Seed policy"
               "bad_sub_ramps|protocol.max_sub_ramps"
               "fractional_sub_ramps|Protocol maximum sub-ramps = 2.5")
    string(REPLACE "|" ";" parts "${case}")
    list(GET parts 0 file)
    list(GET parts 1 expect)
    add_test(NAME coupling_fedem_rejects_${file}
             COMMAND ${CMAKE_COMMAND} -DFEDEM=$<TARGET_FILE:fedem>
                     -DPRM=${CMAKE_CURRENT_SOURCE_DIR}/data/${file}.prm "-DEXPECT=${expect}"
                     -P ${CMAKE_SOURCE_DIR}/tests/fem/check_bad_prm.cmake)
    set_tests_properties(coupling_fedem_rejects_${file} PROPERTIES LABELS unit TIMEOUT 30)
  endforeach()
endif()

# The shear-band example's machinery (examples/coupling/biaxial_band.prm): the template cache
# gives bit-identical results cold and warm and refuses another seed's file; a reduced run
# (2 x 4 elements, 32 RVEs of 5 x 5 grains, 2 steps) reports the peak and band keys of
# summary.json consistently with load_displacement.csv.
if(TARGET fedem)
  foreach(kind cache band)
    if(kind STREQUAL "cache")
      set(prm ${CMAKE_CURRENT_SOURCE_DIR}/data/template_cache.prm)
    else()
      set(prm ${CMAKE_CURRENT_SOURCE_DIR}/data/band_reduced.prm)
    endif()
    add_test(NAME coupling_band_${kind}
             COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_band_run.py ${kind}
                     $<TARGET_FILE:fedem> ${prm} ${CMAKE_BINARY_DIR}/tests/coupling_band_${kind})
    set_tests_properties(coupling_band_${kind} PROPERTIES LABELS unit TIMEOUT 300
      ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;HDF5_USE_FILE_LOCKING=FALSE")
  endforeach()
endif()
