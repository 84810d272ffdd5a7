# The 2D polygon discrete-element library (no deal.II).
file(GLOB DEM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(dem STATIC ${DEM_SOURCES})
target_include_directories(dem PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(dem
  PUBLIC Eigen3::Eigen fedem_flags
  PRIVATE CGAL::CGAL fedem_hdf5 Threads::Threads)
set_target_properties(dem PROPERTIES POSITION_INDEPENDENT_CODE ON)
