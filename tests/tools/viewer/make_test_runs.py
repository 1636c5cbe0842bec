#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""Test data of the viewer tests (CTest fixture viewer_data): two short lockstep strider-sim runs and a campaign
directory assembled from them.
  OUT/run       the obstacle scenario for 4 s (the sphere starts moving at 2 s, in view of the start pose)
  OUT/fall      a walk with a 600 N x 0.2 s sideways push at 1.3 s: the robot falls (exit 1, fell = true)
  OUT/three     three obstacles for 1.5 s (the flight log has every obstacle; log.csv two)
  OUT/campaign  campaign.json (kind obstacles, success = no fall and no contact) with runs/0 = run, runs/1 = fall
usage: make_test_runs.py STRIDER_SIM OUT"""
import json
import os
import shutil
import subprocess
import sys

FALL = """name: viewer_fall
duration_s: 3.0
walk: {steps: 4, step_length_m: 0.2, step_width_m: 0.2, step_time_s: 0.75, start_s: 1.0}
pushes:
  - {at_s: 1.3, force_n: [0, 600, 0], duration_s: 0.2}
"""
THREE = """name: viewer_three
duration_s: 1.5
walk: {steps: 4, step_length_m: 0.2, step_width_m: 0.2, step_time_s: 0.75, start_s: 1.0}
obstacles:
  - {shape: sphere, radius_m: 0.2, start_xyz: [2.0, 1.5, 0.2], stop_xyz: [2.0, 1.0, 0.2], move_start_s: 0.5, move_duration_s: 1.0}
  - {shape: sphere, radius_m: 0.2, start_xyz: [2.5, -1.5, 0.2], stop_xyz: [2.5, -1.0, 0.2], move_start_s: 0.5, move_duration_s: 1.0}
  - {shape: sphere, radius_m: 0.25, start_xyz: [3.0, 1.5, 0.25], stop_xyz: [3.0, 1.2, 0.25], move_start_s: 0.5, move_duration_s: 1.0}
"""


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    sim, out = sys.argv[1], sys.argv[2]
    shutil.rmtree(out, ignore_errors=True)
    os.makedirs(out)
    with open(os.path.join(out, "fall.yaml"), "w") as f:
        f.write(FALL)
    with open(os.path.join(out, "three.yaml"), "w") as f:
        f.write(THREE)
    procs = [subprocess.Popen([sim, "--scenario", "obstacle", "--duration", "4", "--out", os.path.join(out, "run"),
                               "--quiet"]),
             subprocess.Popen([sim, "--scenario", os.path.join(out, "fall.yaml"), "--out", os.path.join(out, "fall"),
                               "--quiet"]),
             subprocess.Popen([sim, "--scenario", os.path.join(out, "three.yaml"), "--out", os.path.join(out, "three"),
                               "--quiet"])]
    codes = [p.wait() for p in procs]
    if codes != [0, 1, 0]:  # the fall ends in a fault (exit 1) by design
        sys.exit("make_test_runs: strider-sim exit codes %s, expected [0, 1, 0]" % codes)
    camp = os.path.join(out, "campaign")
    runs = []
    for i, name in enumerate(["run", "fall"]):
        dst = os.path.join(camp, "runs", str(i))
        shutil.copytree(os.path.join(out, name), dst)
        with open(os.path.join(dst, "summary.json")) as f:
            s = json.load(f)
        runs.append({"index": i, "seed": s["seed"], "obstacles": [], "success": not s["fell"] and s["collisions"] == 0,
                     "summary": s})
    ok = sum(r["success"] for r in runs)
    with open(os.path.join(camp, "campaign.json"), "w") as f:
        json.dump({"name": "viewer_test", "kind": "obstacles", "seed": 1, "config": "", "runs": runs,
                   "totals": {"runs": len(runs), "successes": ok, "success_rate": ok / len(runs),
                              "failed_runs": [r["index"] for r in runs if not r["success"]]}}, f, indent=1)
    print("make_test_runs: %s (run, fall, three, campaign)" % out)


if __name__ == "__main__":
    main()
