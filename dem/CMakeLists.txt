# The 2D polygon discrete-element library (no deal.II).
# CGAL (and its -frounding-math) is confined to the Voronoi generator.
add_library(dem_voronoi OBJECT voronoi_packing.cc)
target_include_directories(dem_voronoi PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(dem_voronoi PUBLIC Eigen3::Eigen fedem_flags PRIVATE CGAL::CGAL)
set_target_properties(dem_voronoi PROPERTIES POSITION_INDEPENDENT_CODE ON)

file(GLOB DEM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
list(REMOVE_ITEM DEM_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/voronoi_packing.cc)
add_library(dem STATIC ${DEM_SOURCES} $<TARGET_OBJECTS:dem_voronoi>)
target_include_directories(dem PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(dem
  PUBLIC util Eigen3::Eigen fedem_flags
  PRIVATE fedem_hdf5 Threads::Threads)
target_link_libraries(dem PRIVATE $<LINK_ONLY:CGAL::CGAL>)
set_target_properties(dem PROPERTIES POSITION_INDEPENDENT_CODE ON)
