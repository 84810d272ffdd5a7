#!/bin/bash
# Kill and restart: an example run with a checkpoint after every step is killed (SIGKILL)
# at an arbitrary moment after its first checkpoints, restarted from its last checkpoint
# and finished; its summary must equal the uninterrupted run's (reaction history, final
# displacement norm, status, steps, load_displacement.csv). The kill may land during a checkpoint write: the
# atomic rename must leave the previous checkpoint usable.
# Usage: check_kill_restart.sh FEDEM PRM TABLE OUT
set -u
fedem=$1 prm=$2 table=$3 out=$4
fail() { echo "check_kill_restart: $*" >&2; exit 1; }
rm -rf "$out" && mkdir -p "$out" || fail "cannot create $out"
cp "$prm" "$out/run.prm" && cp "$table" "$out/" || fail "cannot copy the example"
"$fedem" run "$out/run.prm" --output-directory "$out/full" > "$out/full.log" 2>&1 ||
  fail "uninterrupted run failed: $(tail -3 "$out/full.log")"

{ cat "$prm"; printf 'subsection Checkpoint and output\n  set Checkpoint interval = 1\nend\n'; } > "$out/checkpointed.prm"
"$fedem" run "$out/checkpointed.prm" --output-directory "$out/killed" > "$out/killed.log" 2>&1 &
pid=$!
for _ in $(seq 1 600); do
  [ -f "$out/killed/checkpoint.h5" ] && break
  sleep 0.1
done
[ -f "$out/killed/checkpoint.h5" ] || { kill -9 $pid; fail "no checkpoint written within 60 s"; }
sleep 1.7
kill -9 $pid 2> /dev/null || fail "the run finished before it could be killed"
wait $pid
last=$(grep -c "accepted" "$out/killed.log")
echo "killed after about $last accepted steps"

{ cat "$prm"; printf 'subsection Checkpoint and output\n  set Restart file = %s\nend\n' "$out/killed/checkpoint.h5"; } > "$out/restart.prm"
"$fedem" run "$out/restart.prm" --output-directory "$out/killed" > "$out/restart.log" 2>&1 ||
  fail "restarted run failed: $(tail -3 "$out/restart.log")"
grep -m1 "restarted from" "$out/restart.log" || fail "the restart did not read the checkpoint"
for key in status n_steps reaction_force_history_N_per_m solution_l2_norm newton_iterations; do
  a=$(grep "\"$key\"" "$out/full/summary.json")
  b=$(grep "\"$key\"" "$out/killed/summary.json")
  [ "$a" = "$b" ] || fail "$key differs: uninterrupted $a, restarted $b"
done
cmp -s "$out/full/load_displacement.csv" "$out/killed/load_displacement.csv" ||
  fail "load_displacement.csv differs (rows written past the checkpoint by the killed run?)"
first=$(grep '"first_step"' "$out/killed/summary.json")
echo "restart identical to the uninterrupted run ($first)"
