# GoogleTest suites. Labels: unit, regression, mpi, slow. Every test has a TIMEOUT.
include(GoogleTest)

# fedem_add_test(NAME name SOURCES ... LIBS ... LABELS ... TIMEOUT seconds [ARGS ...]
#                [SANITIZED_FILTER gtest-filter] [SANITIZED_SKIP])
# In a sanitized build (FEDEM_SANITIZE, scripts/test-sanitize.sh) only the unit tests are
# built and registered, with their timeout tripled; SANITIZED_FILTER (a --gtest_filter
# pattern) leaves out the cases that prepare and run whole samples, SANITIZED_SKIP the whole
# test: ASan + UBSan run this DEM about 16 times slower (README "Reliability").
function(fedem_add_test)
  cmake_parse_arguments(T "SANITIZED_SKIP" "NAME;TIMEOUT;SANITIZED_FILTER" "SOURCES;LIBS;LABELS;ARGS" ${ARGN})
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 120)
  endif()
  if(FEDEM_SANITIZE)
    if(T_SANITIZED_SKIP OR NOT "unit" IN_LIST T_LABELS)
      return()
    endif()
    math(EXPR T_TIMEOUT "3 * ${T_TIMEOUT}")
    if(T_SANITIZED_FILTER)
      list(APPEND T_ARGS "--gtest_filter=${T_SANITIZED_FILTER}")
    endif()
  endif()
  add_executable(${T_NAME} ${T_SOURCES})
  target_link_libraries(${T_NAME} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main)
  set_target_properties(${T_NAME} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  add_test(NAME ${T_NAME} COMMAND ${T_NAME} ${T_ARGS} WORKING_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  set_tests_properties(${T_NAME} PROPERTIES LABELS "${T_LABELS}" TIMEOUT ${T_TIMEOUT})
endfunction()

add_subdirectory(util)
add_subdirectory(dem)
if(TARGET lab)
  add_subdirectory(rve)
endif()
if(FEDEM_WITH_DEALII AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/fem/CMakeLists.txt)
  add_subdirectory(fem)
endif()
if(FEDEM_WITH_DEALII AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/coupling/CMakeLists.txt)
  add_subdirectory(coupling)
endif()
if(TARGET fedem)
  add_subdirectory(faults)
endif()
