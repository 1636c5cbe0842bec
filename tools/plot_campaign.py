#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""Plots of a strider-sim campaign (reads DIR/campaign.json, writes PNGs into DIR):
  obstacles: outcome.png  - the failure taxonomy (runs[].outcome): stacked bars by obstacle count and by the fastest
                            obstacle's speed, and every obstacle's entry time and speed coloured by its run's class
  push_map:  push_map.png - largest survived impulse per direction, one polar curve per gait phase
usage: tools/plot_campaign.py DIR"""
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


OUTCOMES = ["success", "fall", "contact", "short_of_goal", "unreachable", "crashed"]
COLOURS = {"success": "tab:green", "fall": "tab:red", "contact": "tab:orange", "short_of_goal": "tab:blue",
           "unreachable": "tab:purple", "crashed": "black"}


def Outcome(run):
    """runs[].outcome; campaign.json files from before the taxonomy: derived as the campaign did."""
    if run.get("outcome"):
        return run["outcome"]
    s = run.get("summary")
    if not isinstance(s, dict):
        return "crashed"
    if s.get("collisions", 0) > 0:
        return "contact"
    if s.get("fell"):
        return "fall"
    return "success" if run.get("success") else "short_of_goal"


def StackedBars(ax, groups, labels, runs_by_group, xlabel):
    bottom = [0] * len(groups)
    for k in OUTCOMES:
        h = [sum(1 for r in runs_by_group[g] if Outcome(r) == k) for g in groups]
        if sum(h) == 0:
            continue
        ax.bar(range(len(groups)), h, bottom=bottom, color=COLOURS[k], label=k, edgecolor="white", linewidth=0.5)
        bottom = [b + x for b, x in zip(bottom, h)]
    for i, g in enumerate(groups):
        n = len(runs_by_group[g])
        ok = sum(1 for r in runs_by_group[g] if Outcome(r) == "success")
        if n:
            ax.text(i, bottom[i], "%.0f %%" % (100.0 * ok / n), ha="center", va="bottom", fontsize=8)
    ax.set_xticks(range(len(groups)))
    ax.set_xticklabels(labels)
    ax.set_xlabel(xlabel)
    ax.set_ylabel("runs")
    ax.grid(axis="y", alpha=0.3)


def PlotOutcomes(c, path):
    runs = c["runs"]
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.8), gridspec_kw={"width_ratios": [1, 1.4, 1.6]})
    # By obstacle count.
    counts = sorted({r.get("obstacle_count", len(r.get("obstacles", []))) for r in runs})
    by_count = {n: [r for r in runs if r.get("obstacle_count", len(r.get("obstacles", []))) == n] for n in counts}
    StackedBars(axes[0], counts, [str(n) for n in counts], by_count, "obstacles in the scene")
    # By the fastest obstacle's speed (0.2 m/s bins).
    def vmax(r):
        return max([o["speed_mps"] for o in r.get("obstacles", [])] or [0.0])
    bins = sorted({int(vmax(r) / 0.2) for r in runs})
    by_bin = {b: [r for r in runs if int(vmax(r) / 0.2) == b] for b in bins}
    StackedBars(axes[1], bins, ["%.1f-%.1f" % (0.2 * b, 0.2 * (b + 1)) for b in bins], by_bin,
                "fastest obstacle's speed [m/s]")
    axes[1].legend(fontsize=8)
    # Every obstacle: entry time and speed, coloured by its run's class; marker size = radius.
    ax = axes[2]
    for run in runs:
        for k, ob in enumerate(run.get("obstacles", [])):
            ax.plot(ob["entry_time_s"], ob["speed_mps"], "o" if k == 0 else "s", color=COLOURS[Outcome(run)],
                    ms=6 + 10 * (ob["radius_m"] - 0.2), alpha=0.7)
    ax.set_xlabel("obstacle entry time [s] (o first, s second obstacle; size = radius)")
    ax.set_ylabel("obstacle speed [m/s]")
    ax.grid(alpha=0.3)
    t = c["totals"]
    outcomes = t.get("outcomes") or {k: sum(1 for r in runs if Outcome(r) == k) for k in OUTCOMES}
    fig.suptitle("%s (seed %s): %d/%d succeeded (%.1f %%); %s" %
                 (c["name"], c.get("seed"), t["successes"], t["runs"], 100 * t["success_rate"],
                  ", ".join("%d %s" % (v, k) for k, v in outcomes.items() if v and k != "success") or "no failures"))
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    print("campaign plot: %s" % path)


def main():
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    d = sys.argv[1]
    c = json.load(open(os.path.join(d, "campaign.json")))
    if c["kind"] == "obstacles":
        PlotOutcomes(c, os.path.join(d, "outcome.png"))
    else:
        cells = c["cells"]
        phases = sorted({x["phase"] for x in cells})
        fig = plt.figure(figsize=(7, 7))
        ax = fig.add_subplot(projection="polar")
        for ph in phases:
            pts = sorted((x for x in cells if x["phase"] == ph), key=lambda x: x["direction_deg"])
            ang = [math.radians(x["direction_deg"]) for x in pts]
            val = [x["max_survived_impulse_ns"] for x in pts]
            if len(pts) > 1:
                ang.append(ang[0])
                val.append(val[0])
            ax.plot(ang, val, "o-", label="phase %.2f" % pts[0]["phase_fraction"])
        ax.plot(0, 9.75, "r*", ms=14, label="paper push 9.75 N s")
        ax.set_title("%s: largest survived impulse [N s] by direction (0 = forward)" % c["name"])
        ax.legend(loc="lower left", fontsize=7, bbox_to_anchor=(-0.1, -0.1))
        fig.tight_layout()
        fig.savefig(os.path.join(d, "push_map.png"), dpi=130)
        print("campaign plot: %s" % os.path.join(d, "push_map.png"))
        print("phase  direction_deg  max_survived_ns")
        for x in cells:
            print("%5.2f  %13.0f  %15.2f" % (x["phase_fraction"], x["direction_deg"], x["max_survived_impulse_ns"]))


if __name__ == "__main__":
    main()
