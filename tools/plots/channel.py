#!/usr/bin/env python3
"""Plot PRR vs distance of `autocast channel-study` results (matplotlib, Agg backend).

Input: the study JSON (`--json FILE`, `-` for stdin, as `autocast channel-study --png` pipes it) or
an SQLite file written by `--db` (`--db FILE [--study ID ...]`, default: every study in the file).
`--umh-bound PT_DBM` overlays a no-collision reference computed from the equations of the UMH C-V2X
mode 4 analytical model (Gonzalez-Martin et al., IEEE TVT 68(2) 2019, eqs. 6-13: half-duplex
lambda/1000, sensing threshold -90.5 dBm, WINNER+ B1 with h' = 1.5 m and free-space floor, 3 dB
shadowing, the QPSK r~0.7 BLER table of channel.md 2c, noise -102 dBm over 10 RBs, no antenna gain).
It omits collisions, so a full mode 4 curve must lie at or below it.
"""
import argparse
import json
import math
import sqlite3
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def load_json(path):
    text = sys.stdin.read() if path == "-" else open(path, encoding="utf-8").read()
    s = json.loads(text)
    return [(s["study_id"], s["parameters"], s["prr"])]


def load_db(path, ids):
    con = sqlite3.connect(path)
    if not ids:
        ids = [r[0] for r in con.execute("SELECT study_id FROM channel_studies ORDER BY created_utc")]
    out = []
    for sid in ids:
        row = con.execute("SELECT parameters FROM channel_studies WHERE study_id = ?", (sid,)).fetchone()
        if row is None:
            sys.exit(f"channel.py: study {sid} not found in {path}")
        prr = [dict(lo_m=a, hi_m=b, prr=p, intended=n, received=r)
               for a, b, p, n, r in con.execute(
                   "SELECT distance_lo_m, distance_hi_m, prr, intended, received FROM prr "
                   "WHERE study_id = ? ORDER BY distance_lo_m", (sid,))]
        out.append((sid, json.loads(row[0]), prr))
    return out


def b1_umh(d):
    """WINNER+ B1 LOS as in the UMH model: fc 5.91 GHz, h' = 1.5 m, free-space floor (channel.md 1a)."""
    fc = 5.91
    d = max(d, 3.0)
    dbp = 4 * 1.5 * 1.5 * fc * 1e9 / 3e8
    if d < dbp:
        pl = 22.7 * math.log10(d) + 27 + 20 * math.log10(fc)
    else:
        pl = 40 * math.log10(d) + 7.56 - 2 * 17.3 * math.log10(1.5) + 2.7 * math.log10(fc)
    return max(pl, 20 * math.log10(d) + 46.4 + 20 * math.log10(fc / 5))


# channel.md 2c: QPSK r~0.7, 190 B, (SNR dB, BLER), linear interpolation; 1e-4 above 20 dB.
BLER = [(0, 1), (2, 0.9), (4, 0.7), (6, 0.4), (8, 0.13), (10, 0.045), (12, 0.017), (14, 0.007),
        (16, 1e-3), (20, 1e-3)]


def bler(snr):
    if snr <= BLER[0][0]:
        return 1.0
    if snr > BLER[-1][0]:
        return 1e-4
    for (x0, y0), (x1, y1) in zip(BLER, BLER[1:]):
        if snr <= x1:
            return y0 + (y1 - y0) * (snr - x0) / (x1 - x0)
    return 1e-4


def umh_bound(d, pt_dbm, rate_hz=10.0, sigma=3.0, psen=-90.5, noise=-95 - 10 * math.log10(50 / 10)):
    mean_rx = pt_dbm - b1_umh(d)
    ok = 0.0
    step = 0.05
    x = -6.0
    while x <= 6.0:  # integrate over the shadowing, in standard deviations
        w = math.exp(-0.5 * x * x) / math.sqrt(2 * math.pi) * step
        rx = mean_rx + sigma * x
        if rx >= psen:
            ok += w * (1.0 - bler(rx - noise))
        x += step
    return (1.0 - rate_hz / 1000.0) * ok


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--json", help="study JSON file, or - for stdin")
    ap.add_argument("--db", help="SQLite file written by channel-study --db")
    ap.add_argument("--study", action="append", default=[], help="study id (repeatable; default all)")
    ap.add_argument("--out", required=True, help="PNG to write")
    ap.add_argument("--umh-bound", type=float, metavar="PT_DBM", help="overlay the no-collision UMH reference")
    a = ap.parse_args()
    if bool(a.json) == bool(a.db):
        sys.exit("channel.py: give exactly one of --json or --db")
    studies = load_json(a.json) if a.json else load_db(a.db, a.study)

    fig, ax = plt.subplots(figsize=(7, 4.5))
    for sid, p, prr in studies:
        xs = [(b["lo_m"] + b["hi_m"]) / 2 for b in prr if b["intended"] > 0]
        ys = [b["prr"] for b in prr if b["intended"] > 0]
        label = (f"{p.get('mac')} {p.get('pathloss')} {p.get('tx_power_dbm')} dBm, "
                 f"{p.get('density_veh_per_km')} veh/km, {p.get('packet_bytes')} B, {p.get('rate_hz')} Hz")
        ax.plot(xs, ys, marker=".", label=label)
    if a.umh_bound is not None:
        d = list(range(0, 801, 10))
        ax.plot(d, [umh_bound(x, a.umh_bound) for x in d], "k--",
                label=f"UMH model without collisions (HD+SEN+PRO), {a.umh_bound:g} dBm")
    ax.set_xlabel("Tx-Rx distance [m]")
    ax.set_ylabel("PRR (TR 36.885)")
    ax.set_ylim(0, 1.02)
    ax.grid(True, alpha=0.4)
    ax.legend(fontsize=7, loc="lower left")
    ax.set_title("Packet reception ratio vs distance")
    fig.tight_layout()
    fig.savefig(a.out, dpi=120)


if __name__ == "__main__":
    main()
