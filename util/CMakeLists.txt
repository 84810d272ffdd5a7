# util: infrastructure below dem/ and fem/ (JSON writer, hash, HDF5 handles, atomic files,
# parallel_for, assertions); no deal.II, no Eigen.
add_library(util STATIC assert.cc atomic_file.cc hdf5.cc json_writer.cc parallel_for.cc)
target_include_directories(util PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(util PUBLIC fedem_flags fedem_hdf5 Threads::Threads)
set_target_properties(util PROPERTIES POSITION_INDEPENDENT_CODE ON)
