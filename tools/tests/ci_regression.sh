#!/usr/bin/env bash
# Regression of crash/near-miss outcomes: runs the CI subset of the default sweep with 5 repetitions
# (seeds 1-5, the baseline's) and compares it with the committed baseline by exact tests over the
# repetitions (autocast regress): a change of draws passes, a significant rise in the crash or
# crash-or-near-miss rate of a configuration or a scenario x mode fails (exit 1), and so does a
# configuration missing in the candidate.
#   ci_regression.sh AUTOCAST_BIN SOURCE_DIR
set -euo pipefail
bin=$1
src=$2
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
db=$dir/ci.sqlite
"$bin" sweep "$src/scenarios/sweeps/ci.toml" --repeat 5 --jobs 2 --db "$db"
"$bin" regress --baseline "$src/results/baseline/ci.sqlite" --candidate "$db"
