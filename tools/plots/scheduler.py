#!/usr/bin/env python3
"""Figures 4.14-4.16 of the AutoCast chapter from `autocast bench-scheduler --png DIR` output.

Reads DIR/scheduler_rows.json (one object per (vehicles, algorithm) row) and
DIR/fig4_16_latency.csv (one line per scheduled object), writes DIR/fig4_14_rewards.png,
DIR/fig4_15_compute.png and DIR/fig4_16_latency.png.
Usage: scheduler.py DIR
"""
import csv
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import matplotlib.ticker  # noqa: E402

ALGORITHMS = ["optimal", "fptas", "greedy", "agnostic", "round_robin"]
LABELS = {"optimal": "Optimal", "fptas": "FPTAS", "greedy": "Greedy", "agnostic": "Agnostic", "round_robin": "Round-robin"}
COLORS = {"optimal": "tab:blue", "fptas": "tab:orange", "greedy": "tab:green", "agnostic": "tab:red",
          "round_robin": "tab:purple"}


def load_rows(d):
    with open(os.path.join(d, "scheduler_rows.json")) as f:
        rows = json.load(f)
    vehicles = sorted({r["vehicles"] for r in rows})
    by = {(r["vehicles"], r["algorithm"]): r for r in rows}
    return vehicles, by


def value(by, v, a, key):
    r = by.get((v, a))
    if r is None or r.get("skipped") or r.get(key) is None:
        return None
    return r[key]


def grouped_bars(ax, vehicles, by, key, scale=1.0):
    width = 0.8 / len(ALGORITHMS)
    for n, a in enumerate(ALGORITHMS):
        xs, ys = [], []
        for i, v in enumerate(vehicles):
            y = value(by, v, a, key)
            if y is None:
                ax.text(i + (n - 1.5) * width, 0, "skip", rotation=90, ha="center", va="bottom", fontsize=6)
                continue
            xs.append(i + (n - 1.5) * width)
            ys.append(y * scale)
        ax.bar(xs, ys, width, label=LABELS[a], color=COLORS[a])
    ax.set_xticks(range(len(vehicles)))
    ax.set_xticklabels([str(v) for v in vehicles])


def fig_4_14(d, vehicles, by):
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(7, 7), sharex=True)
    grouped_bars(top, vehicles, by, "total_reward")
    top.set_ylabel("Total scheduled reward")
    top.set_yscale("log")
    top.legend(ncol=4, fontsize=8)
    top.set_title("Fig. 4.14: total reward and reward ratio vs. number of vehicles")
    grouped_bars(bottom, vehicles, by, "reward_ratio", 100.0)
    width = 0.8 / len(ALGORITHMS)
    for n, a in enumerate(ALGORITHMS):
        pts = [(i + (n - 1.5) * width, value(by, v, a, "demand_ratio")) for i, v in enumerate(vehicles)]
        pts = [(x, 100.0 * y) for x, y in pts if y is not None]
        if pts:
            bottom.plot([p[0] for p in pts], [p[1] for p in pts], "k_", markersize=9,
                        label="delivered / all reward on offer" if n == 0 else None)
    bottom.set_ylabel("Reward ratio (%)\nbars: delivered / scheduled")
    bottom.set_xlabel("Number of vehicles")
    bottom.set_ylim(0, 105)
    bottom.legend(loc="upper center", bbox_to_anchor=(0.5, -0.2), ncol=5, fontsize=7)
    fig.tight_layout()
    fig.savefig(os.path.join(d, "fig4_14_rewards.png"), dpi=120)
    plt.close(fig)


def fig_4_15(d, vehicles, by):
    fig, ax = plt.subplots(figsize=(7, 4))
    for a in ALGORITHMS:
        pts = [(v, value(by, v, a, "compute_ms")) for v in vehicles]
        pts = [(v, y / 1000.0) for v, y in pts if y is not None and y > 0]
        if pts:
            ax.plot([p[0] for p in pts], [p[1] for p in pts], "o-", color=COLORS[a], label=LABELS[a])
        for v in vehicles:
            if value(by, v, a, "compute_ms") is None and (v, a) in by:
                ax.annotate(LABELS[a] + " skipped", (v, 1e-1), fontsize=6, rotation=90, color=COLORS[a])
    ax.axhline(0.1, color="gray", linestyle="--", linewidth=1, label="T_d = 100 ms")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xticks(vehicles)
    ax.set_xticklabels([str(v) for v in vehicles])
    ax.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
    ax.set_xlabel("Number of vehicles")
    ax.set_ylabel("Computation time (s)")
    ax.set_title("Fig. 4.15: computation time vs. number of vehicles (median)")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(d, "fig4_15_compute.png"), dpi=120)
    plt.close(fig)


def fig_4_16(d):
    points = {}
    with open(os.path.join(d, "fig4_16_latency.csv")) as f:
        for r in csv.DictReader(f):
            points.setdefault(int(r["vehicles"]), {}).setdefault(r["algorithm"], []).append(
                (float(r["normalized_reward"]), float(r["latency_ms"])))
    panels = sorted(points)
    if not panels:
        return
    cols = 2
    rows = (len(panels) + 1) // 2
    fig, axes = plt.subplots(rows, cols, figsize=(8, 3.2 * rows), squeeze=False)
    for n, c in enumerate(panels):
        ax = axes[n // cols][n % cols]
        for a, marker in (("greedy", "o"), ("agnostic", "x")):
            pts = points[c].get(a, [])
            ax.scatter([p[0] for p in pts], [p[1] for p in pts], s=12, marker=marker, color=COLORS[a],
                       label=LABELS[a], alpha=0.7)
        ax.set_title(f"C = {c}")
        ax.set_xlim(-0.02, 1.02)
        ax.set_ylim(0, 105)
        ax.set_xlabel("Normalized reward (y/s, max = 1)")
        ax.set_ylabel("Latency (ms)")
        ax.legend(fontsize=7)
    for n in range(len(panels), rows * cols):
        axes[n // cols][n % cols].axis("off")
    fig.suptitle("Fig. 4.16: scheduled latency vs. normalized reward")
    fig.tight_layout()
    fig.savefig(os.path.join(d, "fig4_16_latency.png"), dpi=120)
    plt.close(fig)


def main():
    if len(sys.argv) != 2:
        print(__doc__, file=sys.stderr)
        return 2
    d = sys.argv[1]
    vehicles, by = load_rows(d)
    fig_4_14(d, vehicles, by)
    fig_4_15(d, vehicles, by)
    fig_4_16(d)
    return 0


if __name__ == "__main__":
    sys.exit(main())
