# Third-party libraries of dem/ (Eigen, CGAL, HDF5) and of the tests.
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(CGAL REQUIRED)

# One HDF5 only: the OpenMPI flavour that deal.II links (STACK.md).
set(HDF5_PREFER_PARALLEL TRUE)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(MPI REQUIRED COMPONENTS C)
if(NOT HDF5_IS_PARALLEL)
  message(WARNING "HDF5 found is not the parallel (OpenMPI) flavour: ${HDF5_C_LIBRARIES}")
endif()
add_library(fedem_hdf5 INTERFACE)
target_include_directories(fedem_hdf5 SYSTEM INTERFACE ${HDF5_C_INCLUDE_DIRS})
target_compile_definitions(fedem_hdf5 INTERFACE ${HDF5_C_DEFINITIONS})
target_link_libraries(fedem_hdf5 INTERFACE ${HDF5_C_LIBRARIES} MPI::MPI_C)

find_package(GTest REQUIRED)
find_package(Threads REQUIRED)
