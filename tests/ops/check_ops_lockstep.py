#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""[ops] The RT loop's operator rules in lockstep: strider-sim plays tests/ops/ops_commands.yaml (a scenario
commands: list through hal::ScriptedOperatorLink) twice and checks
  - the goal command makes the standing robot walk (WALK entered in the tick that takes it, the controller's
    verdict "applied"), toward the goal; WalkStatus reports it reached (goal_reached event) and the robot stands;
  - a stop mid-walk -> STOPPING at once, STAND after the next double stance (the last touchdown + the settle);
  - a lost heartbeat during a walk -> heartbeat_lost event 0.5 s (+ one tick) after the last heartbeat, then stand;
  - the e-stop -> damping in the tick that takes it (log.csv mode column, the events);
  - 0 RT allocations; the two runs identical (log.csv, operator_events.csv, summary.json but wall-clock fields).
usage: check_ops_lockstep.py STRIDER_SIM SCENARIO OUT_DIR"""
import csv
import json
import math
import os
import subprocess
import sys

FAILS = []
# event kinds / modes (control/core/messages/operator.hpp)
MODE_CHANGE, FAULT, APPLIED, REJECTED, HB_LOST, GOAL_REACHED = 1, 2, 9, 4, 5, 7
DAMPING, STAND, WALK, STOPPING = 1, 2, 3, 4


def check(ok, what):
    print(("ok   " if ok else "FAIL ") + what, flush=True)
    if not ok:
        FAILS.append(what)


def run(sim, scenario, out):
    os.makedirs(out, exist_ok=True)
    r = subprocess.run([sim, "--scenario", scenario, "--out", out, "--quiet"], capture_output=True, text=True)
    return r.returncode, r.stderr


def events(out):
    with open(os.path.join(out, "operator_events.csv")) as f:
        return [{k: float(v) for k, v in row.items()} for row in csv.DictReader(f)]


def modes(out):
    """cycle -> (t, firmware mode, est_x, est_y) of log.csv"""
    m = {}
    with open(os.path.join(out, "log.csv")) as f:
        for row in csv.DictReader(f):
            m[int(row["cycle"])] = (float(row["t"]), int(row["mode"]), float(row["est_x"]), float(row["est_y"]))
    return m


def strip_wall(d):
    if isinstance(d, dict):
        return {k: strip_wall(v) for k, v in d.items()
                if k not in ("timing", "log", "latency_exceeded", "deadline_misses") and not k.endswith("_us") and not k.endswith("_ms")}
    return d


def first(ev, kind, code=None, after=-1.0):
    for e in ev:
        if e["kind"] == kind and (code is None or e["code"] == code) and e["t"] > after:
            return e
    return None


def main():
    sim, scenario, out = sys.argv[1:4]
    a, b = os.path.join(out, "a"), os.path.join(out, "b")
    rc, err = run(sim, scenario, a)
    check(rc == 1 and "fault estop" in err, "the run ends in the e-stop's damping (exit 1): " + err.strip()[-90:])
    s = json.load(open(os.path.join(a, "summary.json")))
    op = s["operator"]
    print("operator:", json.dumps(op))
    check(s["rt_heap_allocations"] == 0, "rt_heap_allocations == 0")
    check(op["refused"] == 0 and op["applied"] == 5, "5 commands applied, none refused")
    ev, log = events(a), modes(a)

    # Goal walk from standing.
    goal = first(ev, APPLIED, 1)
    check(goal is not None and abs(goal["t"] - 2.001) < 1e-6, "goal applied in the tick after its arrival")
    c = int(goal["cycle"])
    check(log[c][1] == 3 and log[c - 2][1] == 2, "standing before the goal, WALK in the tick that applied it")
    reached = first(ev, GOAL_REACHED)
    check(reached is not None and reached["value"] <= 0.05 and reached["t"] < 9.0,
          "WalkStatus: goal reached (%.4f m from it at t=%.2f)" % (reached["value"], reached["t"]) if reached
          else "goal reached event")
    x, y = log[int(reached["cycle"])][2:4] if reached else (0, 0)
    check(abs(x - 1.0) < 0.05 and abs(y - 0.2) < 0.05, "the base at the goal (%.3f, %.3f)" % (x, y))
    stand = first(ev, MODE_CHANGE, STAND, after=reached["t"] if reached else 0)
    check(stand is not None and stand["t"] < 9.0, "stands after the goal walk")

    # Stop mid-walk (a velocity walk from 9 s, stop at 11 s).
    stop = first(ev, APPLIED, 3)
    check(stop is not None and abs(stop["t"] - 11.0) < 1e-6, "stop applied at 11 s")
    stopping = first(ev, MODE_CHANGE, STOPPING, after=10.0)
    check(stopping is not None and stopping["t"] == stop["t"], "STOPPING in the tick of the stop")
    st2 = first(ev, MODE_CHANGE, STAND, after=11.0)
    # the step under way ends within one step (0.75 s), then 0.5 s settle in double stance
    check(st2 is not None and st2["t"] - 11.0 <= 0.75 + 0.5 + 0.01, "stands %.3f s after the stop" %
          ((st2["t"] - 11.0) if st2 else -1))

    # Heartbeat lost at 15 s during the walk from 14 s: last heartbeat at 14.9 s (every 0.1 s).
    hb = first(ev, HB_LOST)
    check(hb is not None and 15.4 < hb["t"] <= 15.402, "heartbeat_lost at %.3f s (age %.3f s)" %
          ((hb["t"], hb["value"]) if hb else (-1, -1)))
    st3 = first(ev, MODE_CHANGE, STAND, after=15.0)
    check(st3 is not None and st3["t"] < 19.0, "stands after the heartbeat loss")

    # E-stop at 21 s: damping in the tick that takes it.
    es = first(ev, APPLIED, 5)
    damp = first(ev, MODE_CHANGE, DAMPING, after=20.0)
    check(es is not None and damp is not None and es["cycle"] == damp["cycle"] == 21000,
          "e-stop -> damping in the same tick (cycle 21000)")
    check(log[21000][1] == 1 and log[20999][1] == 2, "log.csv mode column: stand at 20999, damping at 21000")

    # Determinism.
    run(sim, scenario, b)
    for f in ("log.csv", "operator_events.csv", "footsteps.csv"):
        check(open(os.path.join(a, f)).read() == open(os.path.join(b, f)).read(), "two runs: identical " + f)
    sb = json.load(open(os.path.join(b, "summary.json")))
    check(strip_wall(s) == strip_wall(sb), "two runs: identical summary.json (but wall-clock fields)")
    print("check_ops_lockstep: %s" % ("PASS" if not FAILS else "FAIL (%d)" % len(FAILS)))
    return 1 if FAILS else 0


if __name__ == "__main__":
    sys.exit(main())
