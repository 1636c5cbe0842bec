#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""Runs strider-sim twice with the same seed and checks that log.csv is byte-identical and that summary.json is
identical apart from the wall-clock figures (WALL_CLOCK below: timing, the solves that took longer than the node
time or than the latency model, the log's directory and its compressed sizes, which hold the timing stream); then once with another seed when the
run has seeded noise, and checks that it differs.
usage: check_determinism.py STRIDER_SIM OUT_DIR SCENARIO DURATION [extra strider-sim args...]"""
import filecmp
import json
import os
import subprocess
import sys


def run(sim, out, scenario, duration, seed, extra):
    os.makedirs(out, exist_ok=True)
    cmd = [sim, "--scenario", scenario, "--out", out, "--duration", duration, "--seed", str(seed), "--quiet"] + extra
    print("running:", " ".join(cmd), flush=True)
    subprocess.run(cmd, check=False)
    s = json.load(open(os.path.join(out, "summary.json")))
    for path in WALL_CLOCK:
        node = s
        for k in path[:-1]:
            node = node.get(k, {})
        node.pop(path[-1], None)
    return s


WALL_CLOCK = [("timing",), ("mpc", "deadline_misses"), ("mpc", "latency_exceeded"), ("planner", "latency_exceeded"),
              ("log", "dir"), ("log", "bytes_written"), ("log", "bytes_on_disk"), ("log", "root_bytes")]


def main():
    sim, out, scenario, duration = sys.argv[1:5]
    extra = sys.argv[5:]
    a = run(sim, os.path.join(out, "a"), scenario, duration, 7, extra)
    b = run(sim, os.path.join(out, "b"), scenario, duration, 7, extra)
    ok = True
    if a != b:
        ok = False
        for k in a:
            if a[k] != b.get(k):
                print("FAILED: summary differs at %s: %r vs %r" % (k, a[k], b.get(k)))
    if not filecmp.cmp(os.path.join(out, "a", "log.csv"), os.path.join(out, "b", "log.csv"), shallow=False):
        ok = False
        print("FAILED: log.csv differs between two runs with the same seed")
    if "--imu-noise" in extra:
        c = run(sim, os.path.join(out, "c"), scenario, duration, 8, extra)
        if filecmp.cmp(os.path.join(out, "a", "log.csv"), os.path.join(out, "c", "log.csv"), shallow=False):
            ok = False
            print("FAILED: a different seed gave the same log (the seed is not used)")
    lines = sum(1 for _ in open(os.path.join(out, "a", "log.csv")))
    print("compared %d log lines; summaries %s" % (lines, "identical" if a == b else "differ"))
    sys.exit(0 if ok else 1)


if __name__ == "__main__":
    main()
