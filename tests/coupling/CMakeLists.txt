# Tests of the coupling library. Labels: unit, regression, mpi, slow.
fedem_add_test(NAME test_dem_rve_material
               SOURCES test_dem_rve_material.cc
               LIBS coupling LABELS unit TIMEOUT 120)
if(TARGET fedem)
  add_test(NAME test_compare_tangents
           COMMAND ${CMAKE_COMMAND} -DFEDEM=$<TARGET_FILE:fedem>
                   -DOUT=${CMAKE_BINARY_DIR}/tests/compare_tangents
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/test_compare_tangents.cmake)
  set_tests_properties(test_compare_tangents PROPERTIES LABELS unit TIMEOUT 120
    ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;HDF5_USE_FILE_LOCKING=FALSE")
endif()
fedem_add_test(NAME test_compare_tangents_unit
               SOURCES test_compare_tangents_unit.cc ${CMAKE_SOURCE_DIR}/apps/fedem/compare_tangents.cc
                       ${CMAKE_SOURCE_DIR}/apps/rve/cli.cc
               LIBS coupling rve_lab LABELS unit TIMEOUT 60)
target_compile_definitions(test_compare_tangents_unit PRIVATE FEDEM_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
