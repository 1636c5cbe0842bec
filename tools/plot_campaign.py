#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""Plots of a strider-sim campaign (reads DIR/campaign.json, writes PNGs into DIR):
  obstacles: outcome.png  - success/failure against the obstacles' entry time and speed
  push_map:  push_map.png - largest survived impulse per direction, one polar curve per gait phase
usage: tools/plot_campaign.py DIR"""
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main():
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    d = sys.argv[1]
    c = json.load(open(os.path.join(d, "campaign.json")))
    if c["kind"] == "obstacles":
        fig, ax = plt.subplots(figsize=(7, 5))
        for run in c["runs"]:
            for k, ob in enumerate(run["obstacles"]):
                ax.plot(ob["entry_time_s"], ob["speed_mps"], "o" if k == 0 else "s",
                        color="tab:green" if run["success"] else "tab:red", ms=6 + 10 * (ob["radius_m"] - 0.2),
                        alpha=0.7)
        ax.plot([], [], "o", color="tab:green", label="success")
        ax.plot([], [], "o", color="tab:red", label="failure")
        ax.set_xlabel("obstacle entry time [s]")
        ax.set_ylabel("obstacle speed [m/s]")
        t = c["totals"]
        ax.set_title("%s: %d/%d succeeded (%.0f %%); marker size = radius" %
                     (c["name"], t["successes"], t["runs"], 100 * t["success_rate"]))
        ax.legend()
        ax.grid(alpha=0.3)
        fig.tight_layout()
        fig.savefig(os.path.join(d, "outcome.png"), dpi=130)
        print("campaign plot: %s" % os.path.join(d, "outcome.png"))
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
