# Unit and regression tests of the dem library. One executable per file.
fedem_add_test(NAME test_polygon SOURCES test_polygon.cc LIBS dem LABELS unit TIMEOUT 60)
