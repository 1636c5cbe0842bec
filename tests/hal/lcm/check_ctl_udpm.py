#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""strider-ctl end to end over real UDP multicast on loopback, in a network namespace of its own.

The robot side is ops_fake_robot (the real LinkMailbox + LcmComms behind a toy base); the checks:
status; bad arguments (exit 2, naming the argument and its range); nothing answering (exit 1); goal 1.5 0.3 0.5
walks there and stands; stop mid-walk stands before the goal; heartbeat loss (the goal process killed) stops the
walk; estop -> damping, a walk refused by the mode, stand recovers; a forged command (other key), a replayed one,
malformed, stale and out-of-range ones are rejected, counted per reason in telemetry, and never taken; a recorded
session replayed later is refused (stale); telemetry arrives at >= 100 Hz; vel walks and stops.

Exit 0 pass, 1 fail, 77 skipped (no network namespace could be made: unshare -n needs root or user namespaces).
"""
import argparse
import json
import os
import signal
import struct
import subprocess
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "../..", "support"))
from udpm_netns import FAILS, URL, check, loopback_multicast, run_in_netns  # noqa: E402


def run(args, timeout=30):
    r = subprocess.run(args, capture_output=True, text=True, timeout=timeout)
    return r.returncode, r.stdout, r.stderr


class Ctl:
    def __init__(self, exe, key):
        self.exe, self.key = exe, key

    def cmd(self, *words, key=True, extra=()):
        a = [self.exe, *words, "--lcm-url", URL, *extra]
        if key:
            a += ["--key", self.key]
        return a

    def run(self, *words, **kw):
        timeout = kw.pop("timeout", 30)
        return run(self.cmd(*words, **kw), timeout)

    def status(self):
        rc, out, _ = self.run("status", key=False)
        return out.strip() if rc == 0 else ""

    def wait_mode(self, mode, limit_s):
        """Polls status until the mode shows (a condition, bounded), returns the last status line."""
        t0 = time.monotonic()
        line = ""
        while time.monotonic() - t0 < limit_s:
            line = self.status()
            if line.startswith("mode=" + mode + " "):
                return line
        return line


def read_lcm_log(path):
    """(timestamp_us, channel) of every event of an LCM log file."""
    out = []
    with open(path, "rb") as f:
        data = f.read()
    i = 0
    while i + 28 <= len(data):
        sync, _, ts, clen, dlen = struct.unpack(">IqqII", data[i:i + 28])
        if sync != 0xEDA1DA01:
            raise ValueError("bad LCM log sync at %d" % i)
        ch = data[i + 28:i + 28 + clen].decode()
        out.append((ts, ch))
        i += 28 + clen + dlen
    return out


def inside(a):
    skipped = loopback_multicast("ctl_udpm")
    if skipped is not None:
        return skipped
    os.makedirs(a.work, exist_ok=True)
    key, other = os.path.join(a.work, "robot.key"), os.path.join(a.work, "other.key")
    cmds, session = os.path.join(a.work, "commands.jsonl"), os.path.join(a.work, "session.lcm")
    rate_log = os.path.join(a.work, "rate.lcm")
    for f in (key, other, cmds, session, rate_log):
        if os.path.exists(f):
            os.remove(f)
    ctl = Ctl(a.ctl, key)
    check(run([a.ctl, "keygen", key])[0] == 0 and run([a.ctl, "keygen", other])[0] == 0, "keygen writes two keys")
    rc, _, err = run([a.ctl, "keygen", key])
    check(rc == 2 and "never overwritten" in err, "keygen refuses to overwrite a key (exit 2)")

    robot = subprocess.Popen([a.robot, "--lcm-url", URL, "--key", key, "--record", cmds, "--duration", "200"],
                             stdout=subprocess.PIPE, text=True)
    try:
        line = ctl.wait_mode("stand", 10)
        check(line.startswith("mode=stand") and "key=yes" in line, "status: the robot stands, key loaded: " + line)

        # Bad arguments: exit 2, naming the argument and its range.
        for words, needle in ((("goal", "1", "2"), "needs X Y YAW"),
                              (("goal", "50", "0", "0"), "X must be a number in [-20, 20] m (got '50')"),
                              (("goal", "0", "0", "4"), "YAW must be a number in [-3.14159, 3.14159] rad"),
                              (("vel", "1", "0", "0"), "VX must be a number in [-0.4, 0.4] m/s"),
                              (("jump",), "unknown command 'jump'")):
            rc, _, err = ctl.run(*words)
            check(rc == 2 and needle in err, "exit 2 for %s: %s" % (" ".join(words), err.strip()))
        rc, _, err = ctl.run("goal", "1", "0", "0", key=False)
        check(rc == 2 and "--key FILE is required" in err, "exit 2 for a command without --key")
        rc, _, err = run([a.ctl, "status", "--lcm-url", "udpm://239.255.76.68:7668?ttl=0", "--timeout", "0.5"])
        check(rc == 1 and "no telemetry from the robot within 0.5 s" in err, "exit 1 when nothing answers: " +
              err.strip()[:80])

        # Telemetry rate: one second of the bus.
        rc, _, _ = ctl.run("record", rate_log, key=False, extra=("--duration", "1", "--channels", "STRIDER_STATE"))
        ts = [t for t, ch in read_lcm_log(rate_log) if ch == "STRIDER_STATE"] if rc == 0 else []
        rate = (len(ts) - 1) / ((ts[-1] - ts[0]) * 1e-6) if len(ts) > 2 else 0.0
        check(rate >= 100.0, "telemetry at %.0f Hz over UDP (>= 100)" % rate)

        # Goal: walks there and stands.
        rc, out, err = ctl.run("goal", "1.5", "0.3", "0.5", timeout=60)
        last = out.strip().splitlines()[-1] if out.strip() else ""
        check(rc == 0 and "mode=stand" in last and "reached" in last, "goal 1.5 0.3 0.5 reached: " + last + err)

        # Stop mid-walk (recording the commands for the replay below).
        rec = subprocess.Popen(ctl.cmd("record", session, key=False,
                                       extra=("--duration", "3", "--channels", "STRIDER_COMMAND")),
                               stdout=subprocess.DEVNULL)
        walk = subprocess.Popen(ctl.cmd("goal", "3", "0", "0"), stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                                text=True)
        check(ctl.wait_mode("walk", 10).startswith("mode=walk"), "walking toward (3, 0)")
        rc, out, err = ctl.run("stop")
        _, walk_err = walk.communicate(timeout=30)
        line = ctl.status()
        check(rc == 0 and walk.returncode == 1 and "stopped before the goal" in walk_err,
              "stop mid-walk: stop exit 0, goal exit 1 (%s)" % walk_err.strip())
        check(line.startswith("mode=stand") and "reached" not in line, "standing short of the goal: " + line)
        rec.wait(timeout=30)

        # Heartbeat loss: the commanding process dies mid-walk.
        walk = subprocess.Popen(ctl.cmd("goal", "-1", "0", "0"), stdout=subprocess.DEVNULL,
                                stderr=subprocess.DEVNULL)
        check(ctl.wait_mode("walk", 10).startswith("mode=walk"), "walking toward (-1, 0)")
        walk.kill()
        walk.wait()
        line = ctl.wait_mode("stand", 5)
        check(line.startswith("mode=stand"), "heartbeat lost -> stand: " + line)

        # E-stop mid-walk; a walk refused in damping; stand recovers.
        walk = subprocess.Popen(ctl.cmd("goal", "2", "2", "0"), stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                                text=True)
        check(ctl.wait_mode("walk", 10).startswith("mode=walk"), "walking toward (2, 2)")
        rc, out, _ = ctl.run("estop")
        _, walk_err = walk.communicate(timeout=30)
        check(rc == 0 and "mode=damping" in out and "faults=estop" in out, "estop -> damping: " + out.strip())
        check(walk.returncode == 1 and "damping" in walk_err, "the walking ctl saw it: " + walk_err.strip())
        rc, _, err = ctl.run("goal", "1", "0", "0")
        check(rc == 1 and "rejected_by_mode" in err, "goal refused in damping: " + err.strip())
        rc, out, _ = ctl.run("stand")
        check(rc == 0 and out.startswith("mode=stand"), "stand after the e-stop: " + out.strip())

        # Forged, replayed, malformed, stale, out-of-range: rejected, counted, no effect.
        rc, _, err = run(ctl.cmd("stand", key=False) + ["--key", other])
        check(rc == 1 and "bad_mac" in err, "forged (other key): " + err.strip())
        for what in ("replay", "malformed", "stale", "out_of_range"):
            check(run([a.inject, "--lcm-url", URL, "--key", key, "--what", what])[0] == 0, "injected " + what)
        # The session recorded above, replayed now: every command in it is older than the window.
        n_recorded = len(read_lcm_log(session))
        rc, out, _ = ctl.run("replay", session, key=False, extra=("--speed", "10"))
        check(rc == 0 and n_recorded >= 3, "replayed %d recorded commands (the goal, its heartbeats, the stop)" % n_recorded)
        t0 = time.monotonic()
        line = ""
        while time.monotonic() - t0 < 5:  # until the counters show every rejection
            line = ctl.status()
            if "replayed=1" in line and "malformed=2" in line and "out_of_range=1" in line and "bad_mac=1" in line:
                break
        check("bad_mac=1" in line and "replayed=1" in line and "malformed=2" in line and "out_of_range=1" in line,
              "counted per reason in telemetry: " + line)

        # vel for 1 s, then its own stop.
        before = ctl.status()
        rc, out, err = ctl.run("vel", "0.2", "0", "0.1", extra=("--duration", "1"), timeout=30)
        after = ctl.status()
        check(rc == 0 and after.startswith("mode=stand") and before.split(" pos=")[1][:20] != after.split(" pos=")[1][:20],
              "vel 0.2 0 0.1 for 1 s walked and stood: " + after + err)
    finally:
        robot.send_signal(signal.SIGTERM)
        summary_text, _ = robot.communicate(timeout=30)
    summary = json.loads(summary_text.strip().splitlines()[-1])
    print("robot summary:", json.dumps(summary))
    rej = summary["rejected"]
    check(rej["stale"] >= n_recorded + 1, "stale: the injected one and every replayed one (%d)" % rej["stale"])
    check(rej["replayed"] == 1 and rej["malformed"] == 2 and rej["out_of_range"] == 1 and rej["bad_mac"] == 1,
          "robot counters: replayed 1, malformed 2, out_of_range 1, bad_mac 1")
    check(summary["estops"] == 1 and summary["heartbeat_losses"] == 1, "one e-stop, one heartbeat loss")
    print("e-stop: taken %d us after the link accepted it (wall clock, loaded machine: a figure, not a check)"
          % summary["estop_latency_us_max"])
    taken = [json.loads(l) for l in open(cmds)]
    injected = [c for c in taken if 0x1a2b3c40 <= c["sender"] <= 0x1a2b3c43]
    check(len(injected) == 1 and injected[0]["sender"] == 0x1a2b3c40 and injected[0]["kind"] == "stand",
          "of the injected commands only the original of the replayed pair was taken")
    kinds = [c["kind"] for c in taken]
    check(kinds.count("estop") == 1 and "goal" in kinds and "stop" in kinds and "vel" in kinds and "stand" in kinds,
          "taken: " + " ".join(kinds))
    check(summary["taken"] == len(taken) and summary["telemetry_drops"] == 0, "every take recorded, no drops")
    print("ctl_udpm: %d checks failed" % len(FAILS) if FAILS else "ctl_udpm: all checks passed")
    return 1 if FAILS else 0


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--ctl", required=True)
    p.add_argument("--robot", required=True)
    p.add_argument("--inject", required=True)
    p.add_argument("--work", required=True)
    p.add_argument("--inside", action="store_true", help=argparse.SUPPRESS)
    a = p.parse_args()
    if a.inside:
        return inside(a)
    return run_in_netns("ctl_udpm", __file__, sys.argv[1:])


if __name__ == "__main__":
    sys.exit(main())
