#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""Sharded campaigns ([robust]): a tiny campaign run unsharded and as 2 shards + strider-sim --campaign-merge must
give the same campaign.json (header, run/cell order, per-run results, totals), apart from the wall-clock figures of
each run's summary (timing, mpc.deadline_misses, mpc/planner.latency_exceeded, the flight log's sizes and
directory). Then bad --shard / --campaign-merge input: exit 2 with the flag or field named.
usage: check_campaign_shards.py STRIDER_SIM OUT_DIR obstacles|push"""
import copy
import json
import os
import shutil
import subprocess
import sys

OBSTACLES = """# 4 short walks past one or two spheres (check_campaign_shards.py)
name: shard_test
kind: obstacles
seed: 3
base: obstacle
duration_s: 5.0
jobs: 2
obstacles:
  runs: 4
  count: [1, 2]
  radius_m: [0.2, 0.45]
  entry_time_s: [1.0, 2.0]
  speed_mps: [0.3, 0.8]
  stop_x_m: [0.6, 1.2]
  stop_offset_m: [-0.1, 0.1]
  start_distance_m: [1.0, 1.4]
"""

PUSH = """# 3 cells (forward at 2 phases, left at phase 0), a coarse bisection (check_campaign_shards.py)
name: shard_push_test
kind: push_map
seed: 1
base: walk
jobs: 2
push:
  phases: 2
  directions: 4
  max_cells: 3
  duration_s: 0.1
  impulse_ns: [0.0, 32.0]
  tolerance_ns: 16.0
  first_push_step: 3
  settle_s: 0.5
"""

failures = []


def check(what, ok, detail=""):
    print(("ok   " if ok else "FAIL ") + what + ("" if ok or not detail else "\n     " + detail), flush=True)
    if not ok:
        failures.append(what)


def run(cmd):
    print("$ " + " ".join(cmd), flush=True)
    p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, universal_newlines=True)
    sys.stdout.write(p.stdout)
    sys.stdout.write(p.stderr)
    return p


def strip(run_or_cell):
    r = copy.deepcopy(run_or_cell)
    s = r.get("summary")
    if isinstance(s, dict):
        s.pop("timing", None)
        s.pop("log", None)  # directory and sizes (the log holds wall-clock timing records)
        for k in ("mpc", "planner"):
            if isinstance(s.get(k), dict):
                s[k].pop("deadline_misses", None)
                s[k].pop("latency_exceeded", None)
    return r


def main():
    if len(sys.argv) != 4 or sys.argv[3] not in ("obstacles", "push"):
        sys.exit(__doc__)
    sim, out, kind = sys.argv[1], sys.argv[2], sys.argv[3]
    shutil.rmtree(out, ignore_errors=True)
    os.makedirs(out)
    camp = os.path.join(out, "campaign.yaml")
    with open(camp, "w") as f:
        f.write(OBSTACLES if kind == "obstacles" else PUSH)
    d = {k: os.path.join(out, k) for k in ("full", "s1", "s2", "merged")}
    check("unsharded campaign exits 0", run([sim, "--campaign", camp, "--out", d["full"]]).returncode == 0)
    check("shard 1/2 exits 0", run([sim, "--campaign", camp, "--shard", "1/2", "--out", d["s1"], "--quiet"]).returncode == 0)
    check("shard 2/2 exits 0", run([sim, "--campaign", camp, "--shard", "2/2", "--out", d["s2"], "--quiet"]).returncode == 0)
    p = run([sim, "--campaign-merge", d["s1"], d["s2"], "--out", d["merged"]])
    check("--campaign-merge exits 0 and prints its progress", p.returncode == 0 and "campaign-merge: 2/2 shards" in p.stdout)
    if failures:
        return 1
    full, merged = (json.load(open(os.path.join(d[k], "campaign.json"))) for k in ("full", "merged"))
    s1, s2 = (json.load(open(os.path.join(d[k], "campaign.json"))) for k in ("s1", "s2"))
    items = "runs" if kind == "obstacles" else "cells"
    key = "index" if kind == "obstacles" else "cell"
    n = len(full[items])
    check("shards record shard k/n", s1.get("shard") == {"k": 1, "n": 2} and s2.get("shard") == {"k": 2, "n": 2})
    check("shard 1/2 ran the even indices, 2/2 the odd ones",
          [x[key] for x in s1[items]] == list(range(0, n, 2)) and [x[key] for x in s2[items]] == list(range(1, n, 2)))
    check("merged campaign.json has no shard key", "shard" not in merged)
    check("merged keys and order = unsharded", list(merged.keys()) == list(full.keys()),
          "%s vs %s" % (list(merged.keys()), list(full.keys())))
    for k in full:
        if k in (items,):
            continue
        check("merged %s = unsharded" % k, merged.get(k) == full[k], "%r vs %r" % (merged.get(k), full[k]))
    check("%d %s in the same order" % (n, items), [x[key] for x in merged[items]] == [x[key] for x in full[items]])
    for a, b in zip(full[items], merged[items]):
        sa, sb = strip(a), strip(b)
        diff = [k for k in set(sa) | set(sb) if sa.get(k) != sb.get(k)]
        if isinstance(sa.get("summary"), dict) and isinstance(sb.get("summary"), dict):
            diff += ["summary." + k for k in set(sa["summary"]) | set(sb["summary"])
                     if sa["summary"].get(k) != sb["summary"].get(k)]
        check("%s %d identical (%s)" % (key, a[key], a.get("outcome", "%.2f N s" % a.get("max_survived_impulse_ns", 0))),
              sa == sb, "differs at %s" % sorted(set(diff)))
    if kind == "obstacles":
        t = merged["totals"]
        check("totals: outcome counts cover every run (%s)" % t["outcomes"], sum(t["outcomes"].values()) == t["runs"] == n)
        check("every run classified", all(r["outcome"] in t["outcomes"] for r in merged["runs"]))
        for r in merged["runs"]:
            check("run %d: success == (outcome == success), obstacle_count = %d" % (r["index"], r["obstacle_count"]),
                  r["success"] == (r["outcome"] == "success") and r["obstacle_count"] == len(r["obstacles"]))
            logdir = r["summary"]["log"]["dir"]
            check("run %d: log.dir relocated into the merged directory" % r["index"],
                  os.path.realpath(logdir) == os.path.realpath(os.path.join(d["merged"], "runs", str(r["index"]))),
                  logdir)
        fa = sorted(os.listdir(os.path.join(d["full"], "failures"))) if os.path.isdir(os.path.join(d["full"], "failures")) else []
        fb = sorted(os.listdir(os.path.join(d["merged"], "failures"))) if os.path.isdir(os.path.join(d["merged"], "failures")) else []
        check("failures/ copied (%d files)" % len(fb), fa == fb and all(
            open(os.path.join(d["full"], "failures", x)).read() == open(os.path.join(d["merged"], "failures", x)).read()
            for x in fa))
        check("merged outcome.png drawn", os.path.isfile(os.path.join(d["merged"], "outcome.png")))
    else:
        check("merged push_map.png drawn", os.path.isfile(os.path.join(d["merged"], "push_map.png")))
    ra = sorted(os.listdir(os.path.join(d["full"], "runs")))
    rb = sorted(os.listdir(os.path.join(d["merged"], "runs")))
    check("runs/ copied (%d run directories, same names)" % len(rb), ra == rb, "%s vs %s" % (ra, rb))

    # Bad input: exit 2, the flag or field named.
    alien = os.path.join(out, "alien")
    shutil.copytree(d["s2"], alien)
    cj = os.path.join(alien, "campaign.json")
    text = open(cj).read()
    open(cj, "w").write(text.replace('"campaign_digest": "', '"campaign_digest": "0', 1))
    bad = [
        (["--campaign", camp, "--shard", "0/2", "--out", os.path.join(out, "x")], "--shard: expected K/N with 1 <= K <= N <= 1000, got '0/2'"),
        (["--campaign", camp, "--shard", "3/2", "--out", os.path.join(out, "x")], "got '3/2'"),
        (["--campaign", camp, "--shard", "1/1001", "--out", os.path.join(out, "x")], "got '1/1001'"),
        (["--campaign", camp, "--shard", "a/b", "--out", os.path.join(out, "x")], "got 'a/b'"),
        (["--campaign", camp, "--shard", "2", "--out", os.path.join(out, "x")], "got '2'"),
        (["--scenario", "stand", "--shard", "1/2"], "--shard needs --campaign"),
        (["--campaign-merge", d["s1"], "--out", os.path.join(out, "m1")], "missing %ss 1" % ("run" if kind == "obstacles" else "cell")),
        (["--campaign-merge", d["s1"], d["s1"], "--out", os.path.join(out, "m2")], "(overlapping shards)"),
        (["--campaign-merge", d["s1"], alien, "--out", os.path.join(out, "m3")], "campaign_digest"),
        (["--campaign-merge", d["s1"], os.path.join(out, "nothing"), "--out", os.path.join(out, "m4")], "missing or empty"),
        (["--campaign-merge", "--out", os.path.join(out, "m5")], "--campaign-merge: needs one or more shard directories"),
        (["--campaign-merge", d["s1"], d["s2"]], "--campaign-merge: needs --out DIR"),
        (["--campaign-merge", d["s1"], d["s2"], "--out", d["s1"]], "is one of the shard directories"),
        (["--campaign-merge", d["s1"], d["s2"], "--seed", "3", "--out", os.path.join(out, "m6")], "got '--seed'"),
    ]
    for args, want in bad:
        p = subprocess.run([sim] + args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, universal_newlines=True)
        msg = (p.stderr.strip().splitlines() or [""])[-1]
        check("exit 2 naming %r: %s" % (want, " ".join(a.replace(out, "OUT") for a in args)),
              p.returncode == 2 and want in p.stderr, "exit %d, stderr: %s" % (p.returncode, msg))
    print("check_campaign_shards: %s (%d failed checks)" % ("FAIL" if failures else "PASS", len(failures)))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
