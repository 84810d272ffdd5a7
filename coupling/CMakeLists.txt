# coupling: the DEM RVE as an fem::Material (MODEL.md §9); links both dem and fem.
add_library(coupling adaptive_rve_material.cc condensed_tangent_record.cc dem_rve_material.cc
            parameters.cc template_cache.cc)
target_include_directories(coupling PUBLIC ${CMAKE_SOURCE_DIR})
target_include_directories(coupling SYSTEM PUBLIC ${DEAL_II_INCLUDE_DIRS})
target_link_libraries(coupling dem fem fedem_flags)
deal_ii_setup_target(coupling)
