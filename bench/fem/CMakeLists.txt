# fem_bench: assembly and solve time per Newton iteration vs dofs (prints JSON).
add_executable(fem_bench fem_bench.cc)
target_link_libraries(fem_bench fem)
deal_ii_setup_target(fem_bench)
