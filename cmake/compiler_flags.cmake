# Warnings and floating-point flags shared by every target of the project.
# -ffp-contract=off pins the rounding of a*b+c so that results are bit-identical
# between builds and machines (STACK.md, determinism).
add_library(fedem_flags INTERFACE)
target_compile_options(fedem_flags INTERFACE
  -Wall -Wextra -Woverloaded-virtual -Wsuggest-override -Wsign-compare
  -ffp-contract=off)

# scripts/test-sanitize.sh runs the dem/ and util/ unit tests so built; every UBSan report
# ends the program (no recovery), so that it fails its test.
option(FEDEM_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
if(FEDEM_SANITIZE)
  target_compile_options(fedem_flags INTERFACE -fsanitize=address,undefined
    -fno-sanitize-recover=undefined -fno-omit-frame-pointer -g1)
  target_link_options(fedem_flags INTERFACE -fsanitize=address,undefined)
  # lets a test run a smaller variant of itself (e.g. fewer random polygon pairs)
  target_compile_definitions(fedem_flags INTERFACE FEDEM_SANITIZED_BUILD=1)
endif()

# libFuzzer targets (fuzz/README.md): every target instrumented for coverage and ASan; the
# fuzzers themselves add -fsanitize=fuzzer (its main). Clang only.
option(FEDEM_FUZZ "Build the libFuzzer targets of fuzz/ (clang)" OFF)
if(FEDEM_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "FEDEM_FUZZ=ON needs clang (CMAKE_CXX_COMPILER=clang++), not ${CMAKE_CXX_COMPILER_ID}")
  endif()
  target_compile_options(fedem_flags INTERFACE
    -fsanitize=fuzzer-no-link,address -fno-omit-frame-pointer -g)
  target_link_options(fedem_flags INTERFACE -fsanitize=address)
endif()

# deal.II's cache initialisation empties CMAKE_CXX_FLAGS_<CONFIG> (its own flags travel with
# deal_ii_setup_target), so the optimisation level of our own targets is set here.
target_compile_options(fedem_flags INTERFACE
  $<$<CONFIG:Release>:-O3>
  $<$<CONFIG:Debug>:-O0 -g>)
target_compile_definitions(fedem_flags INTERFACE $<$<CONFIG:Release>:NDEBUG>)
