#!/bin/bash
# Kill at any moment: a coupled `fedem run` with a checkpoint after every step is killed
# (SIGKILL) at N seeded random moments, one fresh run per trial, the trials cycling through
# three kinds of moment: (1) during a checkpoint write (0-3 ms after the K-th appearance of
# checkpoint.h5.tmp, K random), (2) uniform within the load steps (after the first
# checkpoint, before the last step's end), (3) uniform in [5 %, 95 %] of the uninterrupted
# run's duration (the RVE preparation included). Each killed run is restarted from its last
# checkpoint (from scratch when it had none) in the same output directory until it
# finishes, and compared with the uninterrupted run: every number of every output except
# timing keys (compare_outputs.py). Last line: "killed N, restarted N, identical N"; exits 1
# unless every trial was killed, restarted and identical.
# Usage: kill_restart.sh FEDEM PRM OUT N SEED
set -u
fedem=$1 prm=$2 out=$3 n=$4 seed=$5
here=$(cd "$(dirname "$0")" && pwd)
py=/usr/bin/python3
[ -x "$py" ] || py=python3
fail() { echo "kill_restart: $*" >&2; echo "killed 0, restarted 0, identical 0"; exit 1; }
rm -rf "$out" && mkdir -p "$out" || fail "cannot create $out"
out=$(cd "$out" && pwd)

t0=$(date +%s%N)
"$fedem" run "$prm" --output-directory "$out/reference" > "$out/reference.log" 2>&1 ||
  fail "uninterrupted run failed: $(tail -3 "$out/reference.log")"
duration_ms=$((($(date +%s%N) - t0) / 1000000))
steps=$(grep -o '"n_steps": *[0-9]*' "$out/reference/summary.json" | grep -o '[0-9]*$')
[ -n "$steps" ] && [ "$steps" -gt 0 ] || fail "no n_steps in the reference summary"
step_ms=$(sed -n 's/^fedem: ok; [0-9]* steps, \([0-9.]*\) s;.*/\1/p' "$out/reference.log" |
  awk '{printf "%d", $1 * 1000}')
[ -n "$step_ms" ] || fail "no 'fedem: ok' line in the reference log"
echo "uninterrupted run: $duration_ms ms, $steps steps in $step_ms ms"
seconds() { printf '%d.%03d' $(($1 / 1000)) $(($1 % 1000)); }

RANDOM=$seed
killed=0 restarted=0 identical=0 during_write=0
for trial in $(seq 1 "$n"); do
  dir=$out/trial_$trial
  how=
  for attempt in 1 2 3 4; do
    rm -rf "$dir"
    "$fedem" run "$prm" --output-directory "$dir" > "$dir.log" 2>&1 &
    pid=$!
    case $((trial % 3)) in
      1)
        k=$((1 + RANDOM % steps))
        us=$((100 * (RANDOM % 31)))
        how="$us us into checkpoint write $k"
        result=$("$py" "$here/kill_at.py" $pid write "$dir/checkpoint.h5.tmp" $k "0.$(printf '%06d' $us)")
        ;;
      2)
        ms=$(((step_ms * (RANDOM % 91) / 100) >> (attempt - 1)))
        how="$ms ms after the first checkpoint"
        result=$("$py" "$here/kill_at.py" $pid write "$dir/checkpoint.h5" 1 "$(seconds $ms)")
        ;;
      0)
        ms=$(((duration_ms * (5 + RANDOM % 91) / 100) >> (attempt - 1)))
        how="at $ms ms"
        result=$("$py" "$here/kill_at.py" $pid after "$(seconds $ms)")
        ;;
    esac
    wait $pid 2> /dev/null
    [ "$result" = killed ] && break
    echo "trial $trial: the run finished before the kill ($how), again"
  done
  [ "$result" = killed ] || fail "trial $trial: could not kill the run before it finished"
  killed=$((killed + 1))
  left=$(cd "$dir" 2> /dev/null && ls -- *.tmp 2> /dev/null | tr '\n' ' ')
  [ -n "$left" ] && during_write=$((during_write + 1))
  if [ -f "$dir/checkpoint.h5" ]; then
    { cat "$prm"; printf 'subsection Checkpoint and output\n  set Restart file = %s\nend\n' \
      "$dir/checkpoint.h5"; } > "$dir.restart.prm"
    from="checkpoint"
  else
    cp "$prm" "$dir.restart.prm"
    from="scratch"
  fi
  ok=0
  if "$fedem" run "$dir.restart.prm" --output-directory "$dir" > "$dir.restart.log" 2>&1; then
    ok=1
    first=$(grep -o '"first_step": *[0-9]*' "$dir/summary.json" | grep -o '[0-9]*$')
    if [ $from = checkpoint ] && ! [ "${first:-0}" -gt 0 ]; then
      echo "trial $trial: the restart did not read the checkpoint"
      ok=0
    fi
  else
    echo "trial $trial: the restart from $from failed: $(tail -2 "$dir.restart.log")"
  fi
  [ $ok -eq 1 ] && restarted=$((restarted + 1))
  if [ $ok -eq 1 ] && "$py" "$here/compare_outputs.py" "$out/reference" "$dir" > "$dir.diff"; then
    identical=$((identical + 1))
    verdict=identical
  else
    verdict="DIFFERENT"
    cat "$dir.diff" 2> /dev/null
  fi
  echo "trial $trial: killed $how${left:+ (left: $left)}, restarted from $from (first step ${first:-?}): $verdict"
done
echo "kills during a write (a *.tmp left behind): $during_write of $killed"
echo "killed $killed, restarted $restarted, identical $identical"
[ "$killed" -eq "$n" ] && [ "$identical" -eq "$killed" ]
