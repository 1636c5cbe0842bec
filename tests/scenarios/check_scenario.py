#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""Runs strider-sim on a scenario and checks its summary.json against expectations.
usage: check_scenario.py STRIDER_SIM OUT_DIR SCENARIO [--args "..."] [--expect key=value ...] [--max key=value ...]
  --expect fell=false goal_reached=true collisions=0 mpc.deadline_misses=0 rt_heap_allocations=0
  --max    max_estimation_error_m=0.05   (numeric upper bounds)
  --min    min_obstacle_clearance_m=0.0  (numeric lower bounds)
Every run must also keep its feet apart (foot_overlap_ticks = 0: the simulation does not collide the robot with itself,
so a step across the other foot would otherwise pass).
Prints the summary's key figures; exits 1 on the first unmet expectation."""
import argparse
import json
import os
import shlex
import subprocess
import sys


def get(summary, dotted):
    v = summary
    for k in dotted.split("."):
        v = v[k]
    return v


def parse_value(text):
    if text in ("true", "false"):
        return text == "true"
    try:
        return int(text)
    except ValueError:
        return float(text)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("sim")
    ap.add_argument("out")
    ap.add_argument("scenario")
    ap.add_argument("--args", default="")
    ap.add_argument("--expect", nargs="*", default=[])
    ap.add_argument("--max", nargs="*", default=[])
    ap.add_argument("--min", nargs="*", default=[])
    ap.add_argument("--exit-code", type=int, default=0)
    ap.add_argument("--any-exit-code", action="store_true",
                    help="do not check the exit code (a fault is allowed; the expectations still are checked)")
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    cmd = [a.sim, "--scenario", a.scenario, "--out", a.out, "--quiet"] + shlex.split(a.args)
    print("running:", " ".join(cmd), flush=True)
    rc = subprocess.run(cmd).returncode
    path = os.path.join(a.out, "summary.json")
    if not os.path.exists(path):
        sys.exit("no summary.json (exit code %d)" % rc)
    s = json.load(open(path))
    print(json.dumps({k: s[k] for k in ("scenario", "sim_time_s", "fell", "goal_reached", "collisions",
                                        "foot_overlap_ticks", "min_obstacle_clearance_m", "base_final_xyz",
                                        "rt_heap_allocations", "max_estimation_error_m", "faults")}, indent=None))
    print("mpc:", s["mpc"], "timing p50/p99 [mpc ms, planner us, wbc us]:",
          [(round(s["timing"][k]["p50"], 2), round(s["timing"][k]["p99"], 2))
           for k in ("mpc_solve_ms", "planner_solve_us", "wbc_tick_us")])
    failed = []
    if rc != a.exit_code and not (a.any_exit_code and rc in (0, 1)):
        failed.append("exit code %d, expected %d" % (rc, a.exit_code))
    if s.get("foot_overlap_ticks", 0) != 0:
        failed.append("foot_overlap_ticks = %r, expected 0 (the feet passed through each other)"
                      % s["foot_overlap_ticks"])
    for e in a.expect:
        k, v = e.split("=", 1)
        if get(s, k) != parse_value(v):
            failed.append("%s = %r, expected %s" % (k, get(s, k), v))
    for e in a.max:
        k, v = e.split("=", 1)
        if get(s, k) is None or get(s, k) > float(v):
            failed.append("%s = %r, expected <= %s" % (k, get(s, k), v))
    for e in a.min:
        k, v = e.split("=", 1)
        if get(s, k) is None or get(s, k) < float(v):
            failed.append("%s = %r, expected >= %s" % (k, get(s, k), v))
    for f in failed:
        print("FAILED:", f)
    sys.exit(1 if failed else 0)


if __name__ == "__main__":
    main()
