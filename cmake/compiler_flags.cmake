# Warnings and floating-point flags shared by every target of the project.
# -ffp-contract=off pins the rounding of a*b+c so that results are bit-identical
# between builds and machines (STACK.md, determinism).
add_library(fedem_flags INTERFACE)
target_compile_options(fedem_flags INTERFACE
  -Wall -Wextra -Woverloaded-virtual -Wsuggest-override -Wsign-compare
  -ffp-contract=off)

option(FEDEM_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
if(FEDEM_SANITIZE)
  target_compile_options(fedem_flags INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer)
  target_link_options(fedem_flags INTERFACE -fsanitize=address,undefined)
endif()
