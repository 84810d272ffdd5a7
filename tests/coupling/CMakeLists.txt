# Tests of the coupling library. Labels: unit, regression, mpi, slow.
fedem_add_test(NAME test_dem_rve_material
               SOURCES test_dem_rve_material.cc
               LIBS coupling LABELS unit TIMEOUT 120)
fedem_add_test(NAME test_coupling_parameters
               SOURCES test_coupling_parameters.cc
               LIBS coupling LABELS unit TIMEOUT 60)
fedem_add_test(NAME test_cross_check
               SOURCES test_cross_check.cc
               LIBS coupling LABELS regression TIMEOUT 300)

# `fedem run` refuses bad DEM RVE entries (non-zero exit, message naming the entry).
if(TARGET fedem)
  foreach(case "bad_probe_size|Probe size" "bad_seed_policy|DEM RVE/Seed policy")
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
