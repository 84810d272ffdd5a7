# Command-line test of `rve voronoi`: runs it on a 10×10 tessellation, parses
# summary.json, checks the output files, and checks exit code 2 with a message naming
# the argument for bad command lines.
# Usage: cmake -DRVE=<path of rve> -DOUT=<scratch directory> -P test_rve_cli.cmake

if(NOT RVE OR NOT OUT)
  message(FATAL_ERROR "pass -DRVE=<rve binary> -DOUT=<scratch directory>")
endif()
file(REMOVE_RECURSE "${OUT}")
include(${CMAKE_CURRENT_LIST_DIR}/../../cmake/cli_checks.cmake)

# One tessellation; the output directory is created (nested, missing).
execute_process(COMMAND "${RVE}" voronoi --cells 10 --a 1 --seed 3 --out "${OUT}/one"
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
check("rc EQUAL 0" "rve voronoi exit code ${rc}: ${err}")
foreach(f summary.json cells.csv voronoi.svg)
  check("EXISTS ${OUT}/one/${f}" "${f} written")
endforeach()

file(READ "${OUT}/one/summary.json" json)
json_get(n json n_polygons)
check("n EQUAL 100" "n_polygons = ${n}")
json_get(mean json mean_edges)
check("mean EQUAL 6" "mean_edges = ${mean}")
json_get(sum json sum_edges)
check("sum EQUAL 600" "sum_edges = ${sum}")
json_get(am json area_mean)
check("am GREATER 0.999999999 AND am LESS 1.000000001" "area_mean = ${am} (units of cell_size^2)")
json_get(av json area_variance)
check("av GREATER 0.01 AND av LESS 0.2" "area_variance = ${av} (units of cell_size^4)")
json_get(err_area json sum_areas_relative_error)
check("err_area GREATER -1e-12 AND err_area LESS 1e-12" "sum_areas_relative_error = ${err_area}")
json_get(seed json parameters seed)
check("seed EQUAL 3" "parameters.seed = ${seed}")
json_get(cx json parameters cells_x)
json_get(cy json parameters cells_y)
check("cx EQUAL 10 AND cy EQUAL 10" "cells ${cx} x ${cy}")

string(JSON n_classes LENGTH "${json}" edge_frequency)
set(total 0)
set(total_count 0)
math(EXPR last "${n_classes} - 1")
foreach(i RANGE ${last})
  string(JSON k MEMBER "${json}" edge_frequency ${i})
  check("k MATCHES \"^[0-9]+$\"" "edge_frequency key '${k}' is an edge count")
  json_get(count json edge_count ${k})
  math(EXPR total_count "${total_count} + ${count}")
endforeach()
check("total_count EQUAL 100" "Σ edge_count = ${total_count}")
json_get(f6 json edge_frequency 6)
check("f6 GREATER 0.2 AND f6 LESS 0.6" "edge_frequency.6 = ${f6}")

# cells.csv: a header and one line per polygon vertex (Σ edges).
file(STRINGS "${OUT}/one/cells.csv" lines)
list(LENGTH lines n_lines)
check("n_lines EQUAL 601" "cells.csv has ${n_lines} lines")
list(GET lines 0 header)
check("header STREQUAL \"cell,vertex,x,y\"" "cells.csv header '${header}'")
file(READ "${OUT}/one/voronoi.svg" svg)
string(REGEX MATCHALL "<polygon " polygons "${svg}")
list(LENGTH polygons n_svg)
check("n_svg GREATER_EQUAL 100" "voronoi.svg draws ${n_svg} polygons")

# Several samples: pooled counts, per-class mean and standard error, progress on stderr.
execute_process(COMMAND "${RVE}" voronoi --cells 10 --cells-y 6 --a 1 --seed 7 --samples 3
                        --out "${OUT}/three"
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
check("rc EQUAL 0" "rve voronoi --samples 3 exit code ${rc}: ${err}")
check("err MATCHES \"sample 3/3\"" "progress line on stderr: '${err}'")
file(READ "${OUT}/three/summary.json" json)
json_get(n json n_polygons)
check("n EQUAL 180" "pooled n_polygons = ${n}")
json_get(seeds json seeds)
check("seeds MATCHES \"7.*8.*9\"" "seeds ${seeds}")
json_get(se json per_sample edge_frequency 6 standard_error)
check("se GREATER_EQUAL 0 AND se LESS 0.2" "per-sample standard error of the 6-gon fraction = ${se}")

expect_usage_error("--cells" "${RVE}" voronoi --cells ten --a 1 --seed 1 --out "${OUT}/bad")
expect_usage_error("--bogus" "${RVE}" voronoi --cells 10 --a 1 --seed 1 --out "${OUT}/bad" --bogus 3)
expect_usage_error("--out" "${RVE}" voronoi --cells 10 --a 1 --seed 1)
expect_usage_error("--seed" "${RVE}" voronoi --cells 10 --a 1 --seed -4 --out "${OUT}/bad")
expect_usage_error("--a" "${RVE}" voronoi --cells 10 --a --seed 1 --out "${OUT}/bad")
expect_usage_error("disorder" "${RVE}" voronoi --cells 10 --a -1 --seed 1 --out "${OUT}/bad")
expect_usage_error("cells" "${RVE}" voronoi --cells 0 --a 1 --seed 1 --out "${OUT}/bad")
expect_usage_error("nonsense" "${RVE}" nonsense)
check("NOT EXISTS ${OUT}/bad/summary.json" "no output for a bad command line")

execute_process(COMMAND "${RVE}" voronoi --help RESULT_VARIABLE rc OUTPUT_VARIABLE out)
check("rc EQUAL 0" "rve voronoi --help exit code ${rc}")
check("out MATCHES \"--cells-y\"" "help lists the options")
