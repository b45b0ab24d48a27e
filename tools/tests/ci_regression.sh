#!/usr/bin/env bash
# Regression of crash/near-miss outcomes: runs the CI subset of the default sweep and compares it
# with the committed baseline (exit 1 if any configuration got worse).
#   ci_regression.sh AUTOCAST_BIN SOURCE_DIR
set -euo pipefail
bin=$1
src=$2
db=$(mktemp -d)/ci.sqlite
"$bin" sweep "$src/scenarios/sweeps/ci.toml" --jobs 2 --db "$db"
"$bin" regress --baseline "$src/results/baseline/ci.sqlite" --candidate "$db"
