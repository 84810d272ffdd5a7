#!/bin/bash
# Kill at any moment, for the `rve` commands that continue a killed run: `rve reproduce` (a
# stage finished earlier is reused, a killed one is run again) and `rve cyclic` (each finished
# run of a sample is a checkpoint in DIR/checkpoints/). The command is run uninterrupted
# once, then N times killed (SIGKILL) at a seeded random moment, the trials cycling through
# three kinds of moment: (1) 0-3 ms after the K-th appearance of the temporary file of a
# checkpoint being written (WATCH, with %K replaced by K), (2) uniform within the rest of the
# run after the first checkpoint (FIRST) appeared, (3) uniform in [5 %, 95 %] of the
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
here=$(cd "$(dirname "$0")" && pwd)
py=/usr/bin/python3
[ -x "$py" ] || py=python3
fail() { echo "kill_rve: $*" >&2; echo "killed 0, restarted 0, identical 0"; exit 1; }
rm -rf "$out" && mkdir -p "$out" || fail "cannot create $out"
out=$(cd "$out" && pwd)

t0=$(date +%s%N)
"${command[@]}" --out "$out/reference" > "$out/reference.log" 2>&1 ||
  fail "uninterrupted run failed: $(tail -3 "$out/reference.log")"
duration_ms=$((($(date +%s%N) - t0) / 1000000))
[ -e "$out/reference/checkpoints" ] && fail "the finished run left its checkpoints"
echo "uninterrupted run: $duration_ms ms: ${command[*]}"
seconds() { printf '%d.%03d' $(($1 / 1000)) $(($1 % 1000)); }

RANDOM=$seed
killed=0 restarted=0 identical=0 during_write=0 resumed=0
for trial in $(seq 1 "$n"); do
  dir=$out/trial_$trial
  how=
  for attempt in 1 2 3 4; do
    rm -rf "$dir"
    "${command[@]}" --out "$dir" > "$dir.log" 2>&1 &
    pid=$!
    kind=$((trial % 3))
    # a checkpoint write can be too short to be seen: after two misses, a uniform moment
    [ $kind -eq 1 ] && [ $attempt -ge 3 ] && kind=0
    case $kind in
      1)
        k=$((1 + RANDOM % k_max))
        us=$((100 * (RANDOM % 31)))
        file=${watch//%K/$k}
        how="$us us into the write of $file"
        result=$("$py" "$here/kill_at.py" $pid write "$dir/$file" 1 "0.$(printf '%06d' $us)")
        ;;
      2)
        ms=$(((duration_ms * (RANDOM % 91) / 200) >> (attempt - 1)))
        how="$ms ms after $first_file"
        result=$("$py" "$here/kill_at.py" $pid write "$dir/$first_file" 1 "$(seconds $ms)")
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
  left=$(cd "$dir" 2> /dev/null && find . -name '*.tmp' | tr '\n' ' ')
  [ -n "$left" ] && during_write=$((during_write + 1))
  ok=0
  if "${command[@]}" --out "$dir" > "$dir.restart.log" 2>&1; then
    ok=1
    restarted=$((restarted + 1))
  else
    echo "trial $trial: the restart failed: $(tail -2 "$dir.restart.log")"
  fi
  # what the restart took over from the killed run
  took=$(grep -c -e 'finished earlier' "$dir.restart.log")
  took_runs=$(sed -n 's/.*\] \([0-9]*\) of [0-9]* runs read from checkpoints.*/\1/p' "$dir.restart.log" |
    awk '{s += $1} END {print s + 0}')
  [ $((took + took_runs)) -gt 0 ] && resumed=$((resumed + 1))
  if [ $ok -eq 1 ] && "$py" "$here/compare_outputs.py" "$out/reference" "$dir" > "$dir.diff"; then
    identical=$((identical + 1))
    verdict=identical
  else
    verdict="DIFFERENT"
    cat "$dir.diff" 2> /dev/null
  fi
  echo "trial $trial: killed $how${left:+ (left: $left)}, restarted (reused $took stages, $took_runs checkpointed runs): $verdict"
done
echo "kills during a write (a *.tmp left behind): $during_write of $killed; restarts that reused finished work: $resumed of $killed"
echo "killed $killed, restarted $restarted, identical $identical"
[ "$killed" -eq "$n" ] && [ "$identical" -eq "$killed" ]
