# Runs an example .prm with its output redirected to OUT and compares its
# summary.json with a committed reference: status, n_dofs and n_steps exactly,
# the final reaction force within RTOL relative.
# Usage: cmake -DFEDEM=... -DPRM=... -DOUT=dir -DREFERENCE=file.json -DRTOL=1e-6 -P check_example.cmake
file(REMOVE_RECURSE ${OUT})
execute_process(COMMAND ${FEDEM} run ${PRM} --output-directory ${OUT}
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "fedem run ${PRM} failed (${rc}):\n${out}\n${err}")
endif()
file(READ ${OUT}/summary.json got)
file(READ ${REFERENCE} want)
foreach(key status n_dofs n_steps)
  string(JSON g GET "${got}" ${key})
  string(JSON w GET "${want}" ${key})
  if(NOT g STREQUAL w)
    message(FATAL_ERROR "${key}: got ${g}, reference ${w}")
  endif()
endforeach()
string(JSON g GET "${got}" reaction_force_N_per_m)
string(JSON w GET "${want}" reaction_force_N_per_m)
# CMake has no floating-point arithmetic: compare with awk.
execute_process(COMMAND awk "BEGIN { d = (${g}) - (${w}); if (d < 0) d = -d; a = (${w}); if (a < 0) a = -a; exit (d <= ${RTOL} * a) ? 0 : 1 }"
                RESULT_VARIABLE close)
if(NOT close EQUAL 0)
  message(FATAL_ERROR "reaction_force_N_per_m: got ${g}, reference ${w} (rtol ${RTOL})")
endif()
message(STATUS "${PRM}: reaction ${g} N/m (reference ${w})")
