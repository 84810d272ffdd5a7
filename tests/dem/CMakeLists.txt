# Unit and regression tests of the dem library. One executable per file.
fedem_add_test(NAME test_polygon SOURCES test_polygon.cc LIBS dem LABELS unit TIMEOUT 60)
fedem_add_test(NAME test_integrator SOURCES test_integrator.cc LIBS dem LABELS unit TIMEOUT 60)
fedem_add_test(NAME test_voronoi SOURCES test_voronoi.cc LIBS dem LABELS unit TIMEOUT 60)
fedem_add_test(NAME test_state_io SOURCES test_state_io.cc LIBS dem LABELS unit TIMEOUT 120)
# The test edits attributes of saved files to check the version and format errors.
target_link_libraries(test_state_io PRIVATE fedem_hdf5)
fedem_add_test(NAME test_contact_law SOURCES test_contact_law.cc LIBS dem LABELS unit TIMEOUT 120)
fedem_add_test(NAME test_voronoi_statistics SOURCES test_voronoi_statistics.cc LIBS dem LABELS regression TIMEOUT 120)
add_test(NAME test_rve_cli
         COMMAND ${CMAKE_COMMAND} -DRVE=$<TARGET_FILE:rve> -DOUT=${CMAKE_BINARY_DIR}/tests/rve_cli
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/test_rve_cli.cmake)
set_tests_properties(test_rve_cli PROPERTIES LABELS unit TIMEOUT 60)
fedem_add_test(NAME test_polygon_intersection_cgal SOURCES test_polygon_intersection_cgal.cc LIBS dem CGAL::CGAL LABELS unit TIMEOUT 300)
fedem_add_test(NAME test_contour_strain SOURCES test_contour_strain.cc LIBS dem LABELS unit TIMEOUT 60)
fedem_add_test(NAME test_membrane SOURCES test_membrane.cc LIBS dem LABELS unit TIMEOUT 300
               SANITIZED_FILTER -Membrane.Equilibrium*:Membrane.ThresholdPi*:Membrane.InsertionIsMonotone*:Membrane.FrozenMembrane*)
fedem_add_test(NAME test_snapshot SOURCES test_snapshot.cc LIBS dem LABELS unit TIMEOUT 60)
fedem_add_test(NAME test_fabric SOURCES test_fabric.cc LIBS dem LABELS unit TIMEOUT 60)
fedem_add_test(NAME test_polygon_intersection SOURCES test_polygon_intersection.cc LIBS dem LABELS unit TIMEOUT 60)
fedem_add_test(NAME test_neighbor_search SOURCES test_neighbor_search.cc LIBS dem LABELS unit TIMEOUT 60)
fedem_add_test(NAME test_periodic_cell SOURCES test_periodic_cell.cc LIBS dem LABELS unit TIMEOUT 600 SANITIZED_SKIP)
fedem_add_test(NAME test_periodic_preparation SOURCES test_periodic_preparation.cc LIBS dem LABELS regression TIMEOUT 600)
fedem_add_test(NAME test_relaxation_chatter SOURCES test_relaxation_chatter.cc LIBS dem LABELS unit TIMEOUT 120 ARGS --gtest_filter=RelaxationChatter.* SANITIZED_SKIP)
if(TARGET test_relaxation_chatter)
  add_test(NAME test_relaxation_chatter_preparation COMMAND test_relaxation_chatter --gtest_filter=RelaxationChatterPreparation.* WORKING_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  set_tests_properties(test_relaxation_chatter_preparation PROPERTIES LABELS slow TIMEOUT 3600)
endif()
fedem_add_test(NAME test_box_preparation SOURCES test_box_preparation.cc LIBS dem LABELS regression TIMEOUT 300)
fedem_add_test(NAME test_condensed_tangent SOURCES test_condensed_tangent.cc LIBS dem LABELS unit TIMEOUT 120
               SANITIZED_FILTER -CondensedTangent.AgreesWithProbeOnPreparedSample)
fedem_add_test(NAME test_polygon_walk SOURCES test_polygon_walk.cc LIBS dem LABELS unit TIMEOUT 120)
fedem_add_test(NAME test_hot_path SOURCES test_hot_path.cc LIBS dem LABELS unit TIMEOUT 300)
fedem_add_test(NAME test_relaxation SOURCES test_relaxation.cc LIBS dem LABELS unit TIMEOUT 300
               SANITIZED_FILTER -CriticalTimeStep.SampleEstimateBelowMeasuredLimit)
fedem_add_test(NAME test_membrane_sample SOURCES test_membrane_sample.cc LIBS dem LABELS unit TIMEOUT 120)
