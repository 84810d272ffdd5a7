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

# Services of the experiments (parallel map, statistics, pass rule, CSV) and the stress probes.
fedem_add_test(NAME test_experiment SOURCES test_experiment.cc LIBS rve_lab LABELS unit TIMEOUT 60)

# `rve envelope` on a tiny sample: the summary has every key of the issue and fits.csv its
# header; a second run with another thread count writes bit-identical data.
set(RVE_ENVELOPE_SMOKE_ARGS "--cells 5 --directions 8 --qs-directions 2 --no-plot")
add_test(NAME rve_envelope_smoke
         COMMAND sh -c "rm -rf a b && '$<TARGET_FILE:rve>' envelope ${RVE_ENVELOPE_SMOKE_ARGS} --threads 2 --out a && for k in E_Pa nu alpha yield_direction_deg flow_direction_deg plastic_modulus_Pa d2W theta_deg measured model d2W_min unstable_directions_deg sliding_fraction fabric a0 a1 a2 c0 c1 c2 fit_residual_elastoplastic fit_residual_hypoplastic dsigma_Pa quasi_static_change; do grep -q \"\\\"$k\\\"\" a/summary.json || { echo missing key $k; exit 1; }; done && grep -q '\"status\": \"ok\"' a/summary.json && head -1 a/fits.csv | grep -qx 'law,E_Pa,nu,alpha,phi_deg,psi_deg,h_Pa,M11,M12,M21,M22,m1,m2,residual' && test $(grep -c '^elastoplastic,\\|^hypoplastic,' a/fits.csv) -eq 2 && '$<TARGET_FILE:rve>' envelope ${RVE_ENVELOPE_SMOKE_ARGS} --threads 1 --out b && cmp a/envelope.csv b/envelope.csv && cmp a/fits.csv b/fits.csv")
set_tests_properties(rve_envelope_smoke PROPERTIES LABELS regression TIMEOUT 120
                     WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})

# Bad arguments: exit code 2 and a message naming the argument.
add_test(NAME rve_envelope_bad_arguments
         COMMAND sh -c "('$<TARGET_FILE:rve>' envelope --sigma1 2e5 --out bad_env 2> bad.txt; test $? -eq 2) && grep -q -- '--sigma2' bad.txt && ('$<TARGET_FILE:rve>' envelope --directions x --out bad_env 2> bad.txt; test $? -eq 2) && grep -q -- '--directions' bad.txt")
set_tests_properties(rve_envelope_bad_arguments PROPERTIES LABELS unit TIMEOUT 30
                     WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
