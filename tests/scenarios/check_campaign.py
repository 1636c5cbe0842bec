#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""Runs a short campaign with strider-sim and checks it against bounds.

  check_campaign.py SIM CAMPAIGN_FILE OUT_DIR obstacles --min-success-rate R [--min-stance-width M]
  check_campaign.py SIM CAMPAIGN_FILE OUT_DIR push --min-forward-impulse NS

obstacles: campaign.json has one entry per run with its parameters and summary, the totals agree with the runs,
           every failed run has a reproducer (failures/<i>.yaml + .cmd), and the success rate is at least R.
           --min-stance-width: in every run that did not fall, every touchdown (log.csv: a stance flag rising into
           double stance) leaves the left sole at least M to the left of the right one, in the heading frame.
push:      every cell has a bisection result; the largest survived forward impulse of every phase is at least NS
           (the paper's pushes: 97.5 N for 0.1 s = 9.75 N s).
"""
import argparse
import csv
import json
import math
import os
import subprocess
import sys


def touchdown_widths(log_csv):
    """(t, lateral distance of the left sole from the right one in the base heading frame) at every touchdown."""
    out = []
    prev = None
    with open(log_csv) as f:
        for row in csv.DictReader(f):
            st = (row["stance_l"], row["stance_r"])
            if prev is not None and st != prev and st == ("1", "1"):
                yaw = float(row["yaw"])
                dx = float(row["true_lfoot_x"]) - float(row["true_rfoot_x"])
                dy = float(row["true_lfoot_y"]) - float(row["true_rfoot_y"])
                out.append((float(row["t"]), -math.sin(yaw) * dx + math.cos(yaw) * dy))
            prev = st
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("sim")
    ap.add_argument("campaign")
    ap.add_argument("out")
    ap.add_argument("kind", choices=["obstacles", "push"])
    ap.add_argument("--min-success-rate", type=float, default=None)
    ap.add_argument("--min-forward-impulse", type=float, default=None)
    ap.add_argument("--min-stance-width", type=float, default=None)
    a = ap.parse_args()
    cmd = [a.sim, "--campaign", a.campaign, "--out", a.out]
    print(" ".join(cmd), flush=True)
    rc = subprocess.call(cmd)
    if rc != 0:
        print("check_campaign: FAIL strider-sim exited %d" % rc)
        return 1
    with open(os.path.join(a.out, "campaign.json")) as f:
        c = json.load(f)
    failures = []

    def check(what, ok):
        print(("ok   " if ok else "FAIL ") + what)
        if not ok:
            failures.append(what)

    if a.kind == "obstacles":
        runs = c["runs"]
        t = c["totals"]
        ok_runs = [r for r in runs if r.get("success")]
        check("%d runs, each with its summary" % len(runs), len(runs) == t["runs"] and all("summary" in r for r in runs))
        check("totals agree with the runs (%d successes)" % len(ok_runs), t["successes"] == len(ok_runs))
        check("totals: the outcome counts cover every run (%s)" % t.get("outcomes"),
              sum(t.get("outcomes", {}).values()) == t["runs"] and
              all(t["outcomes"][k] == sum(r["outcome"] == k for r in runs) for k in t["outcomes"]))
        for r in runs:
            s = r["summary"]
            want = (not s["fell"]) and s["collisions"] == 0 and s["goal_reached"]
            check("run %d: outcome=%s success=%s matches fell=%s collisions=%s goal_reached=%s" %
                  (r["index"], r["outcome"], r["success"], s["fell"], s["collisions"], s["goal_reached"]),
                  r["success"] == (r["outcome"] == "success") and (want or not r["success"]) and
                  (r["success"] or not want or r["outcome"] == "crashed"))
            if "goal" in r:
                # The goal is clear of every sphere at rest (goal_clearance_m, 0.8 m, from its surface), and a run
                # ends by its (possibly lengthened) duration.
                g = r["goal"]
                gaps = [math.hypot(g[0] - o["stop_xyz"][0], g[1] - o["stop_xyz"][1]) - o["radius_m"]
                        for o in r["obstacles"]]
                check("run %d: goal %s is >= 0.8 m from every sphere (%s)" %
                      (r["index"], [round(v, 3) for v in g], ", ".join("%.3f" % d for d in gaps)),
                      all(d >= 0.8 - 1e-6 for d in gaps))
                check("run %d: ended at %.2f s, within its duration %.2f s" % (r["index"], s["sim_time_s"],
                                                                             r["duration_s"]),
                      s["sim_time_s"] <= r["duration_s"] + 1e-6)
                if r["success"] and s.get("steps_taken", 0) > 0:
                    # Every sphere at rest (entry + path / speed), then 2 s standing: before the duration ends.
                    rest = max([o["entry_time_s"] + math.dist(o["start_xyz"], o["stop_xyz"]) / o["speed_mps"]
                                for o in r["obstacles"]] or [0.0])
                    check("run %d: a success ends early (end_when_settled_s) at %.2f s < %.2f s (spheres at rest "
                          "%.2f s)" % (r["index"], s["sim_time_s"], r["duration_s"], rest),
                          s["sim_time_s"] < r["duration_s"] - 0.5 or rest + 2.0 > r["duration_s"] - 0.5)
                    check("run %d: not before the spheres are at rest + 2 s" % r["index"],
                          s["sim_time_s"] >= rest + 2.0 - 0.01)
            check("run %d: side_switches %s is the summary's" % (r["index"], r.get("side_switches")),
                  r.get("side_switches") == s["planner"]["side_switches"])
            check("run %d: foot_overlap_ticks %s is the summary's" % (r["index"], r.get("foot_overlap_ticks")),
                  r.get("foot_overlap_ticks") == s["foot_overlap_ticks"])
            if not r["fell"]:
                check("run %d: the feet never passed through each other (foot_overlap_ticks 0)" % r["index"],
                      s["foot_overlap_ticks"] == 0)
            if a.min_stance_width is not None and not r["fell"]:
                widths = touchdown_widths(os.path.join(a.out, "runs", str(r["index"]), "log.csv"))
                t_min, w_min = min(widths, key=lambda x: x[1]) if widths else (0.0, math.inf)
                check("run %d: %d touchdowns, the narrowest %.3f m wide (t %.2f s) >= %.3f m" %
                      (r["index"], len(widths), w_min, t_min, a.min_stance_width),
                      len(widths) > 0 and w_min >= a.min_stance_width)
            if not r["success"]:
                base = os.path.join(a.out, "failures", str(r["index"]))
                check("run %d: reproducer %s.yaml and .cmd written" % (r["index"], base),
                      os.path.isfile(base + ".yaml") and os.path.isfile(base + ".cmd"))
        sw = t.get("side_switches", {})
        per_run = [r["side_switches"] for r in runs]
        check("totals: side switches %s agree with the runs" % sw,
              sw.get("total") == sum(per_run) and sw.get("max_per_run") == max(per_run) and
              sw.get("runs_with_any") == sum(k > 0 for k in per_run))
        fo = t.get("foot_overlap", {})
        per_run = [r["foot_overlap_ticks"] for r in runs]
        check("totals: foot overlap %s agrees with the runs" % fo,
              fo.get("runs_with_any") == sum(k > 0 for k in per_run) and fo.get("max_ticks_per_run") == max(per_run))
        rate = t["success_rate"]
        if a.min_success_rate is not None:
            check("success rate %.2f >= %.2f" % (rate, a.min_success_rate), rate >= a.min_success_rate - 1e-12)
    else:
        cells = c.get("cells", [])
        check("%d cells with a bisection result" % len(cells),
              len(cells) > 0 and all("max_survived_impulse_ns" in x for x in cells))
        for x in cells:
            print("  phase %s direction %s deg: survived %.2f N s (%d probes)" %
                  (x["phase"], x["direction_deg"], x["max_survived_impulse_ns"], x["probes"]))
        fwd = [x for x in cells if abs(float(x.get("direction_deg", 1.0))) < 1e-9]
        if a.min_forward_impulse is not None:
            check("forward cells present (%d)" % len(fwd), len(fwd) > 0)
            for x in fwd:
                check("phase %s: forward impulse survived %.2f N s >= %.2f N s" %
                      (x["phase"], x["max_survived_impulse_ns"], a.min_forward_impulse),
                      x["max_survived_impulse_ns"] >= a.min_forward_impulse)
            pp = c["paper_push"]
            check("campaign.json: paper push inside the survived region (%s, min forward %.2f N s)" %
                  (pp["inside_survived_region"], pp["min_forward_survived_ns"]),
                  pp["inside_survived_region"] == (pp["min_forward_survived_ns"] >= 9.75))
    print("check_campaign: %s (%d failed checks)" % ("FAIL" if failures else "PASS", len(failures)))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
