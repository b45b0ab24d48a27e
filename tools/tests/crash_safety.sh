#!/usr/bin/env bash
# Crash-safe storage (issue 15): a sweep killed with SIGKILL at seeded random moments and resumed
# loses, duplicates and half-writes no run; two sweeps writing into one database at once store every
# run once; a database on a read-only path or on a full disk gives one clear error and no corruption.
#   crash_safety.sh AUTOCAST_BIN SOURCE_DIR [KILLS]
set -euo pipefail
bin=$1
src=$2
kills=${3:-20}
sweep="$src/tools/tests/data/crash_sweep.toml"
runs=16
work=$(mktemp -d)
trap 'umount "$work/full" 2>/dev/null || true; rm -rf "$work"' EXIT
fail() { echo "crash_safety: FAIL: $*" >&2; exit 1; }

# Every stored run once, complete (an ok run has its outcome), and the file intact.
check_db() {
  local db=$1
  [[ $(sqlite3 "$db" "PRAGMA integrity_check") == ok ]] || fail "$db: integrity_check"
  # Killed before the store's creation committed: a valid database without tables, which the resume
  # creates; nothing was stored, nothing is lost. Tables without `runs` would be a half-made store.
  [[ $(sqlite3 "$db" "SELECT COUNT(*) FROM sqlite_master WHERE type = 'table'") == 0 ]] && return 0
  if [[ -z $(sqlite3 "$db" "SELECT name FROM sqlite_master WHERE name = 'runs'") ]]; then
    fail "$db: tables but no runs table; files: $(ls -l "$db"* | tr '\n' ' ')"
  fi
  local dup half
  dup=$(sqlite3 "$db" "SELECT COUNT(*) - COUNT(DISTINCT run_id) FROM runs")
  half=$(sqlite3 "$db" "SELECT COUNT(*) FROM runs r LEFT JOIN outcomes o USING (run_id) WHERE r.status = 'ok' AND o.run_id IS NULL")
  [[ $dup == 0 ]] || fail "$db: $dup duplicated runs"
  [[ $half == 0 ]] || fail "$db: $half runs without their outcome"
}

# The reference: the same sweep, never interrupted.
"$bin" sweep "$sweep" --jobs 2 --db "$work/ref.sqlite"
check_db "$work/ref.sqlite"
[[ ! -s $work/ref.sqlite-wal ]] || fail "a finished sweep left its runs in the write-ahead log, not the file"
[[ $(sqlite3 "$work/ref.sqlite" "SELECT COUNT(*) FROM runs WHERE status = 'ok'") == "$runs" ]] || fail "reference sweep incomplete"

# Killed and resumed: SIGKILL to the sweep and its workers (its own process group) after a seeded
# random 0.2-2.0 s, $kills times, each followed by the integrity checks.
RANDOM=15
db="$work/killed.sqlite"
for ((k = 1; k <= kills; ++k)); do
  setsid "$bin" sweep "$sweep" --jobs 2 --db "$db" &
  pid=$!
  sleep "$(printf '0.%d' $((2 + RANDOM % 18)))"
  kill -KILL -- "-$pid" 2>/dev/null || true
  wait "$pid" 2>/dev/null || true
  # Orphaned workers die with their pipe; wait for them before looking at the file.
  while pgrep -g "$pid" >/dev/null 2>&1; do sleep 0.05; done
  [[ -f $db ]] && check_db "$db"
done
stored=$(sqlite3 "$db" "SELECT COUNT(*) FROM runs" 2>/dev/null || echo 0)
echo "crash_safety: $kills kills, $stored of $runs runs stored before the final resume"
"$bin" sweep "$sweep" --jobs 2 --db "$db"
check_db "$db"
"$src/tools/compare_rows" "$work/ref.sqlite" "$db" >/dev/null || fail "killed-and-resumed rows differ from the reference"

# Two sweeps into one database at once: both finish, every run stored once, same rows.
"$bin" sweep "$sweep" --jobs 1 --db "$work/two.sqlite" &
a=$!
"$bin" sweep "$sweep" --jobs 1 --db "$work/two.sqlite" &
b=$!
wait "$a" || fail "first of two concurrent sweeps failed"
wait "$b" || fail "second of two concurrent sweeps failed"
check_db "$work/two.sqlite"
[[ $(sqlite3 "$work/two.sqlite" "SELECT COUNT(*) FROM runs") == "$runs" ]] || fail "two writers: not $runs runs"
"$src/tools/compare_rows" "$work/ref.sqlite" "$work/two.sqlite" >/dev/null || fail "two writers: rows differ"

# A read-only path: one line, exit 2, nothing written.
mkdir "$work/ro"
cp "$work/ref.sqlite" "$work/ro/ref.sqlite"
chown -R 65534:65534 "$work/ro" 2>/dev/null || true
chmod 0555 "$work/ro"
chmod 0444 "$work/ro/ref.sqlite"
before=$(md5sum "$work/ro/ref.sqlite")
set +e
msg=$(setpriv --reuid=65534 --regid=65534 --clear-groups "$bin" run --scenario red_light --set timeout_s=1 --db "$work/ro/new.sqlite" 2>&1 >/dev/null)
rc=$?
set -e
[[ $rc == 2 ]] || fail "read-only directory: exit $rc (expected 2): $msg"
[[ $(printf '%s\n' "$msg" | wc -l) == 1 ]] || fail "read-only directory: not one line: $msg"
[[ ! -e $work/ro/new.sqlite ]] || fail "read-only directory: a file was left"
[[ $(md5sum "$work/ro/ref.sqlite") == "$before" ]] || fail "read-only: the existing database changed"

# A full disk: a 160 KiB file system; the sweep fails with one clear error and the database stays intact.
mkdir "$work/full"
if mount -t tmpfs -o size=160k tmpfs "$work/full" 2>/dev/null; then
  set +e
  "$bin" sweep "$sweep" --jobs 1 --db "$work/full/full.sqlite" >"$work/full.log" 2>&1
  rc=$?
  set -e
  [[ $rc != 0 ]] || fail "full disk: the sweep claimed success"
  grep -qi "full\|space" "$work/full.log" || fail "full disk: no clear error: $(tail -3 "$work/full.log")"
  check_db "$work/full/full.sqlite"
  echo "crash_safety: full disk: exit $rc, $(sqlite3 "$work/full/full.sqlite" "SELECT COUNT(*) FROM runs") runs kept, integrity ok"
else
  echo "crash_safety: full disk: skipped (cannot mount a tmpfs here)"
fi
echo "crash_safety: ok"
