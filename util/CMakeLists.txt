# util: infrastructure below dem/ and fem/ (JSON writer, hash, HDF5 handles, atomic files,
# parallel_for, assertions, provenance); no deal.II, no Eigen.
# The commit of the source tree, fixed at configure time ("unknown" outside a git tree).
find_package(Git QUIET)
set(FEDEM_BUILD_COMMIT unknown)
if(GIT_FOUND)
  execute_process(COMMAND ${GIT_EXECUTABLE} describe --always --dirty
                  WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}
                  OUTPUT_VARIABLE FEDEM_GIT_DESCRIBE OUTPUT_STRIP_TRAILING_WHITESPACE
                  RESULT_VARIABLE FEDEM_GIT_RESULT ERROR_QUIET)
  if(FEDEM_GIT_RESULT EQUAL 0 AND FEDEM_GIT_DESCRIBE)
    set(FEDEM_BUILD_COMMIT ${FEDEM_GIT_DESCRIBE})
  endif()
endif()
configure_file(build_info.h.in ${CMAKE_CURRENT_BINARY_DIR}/generated/util/build_info.h @ONLY)

add_library(util STATIC
  assert.cc atomic_file.cc hdf5.cc json_writer.cc parallel_for.cc provenance.cc resources.cc
  user_block.cc)
target_include_directories(util PUBLIC ${CMAKE_SOURCE_DIR}
                           PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(util PUBLIC fedem_flags fedem_hdf5 Threads::Threads)
set_target_properties(util PROPERTIES POSITION_INDEPENDENT_CODE ON)
