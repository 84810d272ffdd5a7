# Benchmark programs: they print JSON numbers, they are not tests.
file(GLOB DEM_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/dem_*.cc)
if(DEM_BENCH_SOURCES)
  add_executable(dem_bench ${DEM_BENCH_SOURCES})
  target_link_libraries(dem_bench PRIVATE dem CGAL::CGAL)
endif()
if(FEDEM_WITH_DEALII AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/fem/CMakeLists.txt)
  add_subdirectory(fem)
endif()
