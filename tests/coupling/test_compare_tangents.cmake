# Command-line test of `fedem compare-tangents`: a 4×4 RVE with a synthetic fits.csv of
# `rve envelope`; summary.json holds the three DEM tangents (3×3, finite), the Frobenius
# and per-direction differences, the direction responses of all operators, and the Newton
# iterations of each tangent and of both fitted laws in the FE problem; the condensed tangent
# with μ = ∞ is within 2 % of the elastic probe tangent (0.5 % measured on this sample). Bad
# command lines exit with 2 and a message naming the argument.
# Usage: cmake -DFEDEM=<fedem binary> -DOUT=<scratch directory> -P test_compare_tangents.cmake

if(NOT FEDEM OR NOT OUT)
  message(FATAL_ERROR "pass -DFEDEM=<fedem binary> -DOUT=<scratch directory>")
endif()
file(REMOVE_RECURSE "${OUT}")
include(${CMAKE_CURRENT_LIST_DIR}/../../cmake/cli_checks.cmake)
file(MAKE_DIRECTORY "${OUT}/envelope")

file(WRITE "${OUT}/envelope/fits.csv"
"# synthetic fits of the test (MODEL.md §7 laws, compression positive, 1 = y)
law,E_Pa,nu,alpha,phi_deg,psi_deg,h_Pa,M11,M12,M21,M22,m1,m2,residual
elastoplastic,40e6,0.1,0.05,30,60,20e6,,,,,,,0.05
hypoplastic,,,,,,,5e-8,-1e-8,-1e-8,6e-8,1e-8,2e-8,0.08
")

execute_process(COMMAND "${FEDEM}" compare-tangents --cells 4 --seed 1 --directions 12
                        --envelope "${OUT}/envelope" --out "${OUT}/run"
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
check("rc EQUAL 0" "fedem compare-tangents exit code ${rc}: ${err}")
foreach(f summary.json direction_response.csv)
  check("EXISTS ${OUT}/run/${f}" "${f} written")
endforeach()
if(EXISTS /usr/bin/python3)
  execute_process(COMMAND /usr/bin/python3 -c "import matplotlib" RESULT_VARIABLE have_mpl
                  OUTPUT_QUIET ERROR_QUIET)
  if(have_mpl EQUAL 0)
    check("EXISTS ${OUT}/run/tangents.png" "tangents.png written")
  endif()
endif()

file(READ "${OUT}/run/summary.json" json)
foreach(method probe condensed elastic)
  foreach(r 0 1 2)
    foreach(c 0 1 2)
      json_get(v json tangents ${method} ${r} ${c})
      check("NOT v STREQUAL \"null\" AND NOT v STREQUAL \"\"" "tangents.${method}[${r}][${c}] = ${v}")
    endforeach()
  endforeach()
  json_get(n json newton_iterations ${method})
  check("n GREATER 0" "newton_iterations.${method} = ${n}")
endforeach()
foreach(law elastoplastic hypoplastic)
  json_get(n json newton_iterations ${law})
  check("n GREATER 0" "newton_iterations.${law} = ${n}")
endforeach()
json_get(d json frobenius_differences condensed_elastic_vs_elastic)
check("d LESS 0.02" "condensed (mu = inf) vs elastic probe tangent: ${d}")
json_get(d json frobenius_differences condensed_vs_probe)
check("d GREATER 0" "condensed vs probe: ${d}")
json_get(d json direction_differences probe_vs_elastoplastic)
check("d GREATER 0" "direction difference probe vs elasto-plastic: ${d}")
string(JSON n LENGTH "${json}" direction_response)
check("n EQUAL 12" "12 directions, got ${n}")
foreach(key probe condensed elastic elastoplastic hypoplastic)
  json_get(v json direction_response 3 ${key} 1)
  check("NOT v STREQUAL \"null\"" "direction_response[3].${key}")
endforeach()

# Bad command lines: exit 2, the message names the argument.
foreach(bad "--cells;x" "--strain;1e-3,2e-3" "--envelope;${OUT}/missing" "--directions;2"
            "--probe-size;0.5" "--bogus;1")
  list(GET bad 0 name)
  execute_process(COMMAND "${FEDEM}" compare-tangents ${bad} --no-fe --no-plot --out "${OUT}/bad"
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  check("rc EQUAL 2" "${bad}: exit code ${rc} (expected 2): ${err}")
  string(REGEX REPLACE "^--" "" plain "${name}")
  string(FIND "${err}" "${plain}" at)
  check("at GREATER -1" "${bad}: message names ${name}: ${err}")
endforeach()
