#!/usr/bin/env python3
"""Draws the report figures of an autocast results store from the CSVs `autocast report --out DIR`
writes: outcome fractions per scenario x mode (chapter 4, Fig. 4.9), reaction time and closest
distance by collider speed (Fig. 4.10), and channel-study curves (crash / near-miss rate and reward
ratio against each radio parameter that varies). Headless: matplotlib's Agg backend."""

import argparse
import csv
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

OUTCOMES = ["crash", "deadlock", "near_miss", "incomplete", "safe"]
COLOURS = {"crash": "#c0392b", "deadlock": "#8e44ad", "near_miss": "#f39c12", "incomplete": "#95a5a6",
           "safe": "#27ae60"}
MODE_ORDER = ["none", "single", "autocast", "oracle"]



def save(fig, out, name):
    """Writes the figure as out/name at the report's resolution, closes it, returns the path."""
    path = os.path.join(out, name)
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path

def read_csv(path):
    if not os.path.exists(path):
        return []
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def num(s):
    try:
        v = float(s)
        return v if math.isfinite(v) else None
    except (TypeError, ValueError):
        return None


def mode_key(m):
    return (MODE_ORDER.index(m) if m in MODE_ORDER else len(MODE_ORDER), m)


def plot_outcomes(rows, out):
    """Fig. 4.9: per scenario, one group of bars per mode, a bar per class with its 95% Wilson
    interval as an error bar (a share of 5 repetitions is a wide interval, not a point)."""
    if not rows:
        return None
    scenarios = sorted({r["scenario"] for r in rows})
    fig, axes = plt.subplots(1, len(scenarios), figsize=(3.6 * len(scenarios) + 1, 3.6), squeeze=False, sharey=True)
    shown = [o for o in OUTCOMES if any(num(r.get(o + "_frac")) for r in rows)] or ["safe"]
    width = 0.8 / len(shown)
    for ax, sc in zip(axes[0], scenarios):
        mine = sorted((r for r in rows if r["scenario"] == sc), key=lambda r: mode_key(r["mode"]))
        for k, o in enumerate(shown):
            xs = [i + (k - (len(shown) - 1) / 2) * width for i in range(len(mine))]
            vals = [100.0 * (num(r.get(o + "_frac")) or 0.0) for r in mine]
            lows = [100.0 * (num(r.get(o + "_ci95_low")) if num(r.get(o + "_ci95_low")) is not None else v / 100.0)
                    for r, v in zip(mine, vals)]
            highs = [100.0 * (num(r.get(o + "_ci95_high")) if num(r.get(o + "_ci95_high")) is not None else v / 100.0)
                     for r, v in zip(mine, vals)]
            err = [[max(0.0, v - lo) for v, lo in zip(vals, lows)], [max(0.0, hi - v) for v, hi in zip(vals, highs)]]
            ax.bar(xs, vals, width * 0.95, color=COLOURS[o], label=o.replace("_", "-"), yerr=err, capsize=2,
                   error_kw={"elinewidth": 0.8, "ecolor": "#333333"})
        for i, r in enumerate(mine):
            ax.text(i, 103, "n=%s" % r["runs"], ha="center", va="bottom", fontsize=7)
        ax.set_xticks(range(len(mine)))
        ax.set_xticklabels([r["mode"] for r in mine])
        ax.set_title(sc)
        ax.set_ylim(0, 112)
    axes[0][0].set_ylabel("runs (%), 95% Wilson interval")
    handles, labels = axes[0][0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="center right", fontsize=8)
    fig.tight_layout(rect=(0, 0, 0.86, 1))
    return save(fig, out, "outcomes.png")


def plot_by_speed(runs, out, speed_rows=()):
    """Fig. 4.10: per scenario, box plots of reaction time and closest distance by collider speed,
    one box per mode side by side, with the mean and its 95% interval as a black error bar."""
    key = "param.collider_speed_kmh"
    stats = {(r["scenario"], r["mode"], num(r["collider_speed_kmh"])): r for r in speed_rows}
    runs = [r for r in runs if num(r.get(key)) is not None]
    if not runs:
        return None
    scenarios = sorted({r["scenario"] for r in runs})
    fig, axes = plt.subplots(len(scenarios), 2, figsize=(9, 2.8 * len(scenarios)), squeeze=False)
    for row, sc in enumerate(scenarios):
        mine = [r for r in runs if r["scenario"] == sc]
        speeds = sorted({num(r[key]) for r in mine})
        modes = sorted({r["mode"] for r in mine}, key=mode_key)
        width = 0.8 / max(1, len(modes))
        for col, (field, label) in enumerate([("reaction_time_s", "reaction time (s)"),
                                              ("closest_distance_m", "closest distance (m)")]):
            ax = axes[row][col]
            for k, mode in enumerate(modes):
                data, pos = [], []
                for i, sp in enumerate(speeds):
                    vals = [num(r[field]) for r in mine if r["mode"] == mode and num(r[key]) == sp]
                    vals = [v for v in vals if v is not None]
                    if vals:
                        data.append(vals)
                        pos.append(i + (k - (len(modes) - 1) / 2) * width)
                if data:
                    bp = ax.boxplot(data, positions=pos, widths=width * 0.9, patch_artist=True, manage_ticks=False)
                    colour = "C%d" % k
                    for patch in bp["boxes"]:
                        patch.set_facecolor(colour)
                        patch.set_alpha(0.6)
                    ax.plot([], [], color=colour, linewidth=6, alpha=0.6, label=mode)
                    # The mean with its 95% t interval (from by_speed.csv) as an error bar over each box.
                    for i, sp in enumerate(speeds):
                        st = stats.get((sc, mode, sp))
                        if not st:
                            continue
                        prefix = "reaction" if field == "reaction_time_s" else "closest"
                        unit = "_s" if prefix == "reaction" else "_m"
                        mean = num(st.get(prefix + "_mean" + unit))
                        lo, hi = num(st.get(prefix + "_ci95_low" + unit)), num(st.get(prefix + "_ci95_high" + unit))
                        if mean is None:
                            continue
                        x = i + (k - (len(modes) - 1) / 2) * width
                        yerr = [[mean - lo], [hi - mean]] if lo is not None and hi is not None else None
                        ax.errorbar([x], [mean], yerr=yerr, fmt="D", color="black", markersize=3, capsize=3,
                                    elinewidth=0.9)
            if field == "closest_distance_m":
                ax.axhline(2.0, color="grey", linestyle="--", linewidth=0.8)  # near-miss threshold
            ax.set_xticks(range(len(speeds)))
            ax.set_xticklabels(["%g" % s for s in speeds])
            ax.set_xlabel("collider speed (km/h)")
            ax.set_ylabel(label)
            ax.set_title(sc, fontsize=9)
            if ax.get_legend_handles_labels()[0]:
                ax.legend(fontsize=7)
    fig.tight_layout()
    return save(fig, out, "reaction_closest_by_speed.png")


def plot_channel(rows, out):
    """Channel studies: crash / near-miss rate, reward ratio and object loss against each varying radio parameter."""
    paths = []
    for param in sorted({r["param"] for r in rows}):
        mine = [r for r in rows if r["param"] == param]
        numeric = all(num(r["numeric"]) is not None for r in mine)
        values = sorted({r["value"] for r in mine}, key=(lambda v: float(v)) if numeric else None)
        xs = {v: (float(v) if numeric else i) for i, v in enumerate(values)}
        fig, (a1, a2, a3) = plt.subplots(1, 3, figsize=(14, 3.8))
        groups = sorted({(r["scenario"], r["mode"]) for r in mine}, key=lambda g: (g[0], mode_key(g[1])))
        for k, (sc, mode) in enumerate(groups):
            g = sorted((r for r in mine if r["scenario"] == sc and r["mode"] == mode), key=lambda r: xs[r["value"]])
            x = [xs[r["value"]] for r in g]
            colour = "C%d" % k
            a1.plot(x, [100 * float(r["crash_rate"]) for r in g], "-o", color=colour, label="%s/%s crash" % (sc, mode))
            a1.plot(x, [100 * float(r["near_miss_rate"]) for r in g], "--s", color=colour,
                    label="%s/%s near-miss" % (sc, mode))
            rr = [(xi, num(r["reward_ratio_mean"])) for xi, r in zip(x, g) if num(r["reward_ratio_mean"]) is not None]
            if rr:
                a2.plot([p[0] for p in rr], [p[1] for p in rr], "-o", color=colour, label="%s/%s" % (sc, mode))
            ds = [(xi, num(r.get("delivered_scheduled_mean"))) for xi, r in zip(x, g)
                  if num(r.get("delivered_scheduled_mean")) is not None]
            if ds:
                a2.plot([p[0] for p in ds], [p[1] for p in ds], ":^", color=colour)
            ol = [(xi, num(r.get("object_loss_mean"))) for xi, r in zip(x, g) if num(r.get("object_loss_mean")) is not None]
            if ol:
                a3.plot([p[0] for p in ol], [p[1] for p in ol], "-o", color=colour)
        for ax in (a1, a2, a3):
            ax.set_xlabel(param)
            if not numeric:
                ax.set_xticks(range(len(values)))
                ax.set_xticklabels(values)
        a1.set_ylabel("runs (%)")
        a1.set_ylim(-2, 102)  # a rate: a flat 0 must not be drawn as the middle of a +-0.04 axis
        a1.set_title("crash / near-miss rate", fontsize=9)
        a2.set_ylabel("reward ratio")
        a2.set_title("reward ratio: delivered / requested (solid), / scheduled (dotted)", fontsize=8)
        a3.set_ylabel("object loss rate")
        a3.set_title("scheduled (object, receiver) pairs lost", fontsize=9)
        handles, labels = a1.get_legend_handles_labels()
        fig.legend(handles, labels, loc="lower center", ncol=4, fontsize=6)
        if a2.get_legend_handles_labels()[0]:
            a2.legend(fontsize=6)
        legend_rows = (len(labels) + 3) // 4  # not `rows`: that is the input of the next parameter's pass
        fig.tight_layout(rect=(0, min(0.45, 0.05 * legend_rows + 0.02), 1, 1))
        paths.append(save(fig, out, "channel_%s.png" % param.replace(".", "_").replace("/", "_")))
    return paths


def plot_rate_mac(rows, out):
    """The channel-outcome study: crash (solid) and near-miss (dashed) rate against the data-plane rate, one
    line per MAC, a panel per scenario; Single, where present, as the grey reference it must beat."""
    if not rows:
        return None
    scenarios = sorted({r["scenario"] for r in rows})
    fig, axes = plt.subplots(1, len(scenarios), figsize=(5.2 * len(scenarios), 3.8), squeeze=False)
    for ax, sc in zip(axes[0], scenarios):
        mine = [r for r in rows if r["scenario"] == sc]
        series = sorted({(r["mode"], r["mac"]) for r in mine}, key=lambda g: (mode_key(g[0]), g[1]))
        for k, (mode, mac) in enumerate(series):
            g = sorted((r for r in mine if r["mode"] == mode and r["mac"] == mac), key=lambda r: float(r["rate_mbps"]))
            x = [float(r["rate_mbps"]) for r in g]
            colour = "0.6" if mode == "single" else "C%d" % k
            ax.plot(x, [100 * float(r["crash_rate"]) for r in g], "-o", color=colour, label="%s %s crash" % (mode, mac))
            ax.plot(x, [100 * float(r["near_miss_rate"]) for r in g], "--s", color=colour, markersize=3,
                    label="%s %s near miss" % (mode, mac))
        ax.set_xscale("log")
        rates = sorted({float(r["rate_mbps"]) for r in mine})
        ax.set_xticks(rates)
        ax.set_xticklabels(["%g" % r for r in rates])
        ax.minorticks_off()
        ax.set_xlabel("radio.rate_mbps (log)")
        ax.set_ylabel("runs (%)")
        ax.set_ylim(-2, 102)
        ax.set_title(sc, fontsize=9)
        ax.legend(fontsize=6)
    fig.tight_layout()
    return save(fig, out, "rate_mac.png")


def plot_channel_need(rows, out):
    """The channel-knee study: crash, near-miss and safe shares of AutoCast against the data-plane rate
    (log axis) with their 95% Wilson intervals as error bars; one figure per scenario, a panel per MAC
    (columns) and background load (rows); the knee (min_rate_mbps) dotted, Single's crash share grey."""
    paths = []
    for sc in sorted({r["scenario"] for r in rows}):
        mine = [r for r in rows if r["scenario"] == sc]
        macs = sorted({r["mac"] for r in mine})
        loads = sorted({float(r["load_veh_per_h"]) for r in mine})
        rates = sorted({float(r["rate_mbps"]) for r in mine})
        fig, axes = plt.subplots(len(loads), len(macs), figsize=(4.2 * len(macs), 3.2 * len(loads)), squeeze=False,
                                 sharex=True, sharey=True)
        for i, load in enumerate(loads):
            for j, mac in enumerate(macs):
                ax = axes[i][j]
                g = sorted((r for r in mine if r["mac"] == mac and float(r["load_veh_per_h"]) == load),
                           key=lambda r: float(r["rate_mbps"]))
                if not g:
                    ax.set_visible(False)
                    continue
                x = [float(r["rate_mbps"]) for r in g]
                for cls, marker in (("crash", "o"), ("near_miss", "s"), ("safe", "^")):
                    y = [100 * float(r[cls + "_share"]) for r in g]
                    lo = [100 * (float(r[cls + "_share"]) - float(r[cls + "_ci95_low"])) for r in g]
                    hi = [100 * (float(r[cls + "_ci95_high"]) - float(r[cls + "_share"])) for r in g]
                    ax.errorbar(x, y, yerr=[lo, hi], fmt="-" + marker, color=COLOURS[cls], markersize=4, capsize=2,
                                linewidth=1, label=cls.replace("_", " "))
                single = num(g[0].get("single_crash_share"))
                if single is not None:
                    ax.axhspan(100 * float(g[0]["single_crash_ci95_low"]), 100 * float(g[0]["single_crash_ci95_high"]),
                               color="0.85", zorder=0, label="Single crash (95% CI)")
                ax.axvline(float(g[0]["min_rate_mbps"]), color="0.3", linestyle=":", label="knee (min rate)")
                ax.set_xscale("log")
                ax.set_xticks(rates)  # the panels share their x axis: every rate of the scenario
                ax.set_xticklabels(["%g" % v for v in rates], fontsize=7)
                ax.minorticks_off()
                ax.set_ylim(-5, 105)
                ax.set_title("%s, load %s" % (mac, "none" if load == 0 else "%g veh/h" % load), fontsize=9)
                if i == len(loads) - 1:
                    ax.set_xlabel("radio.rate_mbps (log)")
                if j == 0:
                    ax.set_ylabel("AutoCast runs (%)")
        axes[0][0].legend(fontsize=6, loc="center left")
        fig.suptitle("%s: outcome shares against the data-plane rate" % sc, fontsize=10)
        fig.tight_layout()
        paths.append(save(fig, out, "channel_need_%s.png" % sc))
    return paths


def plot_awareness(rows, prr_rows, out):
    """Collective perception against market penetration: the environmental awareness ratio by own
    sensors (dashed) and with what was received (solid), one line per scenario and mode; and PRR vs
    distance, one line per scenario, mode and penetration. Drawn when there is anything to compare."""
    paths = []
    groups = sorted({(r["scenario"], r["mode"]) for r in rows}, key=lambda g: (g[0], mode_key(g[1])))
    if any(len({r["penetration"] for r in rows if (r["scenario"], r["mode"]) == g}) > 1 for g in groups):
        fig, ax = plt.subplots(figsize=(6.0, 4.0))
        for k, g in enumerate(groups):
            mine = sorted((r for r in rows if (r["scenario"], r["mode"]) == g), key=lambda r: float(r["penetration"]))
            x = [100 * float(r["penetration"]) for r in mine]
            ax.plot(x, [float(r["awareness_with_received"]) for r in mine], "-o", color="C%d" % k,
                    label="%s %s, with received" % g)
            ax.plot(x, [float(r["awareness_own"]) for r in mine], "--", color="C%d" % k, label="%s %s, own sensors" % g)
        ax.set_xlabel("market penetration (% of vehicles equipped)")
        ax.set_ylabel("environmental awareness ratio")
        ax.set_ylim(0, 1.02)
        ax.legend(fontsize=7)
        fig.tight_layout()
        paths.append(save(fig, out, "awareness_penetration.png"))
    if prr_rows:
        fig, ax = plt.subplots(figsize=(6.0, 4.0))
        lines = sorted({(r["scenario"], r["mode"], r["penetration"]) for r in prr_rows})
        for k, g in enumerate(lines):
            mine = sorted((r for r in prr_rows if (r["scenario"], r["mode"], r["penetration"]) == g),
                          key=lambda r: float(r["distance_lo_m"]))
            x = [(float(r["distance_lo_m"]) + float(r["distance_hi_m"])) / 2 for r in mine]
            ax.plot(x, [float(r["prr"]) for r in mine], "-o", markersize=3, color="C%d" % (k % 10),
                    label="%s %s p=%g" % (g[0], g[1], float(g[2])))
        ax.set_xlabel("sender-receiver distance (m)")
        ax.set_ylabel("PRR of data-plane packets")
        ax.set_ylim(0, 1.02)
        ax.legend(fontsize=6)
        fig.tight_layout()
        paths.append(save(fig, out, "prr_distance.png"))
    return paths


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--csv-dir", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--list", help="write the PNG paths here, one a line")
    args = ap.parse_args()
    os.makedirs(args.out, exist_ok=True)
    written = [
        plot_outcomes(read_csv(os.path.join(args.csv_dir, "outcomes.csv")), args.out),
        plot_by_speed(read_csv(os.path.join(args.csv_dir, "runs.csv")), args.out,
                      read_csv(os.path.join(args.csv_dir, "by_speed.csv"))),
    ]
    written += plot_channel(read_csv(os.path.join(args.csv_dir, "channel.csv")), args.out)
    rate_mac = os.path.join(args.csv_dir, "rate_mac.csv")
    if os.path.exists(rate_mac):
        written.append(plot_rate_mac(read_csv(rate_mac), args.out))
    need = os.path.join(args.csv_dir, "channel_need.csv")
    if os.path.exists(need):
        written += plot_channel_need(read_csv(need), args.out)
    awareness = os.path.join(args.csv_dir, "awareness.csv")
    if os.path.exists(awareness):
        prr = os.path.join(args.csv_dir, "prr_distance.csv")
        written += plot_awareness(read_csv(awareness), read_csv(prr) if os.path.exists(prr) else [], args.out)
    written = [p for p in written if p]
    if args.list:
        with open(args.list, "w") as f:
            f.write("".join(p + "\n" for p in written))
    else:
        for p in written:
            print(p)
    return 0


if __name__ == "__main__":
    sys.exit(main())
