# Command-line smoke test of `rve critical-state --quick`: exit code 0, the summary keys that
# the reproduce command reads, curves.csv identical for --threads 2 and --threads 1; bad
# command lines exit with code 2 and a message naming the argument.
# Usage: cmake -DRVE=<path of rve> -DOUT=<scratch directory> -P test_critical_state_cli.cmake

if(NOT RVE OR NOT OUT)
  message(FATAL_ERROR "pass -DRVE=<rve binary> -DOUT=<scratch directory>")
endif()
file(REMOVE_RECURSE "${OUT}")

function(check condition message)
  cmake_language(EVAL CODE "if(NOT (${condition}))
  message(FATAL_ERROR \"check failed: \${message}\")
endif()")
endfunction()

# type(<expected JSON type> <path...>): the key exists with that type.
function(type expected)
  string(JSON t ERROR_VARIABLE error TYPE "${json}" ${ARGN})
  check("\"${t}\" STREQUAL \"${expected}\"" "summary.json ${ARGN}: ${t} ${error} (expected ${expected})")
endfunction()

function(bad name)
  execute_process(COMMAND "${RVE}" critical-state ${ARGN} --out "${OUT}/bad"
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  check("rc EQUAL 2" "rve critical-state ${ARGN}: exit code ${rc} (expected 2): ${err}")
  string(FIND "${err}" "${name}" pos)
  check("NOT pos EQUAL -1" "rve critical-state ${ARGN}: message '${err}' does not name ${name}")
endfunction()

bad(strain --strain -1)
bad(rate --rate 0)
bad(--record --record x)
bad(loose-shrink --loose-shrink 1.5)

foreach(threads 2 1)
  execute_process(COMMAND "${RVE}" critical-state --quick --no-plot --threads ${threads}
                          --out "${OUT}/t${threads}"
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  check("rc EQUAL 0" "rve critical-state --threads ${threads}: exit code ${rc}: ${err}")
endforeach()
foreach(f summary.json curves.csv)
  check("EXISTS ${OUT}/t2/${f}" "${f} written")
endforeach()
execute_process(COMMAND ${CMAKE_COMMAND} -E compare_files "${OUT}/t2/curves.csv" "${OUT}/t1/curves.csv"
                RESULT_VARIABLE same)
check("same EQUAL 0" "curves.csv differs between --threads 2 and --threads 1")

file(READ "${OUT}/t2/summary.json" json)
foreach(k p0_Pa cells strain_rate_per_s max_strain quasi_static_change cpu_time_s)
  type(NUMBER ${k})
endforeach()
type(ARRAY residual_window)
type(NUMBER residual_window 1)
type(ARRAY samples)
string(JSON n LENGTH "${json}" samples)
check("n EQUAL 1" "--quick runs one sample, got ${n}")
foreach(k seed void_ratio_difference q_difference)
  type(NUMBER samples 0 ${k})
endforeach()
foreach(kind dense loose)
  foreach(k initial_void_ratio residual_void_ratio residual_q_Pa peak_q_Pa)
    type(NUMBER samples 0 ${kind} ${k})
  endforeach()
  type(BOOLEAN samples 0 ${kind} ok)
  type(STRING samples 0 ${kind} message)
  string(JSON ok GET "${json}" samples 0 ${kind} ok)
  check("ok STREQUAL ON" "the ${kind} run succeeded")
endforeach()
foreach(k void_ratio_difference q_difference)
  foreach(m mean se n)
    string(JSON t TYPE "${json}" ${k} ${m})
    check("t STREQUAL NUMBER OR t STREQUAL NULL" "${k}.${m}: ${t}")
  endforeach()
endforeach()
foreach(k B4_void_ratio B4_residual_q)
  string(JSON v GET "${json}" targets ${k})
  check("v STREQUAL INCONCLUSIVE" "one sample cannot pass or miss ${k}: ${v}")
endforeach()
# Physics: the dense sample starts at e ≈ 0 and dilates; the loose one starts looser.
string(JSON e_dense GET "${json}" samples 0 dense residual_void_ratio)
string(JSON e0_dense GET "${json}" samples 0 dense initial_void_ratio)
string(JSON e0_loose GET "${json}" samples 0 loose initial_void_ratio)
check("e0_dense LESS 0.01 AND e_dense GREATER 0.05" "dense e from ${e0_dense} to ${e_dense}")
check("e0_loose GREATER 0.1" "loose initial e ${e0_loose}")
