# Checks shared by the command-line tests (cmake -P scripts under tests/): include this file
# with include(${CMAKE_CURRENT_LIST_DIR}/../../cmake/cli_checks.cmake).

# check("<if() condition>" "<message>"): the condition is re-parsed, so it may hold several
# words (e.g. "n EQUAL 100"); fails the test with the message when it does not hold.
function(check condition message)
  cmake_language(EVAL CODE "if(NOT (${condition}))
  message(FATAL_ERROR \"check failed: \${message}\")
endif()")
endfunction()

# json_get(<out> <variable holding the JSON text> <member path...>): the value, or a failure.
function(json_get out json_variable)
  string(JSON value ERROR_VARIABLE error GET "${${json_variable}}" ${ARGN})
  if(error)
    message(FATAL_ERROR "summary.json: ${error}")
  endif()
  set(${out} "${value}" PARENT_SCOPE)
endfunction()

# json_length(<out> <variable holding the JSON text> <member path...>): length of an array
# or object, or a failure.
function(json_length out json_variable)
  string(JSON value ERROR_VARIABLE error LENGTH "${${json_variable}}" ${ARGN})
  if(error)
    message(FATAL_ERROR "summary.json: ${error}")
  endif()
  set(${out} "${value}" PARENT_SCOPE)
endfunction()

# json_type(<expected JSON type> <variable holding the JSON text> <member path...>): the
# member exists with that type (NULL, NUMBER, STRING, BOOLEAN, ARRAY, OBJECT).
function(json_type expected json_variable)
  string(JSON t ERROR_VARIABLE error TYPE "${${json_variable}}" ${ARGN})
  check("\"${t}\" STREQUAL \"${expected}\"" "summary.json ${ARGN}: ${t} ${error} (expected ${expected})")
endfunction()

# expect_usage_error(<text> <program> <args...>): the command exits with code 2 (bad command
# line) and its stderr contains <text> (the argument it names).
function(expect_usage_error pattern)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  check("rc EQUAL 2" "'${ARGN}': exit code ${rc} (expected 2): ${err}")
  string(FIND "${err}" "${pattern}" at)
  check("NOT at EQUAL -1" "'${ARGN}': stderr '${err}' does not name '${pattern}'")
endfunction()
