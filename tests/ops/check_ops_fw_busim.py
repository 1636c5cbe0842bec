#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""[ops] The robot image end to end: strider-fw against strider-busim (one socketpair(AF_UNIX, SOCK_SEQPACKET) per
CAN bus, the same frames as AF_CAN), its operator link over LCM on real UDP multicast in a network namespace of its
own, strider-ctl as the operator and ops_inject as perception (signed obstacles_t on STRIDER_OBSTACLES).

Checks: the robot stands with the key loaded; obstacles published over LCM reach the controller (telemetry
obstacles=1/fresh) and its footstep planner (summary planner.solves > 0: the planner runs only while walking with
obstacles); goal X Y 0 -> it walks there and stands (ctl: reached, estimated base within 0.05 m), then a second goal
to the side and turned in the same session, and strider-busim's ground truth moved the same way; an out-of-range and a malformed obstacle message are counted per reason and not
taken; stop mid-walk -> stands at the next double stance, short of the goal; perception silent mid-walk -> the
obstacles go stale and the walk stops (walks_stopped_stale 1); rt_heap_allocations == 0 over it all.

Exit 0 pass, 1 fail, 77 skipped (no network namespace).
usage: check_ops_fw_busim.py --fw FW --busim BUSIM --ctl CTL --inject INJECT --work DIR"""
import argparse
import json
import os
import re
import shutil
import signal
import socket
import subprocess
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "support"))
from udpm_netns import FAILS, URL, check, loopback_multicast, pos, run, run_in_netns  # noqa: E402

NUM_BUSES = 5  # firmware/params/can_topology.yaml
def obstacle_rejects(line):
    """The obstacles_rejected: part of a status line as {reason: count}."""
    tail = line.split("obstacles_rejected:", 1)[1] if "obstacles_rejected:" in line else ""
    return {k: int(v) for k, v in re.findall(r"(\w+)=(\d+)", tail)}


class Ctl:
    def __init__(self, exe, key):
        self.exe, self.key = exe, key

    def cmd(self, *words, extra=()):
        return [self.exe, *words, "--lcm-url", URL, *extra, "--key", self.key]

    def status(self):
        rc, out, _ = run([self.exe, "status", "--lcm-url", URL])
        return out.strip() if rc == 0 else ""

    def wait(self, pred, limit_s):
        """Polls status until pred(line) (each poll is one telemetry round trip); the last line."""
        t0, line = time.monotonic(), ""
        while time.monotonic() - t0 < limit_s:
            line = self.status()
            if line and pred(line):
                return line
        return line


class Robot:
    """One session: strider-busim and strider-fw joined by one socketpair per bus, the fw's link on URL."""

    def __init__(self, a, key, name):
        self.a, self.out = a, os.path.join(a.work, name)
        pairs = [socket.socketpair(socket.AF_UNIX, socket.SOCK_SEQPACKET) for _ in range(NUM_BUSES)]
        fw_fds = [p.fileno() for p, _ in pairs]
        bs_fds = [p.fileno() for _, p in pairs]
        self.busim = subprocess.Popen([a.busim, "--transport", "socketpair-fd", "--bus-fds",
                                       ",".join(map(str, bs_fds)), "--idle-exit", "5", "--quiet"],
                                      pass_fds=bs_fds, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        self.fw = subprocess.Popen([a.fw, "--transport", "socketpair-fd", "--bus-fds", ",".join(map(str, fw_fds)),
                                    # a 3 s reply wait, as check_fw_busim.py (BUS_WAIT_MS) explains
                                    "--pace", "bus", "--bus-wait-ms", "3000",
                                    "--initial-damping-s", "0.002", "--scenario", "stand",
                                    "--until-stopped", "--out", self.out, "--quiet", "--lcm-url", URL,
                                    "--key-file", key],
                                   pass_fds=fw_fds, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        for p in pairs:  # the children hold their ends
            p[0].close()
            p[1].close()
        self.summary, self.busim_result = {}, {}

    def finish(self, name):
        """SIGTERM (the firmware damps and disables the drivers, writes summary.json); checks what every session
        must show: rc 0 standing, no RT allocation."""
        self.fw.send_signal(signal.SIGTERM)
        fout, ferr = self.fw.communicate(timeout=60)
        bout, _ = self.busim.communicate(timeout=30)
        self.busim_result = dict(t.split("=", 1) for t in bout.split() if "=" in t)
        try:
            self.summary = json.load(open(os.path.join(self.out, "latest", "summary.json")))
        except (OSError, ValueError) as e:
            check(False, "%s: summary.json: %s (%s)" % (name, e, ferr[-300:]))
            return
        s = self.summary
        print("%s: robot summary: rt_heap_allocations=%s overruns=%s planner solves=%s operator=%s" %
              (name, s["rt_heap_allocations"], s.get("overruns"), s.get("planner", {}).get("solves"),
               json.dumps(s.get("operator", {}))))
        check(s["rt_heap_allocations"] == 0, "%s: rt_heap_allocations == 0 over the commanded walk" % name)
        check(s.get("rc") == 0 and s.get("mode_final") == "stand",
              "%s: no fault, standing at the end (rc %s, %s; %s)" % (name, s.get("rc"), s.get("mode_final"),
                                                                   ferr.strip()[-120:]))

    def moved_x(self):
        try:
            return float(self.busim_result.get("moved_x", "nan"))
        except ValueError:
            return float("nan")


def perception_on(a, key, x, y):
    """ops_inject as perception: a 0.1 m cylinder at (x, y), 20 signed sets/s."""
    return subprocess.Popen([a.inject, "--lcm-url", URL, "--key", key, "--what", "obstacles", "--obstacle",
                             "%.2f,%.2f,0.1" % (x, y), "--rate", "20", "--duration", "120"],
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)


def stands(ctl, name):
    line = ctl.wait(lambda s: s.startswith("mode=stand "), 20)
    check(line.startswith("mode=stand") and "key=yes" in line, "%s: the robot stands, key loaded: %s" % (name, line[:70]))
    return pos(line)


def walk_away(ctl, x, y, what):
    """strider-ctl goal 1.5 m ahead, in the background; returns it once the base has moved 0.15 m (mid-walk)."""
    walk = subprocess.Popen(ctl.cmd("goal", "%.3f" % (x + 1.5), "%.3f" % y, "0", extra=("--goal-timeout", "30")),
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    line = ctl.wait(lambda s: s.startswith("mode=walk") and pos(s)[0] > x + 0.15, 15)
    check(line.startswith("mode=walk"), "%s: walking toward x %.2f: %s" % (what, x + 1.5, line[:60]))
    return walk


def inside(a):
    skipped = loopback_multicast("ops_fw_busim")
    if skipped is not None:
        return skipped
    shutil.rmtree(a.work, ignore_errors=True)
    os.makedirs(a.work)
    key = os.path.join(a.work, "robot.key")
    ctl = Ctl(a.ctl, key)
    check(run([a.ctl, "keygen", key])[0] == 0, "keygen")
    t_start = time.monotonic()
    # goal, stop and stale each get a fresh robot; the goal session walks twice (a second operator walk after the
    # first one ended fell in strider-fw + strider-busim before goal walks started from the measured stance).

    # 1. goal, with perception publishing far to the side (the planner runs on it and leaves the steps alone),
    #    and bad obstacle messages counted, not taken.
    robot, perception = Robot(a, key, "goal"), None
    try:
        x0, y0, _ = stands(ctl, "goal")
        perception = perception_on(a, key, x0 + 0.4, y0 + 1.5)
        line = ctl.wait(lambda s: "obstacles=1/fresh" in s, 5)
        check("obstacles=1/fresh" in line, "obstacles over LCM reach the controller: " + line[line.find("obstacles="):])
        gx, gy = x0 + 0.8, y0
        t_goal = time.monotonic()
        rc, o, err = run(ctl.cmd("goal", "%.3f" % gx, "%.3f" % gy, "0", extra=("--goal-timeout", "30")), 45)
        line = ctl.status()
        x1, y1, _ = pos(line)
        # ctl exits 0 when goal_reached: the estimated base within 5 cm / 0.1 rad, standing.
        check(rc == 0 and line.startswith("mode=stand") and abs(x1 - gx) < 0.05 and abs(y1 - gy) < 0.05,
              "goal (%.2f, %.2f, 0): stands at (%.3f, %.3f) after %.1f s (ctl exit %d: %s)" %
              (gx, gy, x1, y1, time.monotonic() - t_goal, rc, (err.strip() or "reached")[:70]))
        # A second goal in the same session, to the side and turned: the sequence starts from the stance it ended in.
        g2 = (gx + 0.2, gy + 0.3, 0.5)
        rc, o, err = run(ctl.cmd("goal", "%.3f" % g2[0], "%.3f" % g2[1], "%.3f" % g2[2],
                                 extra=("--goal-timeout", "30")), 45)
        line = ctl.status()
        x2, y2, _ = pos(line)
        check(rc == 0 and line.startswith("mode=stand") and abs(x2 - g2[0]) < 0.05 and abs(y2 - g2[1]) < 0.05,
              "second goal (%.2f, %.2f, %.2f): stands at (%.3f, %.3f) (ctl exit %d: %s)" %
              (g2[0], g2[1], g2[2], x2, y2, rc, (err.strip() or "reached")[:70]))
        x1, y1 = x2, y2
        check(run([a.inject, "--lcm-url", URL, "--key", key, "--what", "bad_obstacles"])[0] == 0,
              "injected an out-of-range and a malformed obstacle message")
        line = ctl.wait(lambda s: obstacle_rejects(s).get("out_of_range") == 1 and
                        obstacle_rejects(s).get("malformed") == 1, 5)
        rej = obstacle_rejects(line)
        check(rej == {"malformed": 1, "out_of_range": 1} and "obstacles=1/fresh" in line,
              "obstacle rejects counted per reason in telemetry, the held set untouched: %s" % rej)
    finally:
        if perception is not None:
            perception.kill()
        robot.finish("goal")
    s = robot.summary
    ob = s.get("operator", {}).get("obstacles", {})
    check(s.get("planner", {}).get("solves", 0) > 0, "the footstep planner ran on the LCM obstacles (%s solves)" %
          s.get("planner", {}).get("solves"))
    check(ob.get("source") == "lcm" and ob.get("accepted", 0) >= 20, "obstacle sets accepted: %s" % ob.get("accepted"))
    check(ob.get("rejected", {}).get("out_of_range") == 1 and ob.get("rejected", {}).get("malformed") == 1,
          "robot counters: obstacles rejected out_of_range 1, malformed 1")
    check(abs(robot.moved_x() - (x1 - x0)) < 0.1, "strider-busim's ground truth moved x %.3f, the estimate %.3f" %
          (robot.moved_x(), x1 - x0))

    # 2. stop mid-walk: stands at the next double stance, short of the goal.
    robot = Robot(a, key, "stop")
    try:
        x0, y0, _ = stands(ctl, "stop")
        walk = walk_away(ctl, x0, y0, "stop")
        rc, o, _ = run(ctl.cmd("stop"), 30)
        _, werr = walk.communicate(timeout=30)
        line = ctl.status()
        x2 = pos(line)[0]
        check(rc == 0 and line.startswith("mode=stand") and x2 < x0 + 1.2,
              "stop mid-walk: ctl exit %d, stands at x %.3f, short of %.3f (goal ctl: %s)" %
              (rc, x2, x0 + 1.5, werr.strip()[:70]))
    finally:
        robot.finish("stop")
    check(robot.summary.get("planner", {}).get("solves") == 0,
          "stop: without perception the planner never ran (%s solves): the goal walk's came from the LCM obstacles" %
          robot.summary.get("planner", {}).get("solves"))

    # 3. perception falls silent mid-walk: the obstacles go stale after 0.5 s and the walk stops.
    robot, perception = Robot(a, key, "stale"), None
    try:
        x0, y0, _ = stands(ctl, "stale")
        perception = perception_on(a, key, x0 + 0.4, y0 + 1.5)
        check("obstacles=1/fresh" in ctl.wait(lambda s: "obstacles=1/fresh" in s, 5), "stale: obstacles fresh")
        walk = walk_away(ctl, x0, y0, "stale")
        perception.kill()
        perception.wait()
        line = ctl.wait(lambda s: "obstacles=1/stale" in s, 5)
        check("obstacles=1/stale" in line, "perception silent: obstacles reported stale")
        rc = walk.wait(timeout=30)
        werr = walk.stderr.read()
        line = ctl.wait(lambda s: s.startswith("mode=stand"), 10)
        x3 = pos(line)[0]
        check(rc == 1 and line.startswith("mode=stand") and x3 < x0 + 1.2,
              "stale obstacles stop the walk: stands at x %.3f, short of %.3f (goal ctl exit %d: %s)" %
              (x3, x0 + 1.5, rc, werr.strip()[:70]))
    finally:
        if perception is not None and perception.poll() is None:
            perception.kill()
        robot.finish("stale")
    ob = robot.summary.get("operator", {}).get("obstacles", {})
    check(ob.get("walks_stopped_stale") == 1 and ob.get("freshness_final") == "stale",
          "one walk stopped on stale obstacles (%s)" % json.dumps(ob)[:160])

    elapsed = time.monotonic() - t_start
    check(elapsed <= 60.0, "three sessions in %.1f s (<= 60)" % elapsed)
    print("ops_fw_busim: %d checks failed" % len(FAILS) if FAILS else "ops_fw_busim: all checks passed")
    return 1 if FAILS else 0


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    for f in ("--fw", "--busim", "--ctl", "--inject", "--work"):
        p.add_argument(f, required=True)
    p.add_argument("--inside", action="store_true", help=argparse.SUPPRESS)
    a = p.parse_args()
    if a.inside:
        return inside(a)
    return run_in_netns("ops_fw_busim", __file__, sys.argv[1:])


if __name__ == "__main__":
    sys.exit(main())
