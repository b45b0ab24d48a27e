#!/usr/bin/env bash
# Sweeps on Slurm (issue 16), on a single-node cluster started here (tools/slurm/local_cluster):
# a 4-task array and its merge job give the same rows as a local `sweep --jobs 2`; a task cancelled
# mid-run and the same command re-run submit only that shard and end with every run once. Bad input
# (no Slurm on PATH, a controller that fails or does not answer, a shard of another sweep given to
# merge, a work folder of another sweep, bad --tasks/--partition/--time) gives one line and exit 2.
#   slurm_sweep.sh AUTOCAST_BIN SOURCE_DIR
# Without root or Slurm it prints "skipped" and exits 77 (ctest SKIP_RETURN_CODE); with CI=true it fails.
set -euo pipefail
bin=$1
src=$2
sweep="$src/tools/tests/data/slurm_sweep.toml"
runs=16
t0=$SECONDS
work=$(mktemp -d)
cluster="$work/cluster"
trap '"$src/tools/slurm/local_cluster" stop "$cluster" >/dev/null 2>&1 || true; rm -rf "$work"' EXIT
fail() { echo "slurm_sweep: FAIL: $*" >&2; exit 1; }
skip() {
  [[ ${CI:-} == true ]] && fail "cannot start Slurm here, and CI must test it: $*"
  echo "slurm_sweep: skipped: $*"
  exit 77
}

# "what" COMMAND...: must exit 2 with exactly one line on stderr containing $want.
expect_bad() {
  local what=$1 want=$2
  shift 2
  local msg rc
  set +e
  msg=$("$@" 2>&1 >/dev/null)
  rc=$?
  set -e
  [[ $rc == 2 ]] || fail "$what: exit $rc (expected 2): $msg"
  [[ $(printf '%s\n' "$msg" | wc -l) == 1 ]] || fail "$what: not one line: $msg"
  [[ $msg == *"$want"* ]] || fail "$what: '$msg' does not say '$want'"
  echo "slurm_sweep: $what: $msg"
}

# Every run once, each ok run with its outcome, the file intact.
check_db() {
  local db=$1
  [[ $(sqlite3 "$db" "PRAGMA integrity_check") == ok ]] || fail "$db: integrity_check"
  local n dup half
  n=$(sqlite3 "$db" "SELECT COUNT(*) FROM runs WHERE status = 'ok'")
  dup=$(sqlite3 "$db" "SELECT COUNT(*) - COUNT(DISTINCT run_id) FROM runs")
  half=$(sqlite3 "$db" "SELECT COUNT(*) FROM runs r LEFT JOIN outcomes o USING (run_id) WHERE r.status = 'ok' AND o.run_id IS NULL")
  [[ $n == "$runs" ]] || fail "$db: $n of $runs runs ok"
  [[ $dup == 0 ]] || fail "$db: $dup duplicated runs"
  [[ $half == 0 ]] || fail "$db: $half runs without their outcome"
}

# --- bad input that needs no cluster ---
# A PATH without Slurm that still has SUMO's netconvert (scenarios build their network on first use).
mkdir "$work/noslurm" "$work/hang" "$work/down"
ln -s "$(command -v netconvert)" "$work/noslurm/netconvert"
expect_bad "no Slurm installed" "sbatch not found on PATH" env PATH="$work/noslurm" "$bin" sweep "$sweep" --slurm --db "$work/x.sqlite"
for tool in sbatch squeue scancel; do
  printf '#!/bin/sh\necho "%s must not be called" >&2\nexit 1\n' "$tool" >"$work/hang/$tool"
  cp "$work/hang/$tool" "$work/down/$tool"
done
printf '#!/bin/sh\nexec sleep 30\n' >"$work/hang/sinfo"
printf '#!/bin/sh\necho "slurm_load_partitions: Unable to contact slurm controller (connect failure)" >&2\nexit 1\n' >"$work/down/sinfo"
chmod +x "$work"/hang/* "$work"/down/*
start=$SECONDS
expect_bad "controller that does not answer" "sinfo gave no answer within 1 s" \
  env AUTOCAST_SLURM_TIMEOUT_S=1 PATH="$work/hang:$PATH" "$bin" sweep "$sweep" --slurm --db "$work/x.sqlite"
((SECONDS - start < 10)) || fail "a hanging sinfo was not given up after 1 s"
expect_bad "controller that fails" "does not answer: sinfo: slurm_load_partitions: Unable to contact" \
  env PATH="$work/down:$PATH" "$bin" sweep "$sweep" --slurm --db "$work/x.sqlite"
expect_bad "--tasks 0" "--tasks = 0" env PATH="$work/down:$PATH" "$bin" sweep "$sweep" --slurm --tasks 0 --db "$work/x.sqlite"
expect_bad "--tasks above the run count" "--tasks = 17: expected 1..16" \
  env PATH="$work/down:$PATH" "$bin" sweep "$sweep" --slurm --tasks 17 --db "$work/x.sqlite"
expect_bad "bad --partition" "--partition = 'a b'" "$bin" sweep "$sweep" --slurm --partition 'a b' --db "$work/x.sqlite"
expect_bad "bad --time" "--time = '1;reboot'" "$bin" sweep "$sweep" --slurm --time '1;reboot' --db "$work/x.sqlite"
[[ ! -e $work/x.sqlite && ! -e $work/x.slurm ]] || fail "refused --slurm commands left files: $(ls "$work")"

# merge --sweep refuses a database of another sweep file, before writing anything.
"$bin" sweep "$src/tools/tests/data/tiny_sweep.toml" --db "$work/foreign.sqlite" 2>/dev/null
expect_bad "merge of a shard of another sweep" "$work/foreign.sqlite holds 1 of 1 runs that are not in $sweep" \
  "$bin" merge --sweep "$sweep" "$work/m.sqlite" "$work/foreign.sqlite"
[[ ! -e $work/m.sqlite ]] || fail "a refused merge left $work/m.sqlite"

# --dry-run prints the run count and the scripts, and needs no Slurm.
out=$(env PATH="$work/noslurm" "$bin" sweep "$sweep" --slurm --tasks 4 --jobs 1 --db "$work/a.sqlite" --dry-run)
for want in "16 runs in 4 shards, 16 runs missing" "shards to submit: 0 (4 runs), 1 (4 runs), 2 (4 runs), 3 (4 runs)" \
  "'--array=0,1,2,3'" "#SBATCH --cpus-per-task=1" "--shard \"\$SLURM_ARRAY_TASK_ID/4\"" "merge --sweep" \
  "nothing written or submitted"; do
  [[ $out == *"$want"* ]] || fail "--dry-run output lacks '$want': $out"
done
[[ ! -e $work/a.slurm ]] || fail "--dry-run wrote $work/a.slurm"

# --- the cluster ---
[[ $(id -u) == 0 ]] || skip "not root (slurmd must start jobs as their users)"
command -v slurmctld >/dev/null || [[ -x /usr/sbin/slurmctld ]] || skip "slurmctld not installed (tools/setup installs slurm-wlm and munge)"
conf=$("$src/tools/slurm/local_cluster" start "$cluster") || skip "tools/slurm/local_cluster could not start Slurm"
eval "$conf"
echo "slurm_sweep: cluster up after $((SECONDS - t0)) s ($SLURM_CONF)"

# The controller's port closed: the real sinfo's connect failure is one line and exit 2.
down_port=$(python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
sed "s/^SlurmctldPort=.*/SlurmctldPort=$down_port/" "$SLURM_CONF" >"$work/down.conf"
expect_bad "no controller at SlurmctldPort" "the Slurm controller does not answer" \
  env SLURM_CONF="$work/down.conf" "$bin" sweep "$sweep" --slurm --db "$work/x.sqlite"

"$bin" sweep "$sweep" --jobs 2 --db "$work/local.sqlite" 2>/dev/null
check_db "$work/local.sqlite"

# Waits until job $1 has left the queue; fails on a dependency that can never be met.
wait_job() {
  local job=$1 state
  for _ in $(seq 600); do
    state=$(squeue -h -j "$job" -o "%T %r" 2>/dev/null || true)
    [[ -z $state ]] && return 0
    [[ $state == *DependencyNeverSatisfied* ]] && fail "job $job can never run ($state); logs: $(tail -n 3 "$2"/*.log)"
    sleep 0.5
  done
  fail "job $job still queued after 300 s: $state"
}
job_ids() { sed -n 's/^submitted shards \([0-9,]*\) as job array \([0-9]*\) .* and merge job \([0-9]*\) .*/\1 \2 \3/p' <<<"$1"; }

# 1. A 4-task array and its merge: the same rows as the local sweep.
out=$("$bin" sweep "$sweep" --slurm --tasks 4 --db "$work/a.sqlite")
echo "$out"
read -r shards array merge <<<"$(job_ids "$out")"
[[ $shards == 0,1,2,3 && -n $merge ]] || fail "first submission: $out"
wait_job "$merge" "$work/a.slurm"
check_db "$work/a.sqlite"
"$src/tools/compare_rows" "$work/local.sqlite" "$work/a.sqlite" >/dev/null || fail "the Slurm sweep's rows differ from the local sweep's"
status=$("$bin" sweep-status --db "$work/a.sqlite")
[[ $status == *"  all     16      0     16"* && $status == *"holds 16 of 16 runs"* ]] || fail "sweep-status: $status"
out=$("$bin" sweep "$sweep" --slurm --db "$work/a.sqlite")
[[ $out == *"nothing to submit: all 16 runs are in"* ]] || fail "re-run of a finished sweep: $out"
echo "slurm_sweep: array of 4 merged, rows identical, after $((SECONDS - t0)) s"

# 2. Task 1 cancelled after its first run: the re-run submits shard 1 alone, the rest is untouched.
out=$("$bin" sweep "$sweep" --slurm --tasks 4 --db "$work/b.sqlite")
read -r shards array merge <<<"$(job_ids "$out")"
[[ -n $array ]] || fail "second submission: $out"
shard1="$work/b.slurm/shard-1.sqlite"
for _ in $(seq 1200); do
  n=$(sqlite3 "$shard1" "SELECT COUNT(*) FROM runs WHERE status = 'ok'" 2>/dev/null || echo 0)
  ((n >= 1)) && break
  sleep 0.1
done
((n >= 1)) || fail "task 1 stored no run in 120 s"
scancel "${array}_1"
for _ in $(seq 100); do
  [[ -z $(squeue -h -j "${array}_1" 2>/dev/null || true) ]] && break
  sleep 0.2
done
stored=$(sqlite3 "$shard1" "SELECT COUNT(*) FROM runs WHERE status = 'ok'")
((stored < 4)) || fail "task 1 finished its 4 runs before it was cancelled: the test killed nothing"
[[ $(sqlite3 "$shard1" "PRAGMA integrity_check") == ok ]] || fail "$shard1: integrity_check after scancel"
out=$("$bin" sweep "$sweep" --slurm --tasks 4 --db "$work/b.sqlite")
echo "$out"
read -r shards array2 merge2 <<<"$(job_ids "$out")"
[[ $shards == 1 ]] || fail "after cancelling task 1 ($stored of 4 runs stored), the re-run submitted shards '$shards': $out"
[[ -z $(squeue -h -j "$merge" 2>/dev/null || true) ]] || fail "the first merge job $merge was not cancelled"
wait_job "$merge2" "$work/b.slurm"
check_db "$work/b.sqlite"
"$src/tools/compare_rows" "$work/local.sqlite" "$work/b.sqlite" >/dev/null || fail "the resubmitted sweep's rows differ from the local sweep's"
for k in 0 1 2 3; do
  dup=$(sqlite3 "$work/b.slurm/shard-$k.sqlite" "SELECT COUNT(*) - COUNT(DISTINCT run_id) FROM runs")
  [[ $dup == 0 ]] || fail "shard $k: $dup duplicated runs"
done
echo "slurm_sweep: task 1 cancelled after $stored runs, shard 1 resubmitted alone, merged without duplicates, after $((SECONDS - t0)) s"

# 3. A work folder belongs to one sweep: other runs or another shard count are refused.
expect_bad "work folder of another sweep" "b.slurm was made for another sweep" \
  "$bin" sweep "$sweep" --slurm --set timeout_s=2.5 --db "$work/b.sqlite"
expect_bad "another --tasks for a work folder" "--tasks = 2: $work/b.slurm holds a sweep in 4 shards" \
  "$bin" sweep "$sweep" --slurm --tasks 2 --db "$work/b.sqlite"

echo "slurm_sweep: ok in $((SECONDS - t0)) s"
