# Kill at any moment: the loop shared by kill_restart.sh and kill_rve.sh (sourced, not run).
# The command is run uninterrupted once (kill_reference), then N times killed (SIGKILL) at a
# seeded random moment, one fresh run per trial, the trials cycling through three kinds of
# moment: (1) 0-3 ms after the K-th checkpoint write began (K uniform in 1..KILL_K_MAX; after
# two misses, a write too short to be seen, a uniform moment instead), (2) uniform in
# [0, KILL_SPAN_MS) after the first appearance of KILL_FIRST, (3) uniform in [5 %, 95 %] of
# the uninterrupted run's duration. Each killed run is continued once (kill_continue) and its
# outputs compared with the uninterrupted run's: every number of every output except the
# timing keys (compare_outputs.py). After a kill no process may still run on the trial's
# directory and no summary.json (written last by every program here) may be left: either
# means the kill missed the program. Last line: "killed N,
# restarted N, identical N"; the
# status of kill_trials is 1 unless every trial was killed, restarted and identical.
#
# The caller sets KILL_NAME (the prefix of its messages) and KILL_COMMAND (an array: the
# command, to which the output directory is appended; run directly, not through a function,
# so that the process killed is the program itself, not a subshell around it), defines
#   kill_continue DIR  runs it again after the kill, in the same DIR, with its output in
#                      DIR.restart.log; sets kill_note (what the restart took over, for the
#                      trial's line); non-zero status when it failed or took over nothing it
#                      should have (printing why)
#   kill_summary       optional: text appended to the line of the kills during a write
# then calls kill_setup OUT and kill_reference, sets
#   KILL_WATCH    the temporary file of a checkpoint write, relative to DIR: with %K in it,
#                 K is put in its name and its first appearance is watched; without, its
#                 K-th appearance
#   KILL_K_MAX    the largest K
#   KILL_FIRST    the file (relative to DIR) whose first appearance starts the window of (2)
#   KILL_SPAN_MS  the length of that window
# and ends with kill_trials N SEED.

kill_here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
kill_py=/usr/bin/python3
[ -x "$kill_py" ] || kill_py=python3

fail() {
  echo "$KILL_NAME: $*" >&2
  echo "killed 0, restarted 0, identical 0"
  exit 1
}

# kill_setup OUT: an empty OUT; sets kill_out to its absolute path
kill_setup() {
  rm -rf "$1" && mkdir -p "$1" || fail "cannot create $1"
  kill_out=$(cd "$1" && pwd)
}

# the uninterrupted run in OUT/reference; sets duration_ms
kill_reference() {
  local t0
  t0=$(date +%s%N)
  "${KILL_COMMAND[@]}" "$kill_out/reference" > "$kill_out/reference.log" 2>&1 ||
    fail "uninterrupted run failed: $(tail -3 "$kill_out/reference.log")"
  duration_ms=$((($(date +%s%N) - t0) / 1000000))
}

kill_seconds() { printf '%d.%03d' $(($1 / 1000)) $(($1 % 1000)); }

# kill_trials N SEED
kill_trials() {
  local n=$1 trial dir how attempt pid kind k us ms file nth result left verdict ok status
  local killed=0 restarted=0 identical=0 during_write=0
  RANDOM=$2
  for trial in $(seq 1 "$n"); do
    dir=$kill_out/trial_$trial
    how=
    for attempt in 1 2 3 4; do
      rm -rf "$dir"
      "${KILL_COMMAND[@]}" "$dir" > "$dir.log" 2>&1 &
      pid=$!
      kind=$((trial % 3))
      [ $kind -eq 1 ] && [ $attempt -ge 3 ] && kind=0
      case $kind in
        1)
          k=$((1 + RANDOM % KILL_K_MAX))
          us=$((100 * (RANDOM % 31)))
          if [[ $KILL_WATCH == *%K* ]]; then
            file=${KILL_WATCH//%K/$k} nth=1
          else
            file=$KILL_WATCH nth=$k
          fi
          how="$us us into write $nth of $file"
          result=$("$kill_py" "$kill_here/kill_at.py" $pid write "$dir/$file" $nth \
            "0.$(printf '%06d' $us)")
          ;;
        2)
          ms=$(((KILL_SPAN_MS * (RANDOM % 91) / 100) >> (attempt - 1)))
          how="$ms ms after $KILL_FIRST"
          result=$("$kill_py" "$kill_here/kill_at.py" $pid write "$dir/$KILL_FIRST" 1 \
            "$(kill_seconds $ms)")
          ;;
        0)
          ms=$(((duration_ms * (5 + RANDOM % 91) / 100) >> (attempt - 1)))
          how="at $ms ms"
          result=$("$kill_py" "$kill_here/kill_at.py" $pid after "$(kill_seconds $ms)")
          ;;
      esac
      wait $pid 2> /dev/null
      status=$?
      # SIGKILL gives 128 + 9: a signal sent to a program that had already ended on its own
      # (a zombie not yet reaped by this wait) "succeeds" but killed nothing
      [ "$result" = killed ] && [ $status -eq 137 ] && break
      [ "$result" = killed ] && result="ended on its own (exit status $status) before the signal"
      echo "trial $trial: the run finished before the kill ($how), again"
    done
    [ "$result" = killed ] || fail "trial $trial: could not kill the run before it finished"
    # the kill must stop the program itself (not a shell around it), or the trial tests
    # nothing: no process may still run on the trial's directory, and no summary.json (every
    # program here writes it last) may be left
    sleep 0.2
    pgrep -f -- "$dir\$" > /dev/null &&
      fail "trial $trial: a process still runs on $dir after the kill ($how): the kill missed the program"
    [ -e "$dir/summary.json" ] &&
      fail "trial $trial: the killed run left a summary.json ($how): the kill did not stop it"
    killed=$((killed + 1))
    left=$(cd "$dir" 2> /dev/null && find . -name '*.tmp' | sed 's|^\./||' | paste -sd ' ' -)
    [ -n "$left" ] && during_write=$((during_write + 1))
    kill_note=
    ok=0
    kill_continue "$dir" && ok=1
    [ $ok -eq 1 ] && restarted=$((restarted + 1))
    if [ $ok -eq 1 ] &&
      "$kill_py" "$kill_here/compare_outputs.py" "$kill_out/reference" "$dir" > "$dir.diff"; then
      identical=$((identical + 1))
      verdict=identical
    else
      verdict=DIFFERENT
      cat "$dir.diff" 2> /dev/null
    fi
    echo "trial $trial: killed $how${left:+ (left: $left)}, restarted${kill_note:+ ($kill_note)}: $verdict"
  done
  echo "kills during a write (a *.tmp left behind): $during_write of $killed$(
    declare -F kill_summary > /dev/null && kill_summary "$killed")"
  echo "killed $killed, restarted $restarted, identical $identical"
  [ "$killed" -eq "$n" ] && [ "$identical" -eq "$killed" ]
}
