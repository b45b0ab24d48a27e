#!/usr/bin/env bash
# The channel-knee study in CI size (issue 34): scenarios/sweeps/channel_knee_quick.toml runs, and
# `autocast report --json` has one channel_need row per MAC with min_rate_mbps, the intervals it rests
# on and the reason at the reference rate; `report --out` writes channel_need.csv (and the figure when
# matplotlib is there); a bad --alpha is bad input (exit 2).
#   channel_knee_quick.sh AUTOCAST_BIN SOURCE_DIR
set -euo pipefail
bin=$1
src=$2
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
db=$dir/knee.sqlite
"$bin" sweep "$src/scenarios/sweeps/channel_knee_quick.toml" --jobs 2 --db "$db"
"$bin" report --db "$db" --json > "$dir/report.json"
python3 - "$dir/report.json" <<'PY'
import json, sys
rows = json.load(open(sys.argv[1]))["channel_need"]
keys = sorted((r["scenario"], r["mac"], r["load_veh_per_h"]) for r in rows)
assert keys == [("red_light", "sps", 0), ("red_light", "tdma", 0)], keys
for r in rows:
    rates = [p["rate_mbps"] for p in r["rates"]]
    assert rates == [0.02, 0.2, 20], rates
    assert r["reference_rate_mbps"] == 20 and r["min_rate_mbps"] in rates, r["min_rate_mbps"]
    assert all(p["runs"] == 2 for p in r["rates"])
    for cls in ("crash", "safe"):
        ci = r["at_min_rate"][cls]
        assert 0 <= ci["ci95_low"] <= ci["share"] <= ci["ci95_high"] <= 1, ci
    assert r["alpha"] == 0.05
    assert r["reason"]["runs_total"] == 2, r["reason"]
print("channel_need rows:", [(r["mac"], r["min_rate_mbps"]) for r in rows])
PY
"$bin" report --db "$db" --out "$dir/out" > "$dir/report.txt"
grep -q "^Channel need per scenario x MAC x load" "$dir/report.txt"
test "$(wc -l < "$dir/out/channel_need.csv")" -eq 7  # header + 2 MACs x 3 rates
if /usr/bin/python3 -c "import matplotlib" 2>/dev/null; then test -s "$dir/out/channel_need_red_light.png"; fi
set +e
"$bin" report --db "$db" --alpha 1.5 > /dev/null 2> "$dir/err"
rc=$?
set -e
test "$rc" -eq 2
grep -q -- "--alpha" "$dir/err"
echo "channel_knee_quick: ok"
