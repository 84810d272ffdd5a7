# Unit tests of the analysis mathematics of the rve laboratory, on synthetic data.
fedem_add_test(NAME test_envelope_analysis SOURCES test_envelope_analysis.cc LIBS rve_lab LABELS unit TIMEOUT 60)
fedem_add_test(NAME test_ratcheting SOURCES test_ratcheting.cc LIBS rve_lab LABELS unit TIMEOUT 60)
