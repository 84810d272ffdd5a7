# Unit tests of the analysis mathematics of the rve laboratory, on synthetic data.
fedem_add_test(NAME test_envelope_analysis SOURCES test_envelope_analysis.cc LIBS rve_lab LABELS unit TIMEOUT 60)
fedem_add_test(NAME test_ratcheting SOURCES test_ratcheting.cc LIBS rve_lab LABELS unit TIMEOUT 60)

# `rve strain-path` runs a short path on a 5×5 RVE and writes its summary; a malformed path
# is refused.
add_test(NAME rve_strain_path_smoke
         COMMAND rve strain-path --cells 5 --path "0,-1e-4,0;0,-2e-4,0" --tangent
                 --out ${CMAKE_BINARY_DIR}/tests/rve_strain_path)
set_tests_properties(rve_strain_path_smoke PROPERTIES LABELS regression TIMEOUT 120)
add_test(NAME rve_strain_path_bad_path COMMAND rve strain-path --path "1,2" --out ${CMAKE_BINARY_DIR}/tests/rve_strain_path_bad)
set_tests_properties(rve_strain_path_bad_path PROPERTIES LABELS unit TIMEOUT 30 WILL_FAIL TRUE)

# Biaxial and cyclic tests of `rve` (apps/rve/biaxial_test.h, cyclic_test.h).
fedem_add_test(NAME test_biaxial_analysis SOURCES test_biaxial_analysis.cc LIBS rve_lab LABELS unit TIMEOUT 60)
fedem_add_test(NAME test_cyclic_loading SOURCES test_cyclic_loading.cc LIBS rve_lab LABELS regression TIMEOUT 120)
foreach(which biaxial cyclic)
  add_test(NAME rve_${which}_smoke
           COMMAND ${CMAKE_COMMAND} -DRVE=$<TARGET_FILE:rve> -DOUT=${CMAKE_BINARY_DIR}/tests/rve_${which}_smoke
                   -DWHICH=${which} -P ${CMAKE_CURRENT_SOURCE_DIR}/test_biaxial_cli.cmake)
  set_tests_properties(rve_${which}_smoke PROPERTIES LABELS regression TIMEOUT 120)
endforeach()
