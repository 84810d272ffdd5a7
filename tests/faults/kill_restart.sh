#!/bin/bash
# Kill at any moment: a coupled `fedem run` with a checkpoint after every step is killed
# (SIGKILL) at N seeded random moments (the loop of kill_lib.sh): (1) during a checkpoint
# write (0-3 ms after the K-th appearance of checkpoint.h5.tmp, K random), (2) uniform within
# the load steps (after the first checkpoint, before the last step's end), (3) uniform in
# [5 %, 95 %] of the uninterrupted run's duration (the RVE preparation included). Each killed
# run is restarted from its last checkpoint (from scratch when it had none) in the same output
# directory and compared with the uninterrupted run: every number of every output except
# timing keys (compare_outputs.py). Last line: "killed N, restarted N, identical N"; exits 1
# unless every trial was killed, restarted and identical.
# Usage: kill_restart.sh FEDEM PRM OUT N SEED
set -u
fedem=$1 prm=$2 out=$3 n=$4 seed=$5
KILL_NAME=kill_restart
. "$(dirname "$0")/kill_lib.sh"

KILL_COMMAND=("$fedem" run "$prm" --output-directory)

kill_continue() {
  local dir=$1 from first
  if [ -f "$dir/checkpoint.h5" ]; then
    { cat "$prm"; printf 'subsection Checkpoint and output\n  set Restart file = %s\nend\n' \
      "$dir/checkpoint.h5"; } > "$dir.restart.prm"
    from=checkpoint
  else
    cp "$prm" "$dir.restart.prm"
    from=scratch
  fi
  if ! "$fedem" run "$dir.restart.prm" --output-directory "$dir" > "$dir.restart.log" 2>&1; then
    echo "trial $trial: the restart from $from failed: $(tail -2 "$dir.restart.log")"
    kill_note="from $from"
    return 1
  fi
  first=$(grep -o '"first_step": *[0-9]*' "$dir/summary.json" | grep -o '[0-9]*$')
  kill_note="from $from, first step ${first:-?}"
  if [ $from = checkpoint ] && ! [ "${first:-0}" -gt 0 ]; then
    echo "trial $trial: the restart did not read the checkpoint"
    return 1
  fi
}

kill_setup "$out"
kill_reference
steps=$(grep -o '"n_steps": *[0-9]*' "$kill_out/reference/summary.json" | grep -o '[0-9]*$')
[ -n "$steps" ] && [ "$steps" -gt 0 ] || fail "no n_steps in the reference summary"
step_ms=$(sed -n 's/^fedem: ok; [0-9]* steps, \([0-9.]*\) s;.*/\1/p' "$kill_out/reference.log" |
  awk '{printf "%d", $1 * 1000}')
[ -n "$step_ms" ] || fail "no 'fedem: ok' line in the reference log"
echo "uninterrupted run: $duration_ms ms, $steps steps in $step_ms ms"

KILL_WATCH=checkpoint.h5.tmp KILL_K_MAX=$steps KILL_FIRST=checkpoint.h5 KILL_SPAN_MS=$step_ms
kill_trials "$n" "$seed"
