# Tests of the coupling library. Labels: unit, regression, mpi, slow.
fedem_add_test(NAME test_dem_rve_material
               SOURCES test_dem_rve_material.cc
               LIBS coupling LABELS unit TIMEOUT 120)

fedem_add_test(NAME test_coupling_solver
               SOURCES test_coupling_solver.cc
               LIBS coupling LABELS unit TIMEOUT 120)
