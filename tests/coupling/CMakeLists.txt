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
