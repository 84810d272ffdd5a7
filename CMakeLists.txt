cmake_minimum_required(VERSION 3.16)

# deal.II must be found before project() so that its compiler and build-type
# defaults apply (STACK.md: its Debug/Release library follows CMAKE_BUILD_TYPE).
option(FEDEM_WITH_DEALII "Build the deal.II based fem/ and coupling/ libraries" ON)
if(FEDEM_WITH_DEALII)
  find_package(deal.II 9.4 QUIET HINTS ${DEAL_II_DIR} $ENV{DEAL_II_DIR})
  if(deal.II_FOUND)
    deal_ii_initialize_cached_variables()
  else()
    message(WARNING "deal.II not found: fem/ and coupling/ are not built")
    set(FEDEM_WITH_DEALII OFF)
  endif()
endif()

if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Debug or Release" FORCE)
endif()

project(fedem LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

include(cmake/compiler_flags.cmake)
include(cmake/dependencies.cmake)

enable_testing()

add_subdirectory(util)
add_subdirectory(dem)
if(FEDEM_WITH_DEALII AND EXISTS ${CMAKE_SOURCE_DIR}/fem/CMakeLists.txt)
  add_subdirectory(fem)
  if(EXISTS ${CMAKE_SOURCE_DIR}/coupling/CMakeLists.txt)
    add_subdirectory(coupling)
  endif()
endif()
add_subdirectory(lab)
if(TARGET coupling)
  add_subdirectory(studies)
endif()
add_subdirectory(apps)
add_subdirectory(examples)
add_subdirectory(tests)
add_subdirectory(fuzz)
add_subdirectory(bench)
