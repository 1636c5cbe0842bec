#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""[ops] The robot over LCM on real UDP multicast, in a network namespace of its own: strider-sim --realtime
--scenario stand --lcm-url URL --key-file KEY (the sim as the robot, the real RtLoop + LinkMailbox + LcmComms)
and strider-ctl as the operator. Checks: the robot stands with the key loaded; goal 1.5 0.3 0.5 -> it walks (base
x up by > 0.5 m) and stands (the goal walk is Controller::Command's straight-line interim: it walks to the point
along the heading toward it, so the goal yaw is not met and goal_reached stays false: strider-ctl exits 1 "stopped
before the goal"); stop mid-walk -> stands short of the goal; the commanding ctl killed mid-walk (heartbeat loss)
-> stands; a forged (other key), a replayed and two malformed commands -> counted per reason, no effect;
obstacles published over LCM reach the controller and go stale when perception falls silent, an out-of-range
and a malformed obstacle message are counted; estop -> damping; rt_heap_allocations == 0 in the summary.

Exit 0 pass, 1 fail, 77 skipped (no network namespace).
usage: check_ops_udpm.py --sim SIM --ctl CTL --inject INJECT --work DIR"""
import argparse
import json
import os
import re
import signal
import subprocess
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "support"))
from udpm_netns import FAILS, URL, check, loopback_multicast, pos, run, run_in_netns  # noqa: E402
class Ctl:
    def __init__(self, exe, key):
        self.exe, self.key = exe, key

    def cmd(self, *words, key=True, extra=()):
        a = [self.exe, *words, "--lcm-url", URL, *extra]
        return a + (["--key", self.key] if key else [])

    def run(self, *words, timeout=60, **kw):
        return run(self.cmd(*words, **kw), timeout)

    def status(self):
        rc, out, _ = self.run("status", key=False)
        return out.strip() if rc == 0 else ""

    def wait_mode(self, mode, limit_s):
        t0, line = time.monotonic(), ""
        while time.monotonic() - t0 < limit_s:
            line = self.status()
            if line.startswith("mode=" + mode + " "):
                return line
        return line


def inside(a):
    skipped = loopback_multicast("ops_udpm")
    if skipped is not None:
        return skipped
    os.makedirs(a.work, exist_ok=True)
    key, other, out = (os.path.join(a.work, n) for n in ("robot.key", "other.key", "run"))
    for f in (key, other):
        if os.path.exists(f):
            os.remove(f)
    ctl = Ctl(a.ctl, key)
    check(run([a.ctl, "keygen", key])[0] == 0 and run([a.ctl, "keygen", other])[0] == 0, "keygen: two keys")
    t_start = time.monotonic()
    robot = subprocess.Popen([a.sim, "--realtime", "--scenario", "stand", "--duration", "80", "--out", out,
                              "--quiet", "--no-csv", "--lcm-url", URL, "--key-file", key],
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        line = ctl.wait_mode("stand", 20)
        check(line.startswith("mode=stand") and "key=yes" in line, "the robot stands, key loaded: " + line)
        x0 = pos(line)[0]
        rate = re.search(r" link=(\d+)Hz", line)
        check(rate is not None and int(rate.group(1)) >= 100, "telemetry >= 100 Hz over UDP multicast: %s" %
              (rate.group(0).strip() if rate else "no link rate"))

        rc, o, err = ctl.run("goal", "1.5", "0.3", "0.5", extra=("--goal-timeout", "30"), timeout=45)
        line = ctl.status()
        x1 = pos(line)[0]
        check(line.startswith("mode=stand") and x1 - x0 > 0.5,
              "goal 1.5 0.3 0.5: walked x %.3f -> %.3f and stands (ctl exit %d: %s)" %
              (x0, x1, rc, (err.strip() or o.strip().splitlines()[-1])[:100]))

        walk = subprocess.Popen(ctl.cmd("goal", "%.2f" % (x1 + 2.0), "%.2f" % pos(line)[1], "0",
                                        extra=("--goal-timeout", "30")),
                                stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
        check(ctl.wait_mode("walk", 10).startswith("mode=walk"), "walking 2 m further")
        time.sleep(1.0)
        rc, o, _ = ctl.run("stop")
        _, werr = walk.communicate(timeout=30)
        line = ctl.status()
        x2 = pos(line)[0]
        check(rc == 0 and line.startswith("mode=stand") and x2 < x1 + 1.9,
              "stop mid-walk: stands at x %.3f, short of %.3f (goal ctl: %s)" % (x2, x1 + 2.0, werr.strip()[:80]))

        walk = subprocess.Popen(ctl.cmd("goal", "%.2f" % (x2 + 2.0), "%.2f" % pos(line)[1], "0"),
                                stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        check(ctl.wait_mode("walk", 10).startswith("mode=walk"), "walking again")
        time.sleep(0.5)
        walk.kill()
        walk.wait()
        t_kill = time.monotonic()
        line = ctl.wait_mode("stand", 8)
        check(line.startswith("mode=stand") and pos(line)[0] < x2 + 1.9,
              "heartbeat lost (ctl killed) -> stands %.1f s later: %s" % (time.monotonic() - t_kill, line[:60]))

        before = pos(ctl.status())
        rc, _, err = run(ctl.cmd("goal", "3", "0", "0", key=False) + ["--key", other])
        check(rc == 1 and "bad_mac" in err, "forged (other key): " + err.strip()[:80])
        for what in ("replay", "malformed"):
            check(run([a.inject, "--lcm-url", URL, "--key", key, "--what", what])[0] == 0, "injected " + what)
        t0, line = time.monotonic(), ""
        while time.monotonic() - t0 < 5:
            line = ctl.status()
            if "replayed=1" in line and "malformed=2" in line and "bad_mac=1" in line:
                break
        check("bad_mac=1" in line and "replayed=1" in line and "malformed=2" in line,
              "counted per reason in telemetry: " + line)
        after = pos(line)
        check(line.startswith("mode=stand") and abs(after[0] - before[0]) < 0.02, "no effect: still standing")

        # Perception over LCM (the sim as the robot: STRIDER_OBSTACLES replaces the world's truth): a few signed
        # sets reach the controller, an out-of-range and a malformed one are counted and not taken, and with
        # perception silent the set goes stale (standing: reported, nothing to stop).
        check(run([a.inject, "--lcm-url", URL, "--key", key, "--what", "obstacles", "--obstacle", "%.2f,%.2f,0.1" %
                   (after[0] + 1.0, after[1] + 1.5), "--rate", "20", "--duration", "0.3"])[0] == 0,
              "perception published 0.3 s of obstacles")
        check(run([a.inject, "--lcm-url", URL, "--key", key, "--what", "bad_obstacles"])[0] == 0,
              "injected an out-of-range and a malformed obstacle message")
        t0 = time.monotonic()
        while time.monotonic() - t0 < 5:
            line = ctl.status()
            if "obstacles=1/stale" in line and "obstacles_rejected: malformed=1 out_of_range=1" in line:
                break
        check("obstacles=1/stale" in line and "obstacles_rejected: malformed=1 out_of_range=1" in line,
              "obstacles taken, then stale; bad ones counted: " + line[line.find("obstacles="):])

        rc, o, _ = ctl.run("estop")
        check(rc == 0 and "mode=damping" in o and "estop" in o, "estop -> damping: " + o.strip()[:90])
    finally:
        robot.send_signal(signal.SIGTERM)
        _, serr = robot.communicate(timeout=60)
    elapsed = time.monotonic() - t_start
    try:
        s = json.load(open(os.path.join(out, "summary.json")))
    except (OSError, ValueError) as e:
        check(False, "summary.json: %s (%s)" % (e, serr[-300:]))
        return 1
    op = s.get("operator", {})
    print("robot summary: rt_heap_allocations=%s overruns=%s operator=%s" %
          (s["rt_heap_allocations"], s.get("overruns"), json.dumps(op)))
    check(s["rt_heap_allocations"] == 0, "rt_heap_allocations == 0 over the commanded walks")
    check(op.get("estops") == 1 and op.get("heartbeat_losses") == 1, "one e-stop, one heartbeat loss")
    rej = op.get("commands_rejected", {})
    check(rej.get("bad_mac") == 1 and rej.get("replayed") == 1 and rej.get("malformed") == 2,
          "robot counters: bad_mac 1, replayed 1, malformed 2")
    ob = op.get("obstacles", {})
    check(ob.get("source") == "lcm" and ob.get("accepted", 0) >= 3 and ob.get("went_stale") == 1 and
          ob.get("walks_stopped_stale") == 0 and ob.get("rejected", {}).get("out_of_range") == 1,
          "robot obstacle counters: accepted, stale once (no walk to stop), out_of_range 1")
    check(elapsed <= 90.0, "robot run %.1f s (<= 90)" % elapsed)
    print("ops_udpm: %d checks failed" % len(FAILS) if FAILS else "ops_udpm: all checks passed")
    return 1 if FAILS else 0


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    for f in ("--sim", "--ctl", "--inject", "--work"):
        p.add_argument(f, required=True)
    p.add_argument("--inside", action="store_true", help=argparse.SUPPRESS)
    a = p.parse_args()
    if a.inside:
        return inside(a)
    return run_in_netns("ops_udpm", __file__, sys.argv[1:])


if __name__ == "__main__":
    sys.exit(main())
