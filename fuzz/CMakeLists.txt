# Fuzz targets of the file readers (README.md here). fuzz_replay (any compiler) replays the
# committed corpus in the default suite; with -DFEDEM_FUZZ=ON (clang) one libFuzzer
# executable per target: fuzz_state, fuzz_state_rehashed, and with deal.II fuzz_checkpoint
# and fuzz_prm.
add_library(fuzz_targets STATIC targets.cc)
target_include_directories(fuzz_targets PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(fuzz_targets PUBLIC dem util fedem_flags)
set(FUZZ_TARGETS state state_rehashed)
if(TARGET coupling)
  target_link_libraries(fuzz_targets PUBLIC coupling fem)
  target_compile_definitions(fuzz_targets PRIVATE FEDEM_FUZZ_WITH_FEM)
  list(APPEND FUZZ_TARGETS checkpoint prm)
endif()

add_executable(fuzz_replay replay_main.cc)
target_link_libraries(fuzz_replay PRIVATE fuzz_targets)

foreach(target ${FUZZ_TARGETS})
  add_test(NAME fuzz_replay_${target}
           COMMAND fuzz_replay ${target} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${target})
  set_tests_properties(fuzz_replay_${target} PROPERTIES LABELS unit TIMEOUT 120
                       ENVIRONMENT "HDF5_USE_FILE_LOCKING=FALSE")
endforeach()

if(FEDEM_FUZZ)
  foreach(target ${FUZZ_TARGETS})
    add_executable(fuzz_${target} libfuzzer_main.cc)
    target_compile_definitions(fuzz_${target} PRIVATE FEDEM_FUZZ_TARGET="${target}")
    target_link_libraries(fuzz_${target} PRIVATE fuzz_targets)
    target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
  endforeach()
endif()
