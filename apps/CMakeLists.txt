# Command-line programs; they land in build/bin/.
# apps/rve: the program is rve_main.cc + cli.cc + the subcommands cmd_*.cc (they register
# themselves at static initialisation, so they must be linked as objects, not from an
# archive); every other apps/rve/*.cc is the laboratory library `rve_lab`, which the tests
# link too.
file(GLOB RVE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/rve/*.cc)
set(RVE_PROGRAM_REGEX "/rve/(rve_main|cli|cmd_[^/]*)\\.cc$")
set(RVE_PROGRAM_SOURCES ${RVE_SOURCES})
list(FILTER RVE_PROGRAM_SOURCES INCLUDE REGEX "${RVE_PROGRAM_REGEX}")
set(RVE_LAB_SOURCES ${RVE_SOURCES})
list(FILTER RVE_LAB_SOURCES EXCLUDE REGEX "${RVE_PROGRAM_REGEX}")
# nlohmann/json (Debian nlohmann-json3-dev) reads the experiments' summaries in `rve reproduce`.
find_package(nlohmann_json 3 REQUIRED)
if(RVE_LAB_SOURCES)
  add_library(rve_lab STATIC ${RVE_LAB_SOURCES})
  target_include_directories(rve_lab PUBLIC ${PROJECT_SOURCE_DIR})
  target_link_libraries(rve_lab PUBLIC dem nlohmann_json::nlohmann_json)
  target_compile_definitions(rve_lab PRIVATE FEDEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
if(RVE_PROGRAM_SOURCES)
  add_executable(rve ${RVE_PROGRAM_SOURCES})
  if(TARGET rve_lab)
    target_link_libraries(rve PRIVATE rve_lab)
  else()
    target_link_libraries(rve PRIVATE dem)
  endif()
endif()

if(FEDEM_WITH_DEALII AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/fedem/CMakeLists.txt)
  add_subdirectory(fedem)
endif()
