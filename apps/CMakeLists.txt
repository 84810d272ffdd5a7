# Command-line programs; they land in build/bin/.
file(GLOB RVE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/rve/*.cc)
if(RVE_SOURCES)
  add_executable(rve ${RVE_SOURCES})
  target_link_libraries(rve PRIVATE dem)
endif()

if(FEDEM_WITH_DEALII AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/fedem/CMakeLists.txt)
  add_subdirectory(fedem)
endif()
