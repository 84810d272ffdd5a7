# coupling: the DEM RVE as an fem::Material (MODEL.md §9); links both dem and fem.
# nlohmann/json reads the size scatter table (size_scatter.h).
find_package(nlohmann_json 3 REQUIRED)
add_library(coupling adaptive_rve_material.cc condensed_tangent_record.cc dem_rve_material.cc
            parameters.cc size_scatter.cc template_cache.cc)
target_include_directories(coupling PUBLIC ${CMAKE_SOURCE_DIR})
target_include_directories(coupling SYSTEM PUBLIC ${DEAL_II_INCLUDE_DIRS})
target_link_libraries(coupling dem fem fedem_flags nlohmann_json::nlohmann_json)
deal_ii_setup_target(coupling)
