#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""Plots of one strider-sim run (reads DIR/log.csv, DIR/timing.csv, DIR/footsteps.csv; writes PNGs into DIR):
  topview.png     nominal, planned and actual footsteps, CoM path and the obstacles over time (paper Fig. 3b / 5)
  solve_times.png MPC and footstep-planner solve times over time (paper Fig. 6)
  tracking.png    CoM height, CoM reference error and estimator error over time
usage: tools/plot_run.py DIR"""
import csv
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.patches import Circle, Rectangle  # noqa: E402


def read(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def col(rows, key):
    return [float(r[key]) for r in rows]


def foot_box(ax, x, y, yaw, color, alpha, label=None):
    L, W = 0.22, 0.10
    c, s = math.cos(yaw), math.sin(yaw)
    cx, cy = x - c * L / 2 + s * W / 2, y - s * L / 2 - c * W / 2
    ax.add_patch(Rectangle((cx, cy), L, W, angle=math.degrees(yaw), fill=True, fc=color, ec=color, alpha=alpha,
                           label=label))


def main():
    if len(sys.argv) != 2 or not os.path.isdir(sys.argv[1]):
        sys.exit(__doc__)
    d = sys.argv[1]
    log = read(os.path.join(d, "log.csv"))
    timing = read(os.path.join(d, "timing.csv"))
    steps = read(os.path.join(d, "footsteps.csv")) if os.path.exists(os.path.join(d, "footsteps.csv")) else []

    # Top view.
    fig, ax = plt.subplots(figsize=(11, 5))
    first = {"nominal": True, "planned": True}
    for s in steps:
        if s["kind"] == "nominal":
            foot_box(ax, float(s["x"]), float(s["y"]), float(s["yaw"]), "0.6", 0.35,
                     "nominal footsteps" if first["nominal"] else None)
            first["nominal"] = False
        elif s["kind"] == "planned":
            color = "tab:blue" if s["foot"] == "0" else "tab:red"
            foot_box(ax, float(s["x"]), float(s["y"]), float(s["yaw"]), color, 0.45,
                     "planned footsteps (L blue, R red)" if first["planned"] else None)
            first["planned"] = False
    # Actual soles while in stance (ground truth).
    for side, color in ((0, "navy"), (1, "darkred")):
        key = "true_lfoot" if side == 0 else "true_rfoot"
        st = "stance_l" if side == 0 else "stance_r"
        xs = [float(r[key + "_x"]) for r in log[::20] if r[st] == "1" and r["mode"] == "3"]
        ys = [float(r[key + "_y"]) for r in log[::20] if r[st] == "1" and r["mode"] == "3"]
        ax.plot(xs, ys, ".", color=color, ms=2, label="actual soles in stance" if side == 0 else None)
    ax.plot(col(log, "true_com_x"), col(log, "true_com_y"), "k-", lw=1.2, label="CoM (actual)")
    ax.plot(col(log, "com_ref_x")[::5], col(log, "com_ref_y")[::5], "g--", lw=0.8, label="CoM reference (MPC)")
    n_obs = max(int(r["obstacles"]) for r in log)
    shapes = read(os.path.join(d, "obstacles.csv")) if os.path.exists(os.path.join(d, "obstacles.csv")) else []
    if n_obs > 0:
        tmax = float(log[-1]["t"])
        for r in log[:: max(1, len(log) // 12)]:
            t = float(r["t"])
            for i in range(min(n_obs, 2)):
                ox, oy = float(r["o%d_x" % i]), float(r["o%d_y" % i])
                shape = shapes[i] if i < len(shapes) else {"shape": "sphere", "size_x": "0.3", "size_y": "0"}
                ec = plt.cm.viridis(t / tmax)
                if shape["shape"] == "box":
                    hx, hy = float(shape["size_x"]), float(shape["size_y"])
                    ax.add_patch(Rectangle((ox - hx, oy - hy), 2 * hx, 2 * hy, fill=False, ec=ec, lw=0.8))
                else:
                    ax.add_patch(Circle((ox, oy), float(shape["size_x"]), fill=False, ec=ec, lw=0.8))
        ax.plot([], [], "o", mfc="none", mec="tab:green", label="obstacle over time (colour = time)")
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title("Top view: %s" % os.path.basename(os.path.normpath(d)))
    ax.legend(loc="upper left", fontsize=7)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(os.path.join(d, "topview.png"), dpi=130)

    # Solve times.
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(10, 6), sharex=True)
    mt = [(float(r["t"]), float(r["mpc_solve_ms"])) for r in timing if float(r["mpc_solve_ms"]) > 0]
    if mt:
        a1.plot([m[0] for m in mt], [m[1] for m in mt], "o-", ms=2, lw=0.6)
    a1.axhline(75.0, color="r", ls="--", lw=0.8, label="node time 75 ms")
    a1.set_ylabel("MPC solve [ms]")
    a1.legend(fontsize=8)
    a1.grid(alpha=0.3)
    pt = [(float(r["t"]), float(r["planner_us"])) for r in timing if float(r["planner_us"]) > 0]
    if pt:
        a2.plot([p[0] for p in pt], [p[1] for p in pt], ".", ms=2)
    a2.set_ylabel("planner solve [us]")
    a2.set_xlabel("t [s]")
    a2.grid(alpha=0.3)
    fig.suptitle("Solve times (wall clock): MPC (Ipopt) and contact-space planner")
    fig.tight_layout()
    fig.savefig(os.path.join(d, "solve_times.png"), dpi=130)

    # Tracking.
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(10, 6), sharex=True)
    t = col(log, "t")
    a1.plot(t, col(log, "true_com_z"), label="CoM z (actual)")
    a1.plot(t, col(log, "com_ref_z"), "--", label="CoM z reference")
    a1.set_ylabel("[m]")
    a1.legend(fontsize=8)
    a1.grid(alpha=0.3)
    err = [math.dist((float(r["est_x"]), float(r["est_y"]), float(r["est_z"])),
                     (float(r["true_x"]), float(r["true_y"]), float(r["true_z"]))) for r in log]
    a2.plot(t, err, label="|estimated - true base position|")
    a2.set_ylabel("[m]")
    a2.set_xlabel("t [s]")
    a2.legend(fontsize=8)
    a2.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(os.path.join(d, "tracking.png"), dpi=130)


if __name__ == "__main__":
    main()
