# studies: the FE-level studies (tangent comparison, ...) beside coupling/: they run fem
# problems with coupling and fem materials and the lab's envelope laws; `fedem` drives them.
add_library(studies STATIC compare_tangents.cc mesh_study.cc onset_comparison.cc pareto.cc run_problem.cc
            size_scatter.cc study_output.cc through_peak.cc)
target_include_directories(studies PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(studies coupling fem lab fedem_flags)
deal_ii_setup_target(studies)
