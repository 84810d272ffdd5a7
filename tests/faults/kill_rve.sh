#!/bin/bash
# Kill at any moment, for the `rve` commands that continue a killed run: `rve reproduce` (a
# stage finished earlier is reused, a killed one is run again) and `rve cyclic` (each finished
# run of a sample is a checkpoint in DIR/checkpoints/, a running one saves its state there). The command is run uninterrupted
# once, then N times killed (SIGKILL) at a seeded random moment (the loop of kill_lib.sh):
# (1) 0-3 ms after the appearance of the temporary file of a checkpoint being written (WATCH,
# with %K replaced by a random K in 1..K_MAX), (2) uniform within the first half of the run's
# duration after the first checkpoint (FIRST) appeared, (3) uniform in [5 %, 95 %] of the
# uninterrupted run's duration. Each killed run is started again with the same arguments and
# the same output directory until it finishes, and its outputs are compared with the
# uninterrupted run's: every number of every output except the timing keys
# (compare_outputs.py). Last line: "killed N, restarted N, identical N"; exits 1 unless every
# trial was killed, restarted and identical.
# Usage: kill_rve.sh OUT N SEED WATCH K_MAX FIRST -- RVE ARGS...   (RVE ARGS get --out DIR;
#        WATCH and FIRST are paths relative to DIR)
set -u
out=$1 n=$2 seed=$3 watch=$4 k_max=$5 first_file=$6
shift 6
[ "$1" = "--" ] && shift
command=("$@")
KILL_NAME=kill_rve
. "$(dirname "$0")/kill_lib.sh"

KILL_COMMAND=("${command[@]}" --out)

resumed=0
kill_continue() {
  local dir=$1 status=0 took took_runs took_states
  if ! "${command[@]}" --out "$dir" > "$dir.restart.log" 2>&1; then
    echo "trial $trial: the restart failed: $(tail -2 "$dir.restart.log")"
    status=1
  fi
  # what the restart took over from the killed run
  took=$(grep -c -e 'finished earlier' "$dir.restart.log")
  took_runs=$(sed -n 's/.*\] \([0-9]*\) of [0-9]* runs read from checkpoints.*/\1/p' \
    "$dir.restart.log" | awk '{s += $1} END {print s + 0}')
  took_states=$(grep -c -e 'continues from its state' "$dir.restart.log")
  [ $((took + took_runs + took_states)) -gt 0 ] && resumed=$((resumed + 1))
  kill_note="reused $took stages, $took_runs checkpointed runs, $took_states mid-run states"
  return $status
}
kill_summary() { echo "; restarts that reused finished work: $resumed of $1"; }

kill_setup "$out"
kill_reference
[ -e "$kill_out/reference/checkpoints" ] && fail "the finished run left its checkpoints"
echo "uninterrupted run: $duration_ms ms: ${command[*]}"

KILL_WATCH=$watch KILL_K_MAX=$k_max KILL_FIRST=$first_file KILL_SPAN_MS=$((duration_ms / 2))
kill_trials "$n" "$seed"
