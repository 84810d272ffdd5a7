# Unit and regression tests of the dem library. One executable per file.
fedem_add_test(NAME test_polygon SOURCES test_polygon.cc LIBS dem LABELS unit TIMEOUT 60)
fedem_add_test(NAME test_voronoi SOURCES test_voronoi.cc LIBS dem LABELS unit TIMEOUT 60)
