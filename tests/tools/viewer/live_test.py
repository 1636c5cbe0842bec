#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""strider-view --live end to end over real UDP multicast on loopback, in a network namespace of its own.

ops_fake_robot (the real LcmComms link, a toy base) publishes telemetry; strider-view --live runs
strider-view-bridge; a WebSocket client checks: frames arrive and the robot's pose changes while strider-ctl walks
it to a goal; the link status counts the telemetry; obstacle sets signed with the robot's key are shown and ones
signed with another key are rejected (bad_mac) and not shown; bytes that are no telemetry_t (malformed), a
replayed telemetry message and one with a NaN are counted and never shown; without telemetry the status says how
long; the bridge killed is reported and restarted; a missing key file is exit 2 naming --key-file.
Exit 0 pass, 1 fail, 77 skipped (no network namespace)."""
import argparse
import base64
import json
import os
import re
import select
import signal
import socket
import struct
import subprocess
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "../..", "support"))
from udpm_netns import FAILS, URL, check, loopback_multicast, run_in_netns  # noqa: E402


class Ws:
    """A minimal WebSocket client (text frames from the server; it sends nothing but the handshake)."""

    def __init__(self, port):
        self.s = socket.create_connection(("127.0.0.1", port), timeout=5)
        key = base64.b64encode(os.urandom(16)).decode()
        self.s.sendall(("GET /ws HTTP/1.1\r\nHost: 127.0.0.1:%d\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
                        "Sec-WebSocket-Key: %s\r\nSec-WebSocket-Version: 13\r\n\r\n" % (port, key)).encode())
        self.buf = b""
        while b"\r\n\r\n" not in self.buf:
            self.buf += self.s.recv(4096)
        head, self.buf = self.buf.split(b"\r\n\r\n", 1)
        if b" 101 " not in head.split(b"\r\n")[0]:
            raise RuntimeError("no WebSocket upgrade: %r" % head[:100])

    def _need(self, n, deadline):
        while len(self.buf) < n:
            r, _, _ = select.select([self.s], [], [], max(0.0, deadline - time.monotonic()))
            if not r:
                return False
            d = self.s.recv(65536)
            if not d:
                raise EOFError
            self.buf += d
        return True

    def recv(self, timeout):
        """The next message as a dict, or None after timeout."""
        deadline = time.monotonic() + timeout
        if not self._need(2, deadline):
            return None
        n = self.buf[1] & 0x7F
        off = 2
        if n == 126:
            if not self._need(4, deadline):
                return None
            n, off = struct.unpack("!H", self.buf[2:4])[0], 4
        elif n == 127:
            if not self._need(10, deadline):
                return None
            n, off = struct.unpack("!Q", self.buf[2:10])[0], 10
        if not self._need(off + n, deadline):
            return None
        payload, self.buf = self.buf[off:off + n], self.buf[off + n:]
        return json.loads(payload)

    def collect(self, seconds, until=None):
        """(frames, link messages) received over `seconds` (or until until(frames, links) is true)."""
        frames, links = [], []
        t_end = time.monotonic() + seconds
        while time.monotonic() < t_end:
            m = self.recv(max(0.01, t_end - time.monotonic()))
            if m is None:
                continue
            if m["type"] == "frame":
                frames.append(m)
            elif m["type"] == "link":
                links.append(m["link"])
            if until and until(frames, links):
                break
        return frames, links


def start_view(a, key, extra=()):
    env = dict(os.environ, STRIDER_VIEW_BRIDGE=a.bridge)
    p = subprocess.Popen(["/usr/bin/python3", os.path.join(a.source, "tools/viewer/strider-view"), "--live",
                          "--lcm-url", URL, "--key-file", key, "--port", "0", *extra],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env)
    line = p.stdout.readline()
    m = re.search(r"http://127\.0\.0\.1:(\d+)/", line)
    if not m:
        p.kill()
        raise RuntimeError("strider-view --live did not start: %r %s" % (line, p.stderr.read()))
    return p, int(m.group(1))


def inside(a):
    skipped = loopback_multicast("viewer_live")
    if skipped is not None:
        return skipped
    os.makedirs(a.work, exist_ok=True)
    key, other = os.path.join(a.work, "robot.key"), os.path.join(a.work, "other.key")
    for f in (key, other):
        if os.path.exists(f):
            os.remove(f)
        subprocess.run([a.ctl, "keygen", f], check=True, capture_output=True)

    t0 = time.monotonic()
    r = subprocess.run(["/usr/bin/python3", os.path.join(a.source, "tools/viewer/strider-view"), "--live",
                        "--key-file", os.path.join(a.work, "none.key"), "--port", "0"], capture_output=True, text=True)
    check(r.returncode == 2 and "--key-file" in r.stderr, "missing key file: exit 2 naming --key-file: " +
          r.stderr.strip())
    os.chmod(other, 0o644)
    r = subprocess.run(["/usr/bin/python3", os.path.join(a.source, "tools/viewer/strider-view"), "--live",
                        "--key-file", other, "--port", "0"], capture_output=True, text=True,
                       env=dict(os.environ, STRIDER_VIEW_BRIDGE=a.bridge))
    check(r.returncode == 2 and "--key-file" in r.stderr and "group or others" in r.stderr,
          "key file readable by others: exit 2 naming --key-file: " + r.stderr.strip()[-150:])
    os.chmod(other, 0o600)

    view, port = start_view(a, key)
    robot = None
    try:
        ws = Ws(port)
        header = ws.recv(5)
        check(header is not None and header["type"] == "header" and header["header"]["kind"] == "live",
              "header: kind live")
        frames, links = ws.collect(2.0, until=lambda f, l: l and l[-1].get("age_s", -1) > 1.0)
        check(not frames and links and links[-1]["bridge"] == "running" and links[-1]["state"]["received"] == 0,
              "no robot yet: no frames, the bridge runs, nothing received")
        check(links and links[-1]["age_s"] == -1, "no telemetry yet: age -1 (the page: no telemetry since start)")

        robot = subprocess.Popen([a.robot, "--lcm-url", URL, "--key", key, "--duration", "120"],
                                 stdout=subprocess.DEVNULL)
        frames, links = ws.collect(1.5)
        check(len(frames) >= 20, "frames arrive: %d in 1.5 s" % len(frames))
        seqs = [f["seq"] for f in frames]
        check(seqs == sorted(seqs) and len(set(seqs)) == len(seqs), "frame seqs rise")
        last = links[-1] if links else {}
        check(last.get("state", {}).get("accepted", 0) >= 100 and last.get("rate_hz", 0) >= 50,
              "link status counts telemetry: accepted %s, %s Hz" % (last.get("state", {}).get("accepted"),
                                                                    last.get("rate_hz")))
        # Walk: the pose changes.
        x0 = frames[-1]["frame"]["base"][0] if frames else None
        goal = subprocess.Popen([a.ctl, "goal", "1.0", "0.0", "0.0", "--lcm-url", URL, "--key", key, "--timeout", "5"],
                                stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        # Meanwhile obstacles: one set signed with the robot's key (x = 1.5), one with another key (x = -3).
        good = subprocess.Popen([a.inject, "--lcm-url", URL, "--what", "obstacles", "--key", key, "--x", "1.5",
                                 "--duration", "2"])
        bad = subprocess.Popen([a.inject, "--lcm-url", URL, "--what", "obstacles", "--key", other, "--x", "-3",
                                "--duration", "2"])
        frames, links = ws.collect(2.5)
        for p in (good, bad):
            p.wait(timeout=10)
        xs = [f["frame"]["base"][0] for f in frames]
        check(frames and x0 is not None and max(xs) - x0 > 0.3,
              "the robot's pose changes while walking: x %.3f -> %.3f" % (x0 or 0, max(xs) if xs else 0))
        shown = [o for f in frames for o in f["frame"]["obstacles"]]
        check(any(abs(o[0] - 1.5) < 1e-6 for o in shown), "the obstacle signed with the robot's key is shown")
        check(not any(abs(o[0] + 3) < 1e-6 for o in shown), "the obstacle signed with another key is never shown")
        ob = links[-1]["obstacles"] if links else {}
        check(ob.get("accepted", 0) >= 10 and ob.get("rejected", {}).get("bad_mac", 0) >= 10,
              "obstacle sets: %s accepted, bad_mac %s" % (ob.get("accepted"), ob.get("rejected", {}).get("bad_mac")))
        goal.wait(timeout=20)
        if a.node:  # the page itself in chromium: live frames at the robot's pose, the link box, no errors
            t_b = time.monotonic()
            r = subprocess.run([a.node, os.path.join(a.source, "tests/tools/viewer/live_browser_check.mjs"), a.source,
                                "http://127.0.0.1:%d/" % port, "0.5", os.path.join(a.work, "live.png")],
                               capture_output=True, text=True, timeout=40)
            print(r.stdout.strip())
            check(r.returncode == 0, "live page in chromium (%.1f s)%s" % (time.monotonic() - t_b,
                                                                          "" if r.returncode == 0 else r.stderr[-300:]))

        # Bad telemetry: malformed, replayed, non-finite.
        for what in ("garbage_state", "replay_state", "nonfinite_state"):
            subprocess.run([a.inject, "--lcm-url", URL, "--what", what, "--count", "5"], check=True, timeout=10)
        # The bridge reports its counters every 0.25 s; wait for them (bounded), not for a fixed time.
        def counted(l):
            r = l[-1]["state"]["rejected"] if l else {}
            return all(r.get(k, 0) >= 5 for k in ("malformed", "replayed", "non_finite"))
        frames, links = ws.collect(15.0, until=lambda f, l: counted(l))
        rej = links[-1]["state"]["rejected"] if links else {}
        check(rej.get("malformed", 0) == 5 and rej.get("replayed", 0) == 5 and rej.get("non_finite", 0) == 5,
              "telemetry rejected and counted: %s" % rej)
        ts = [f["frame"]["t"] for f in frames]
        check(ts == sorted(ts) and all(abs(f["frame"]["base"][0]) < 100 for f in frames),
              "none of them shown (loop time never goes back)")

        # The bridge dies: reported, restarted.
        pid = links[-1]["bridge_pid"]
        os.kill(pid, signal.SIGKILL)
        frames, links = ws.collect(5.0, until=lambda f, l: any(x["bridge"] == "died" for x in l) and
                                   l[-1]["bridge"] == "running" and l[-1].get("bridge_pid", pid) != pid and
                                   "rate_hz" in l[-1])
        died = [x for x in links if x["bridge"] == "died"]
        check(died and died[0]["bridge_rc"] == -9, "the bridge's death is reported (rc %s)" %
              (died[0]["bridge_rc"] if died else None))
        check(links and links[-1]["bridge"] == "running" and links[-1]["bridge_pid"] != pid,
              "the bridge is started again")
        frames, links = ws.collect(1.0)
        check(len(frames) >= 10, "frames again after the restart: %d" % len(frames))

        # No telemetry: the robot stops; the age grows.
        robot.send_signal(signal.SIGTERM)
        robot.wait(timeout=10)
        robot = None
        frames, links = ws.collect(2.5, until=lambda f, l: l and l[-1].get("age_s", 0) > 1.5)
        check(links and links[-1].get("age_s", 0) > 1.5, "no telemetry: age %.2f s" %
              (links[-1].get("age_s", 0) if links else -1))
        check(view.poll() is None, "strider-view still running")
    finally:
        if robot:
            robot.kill()
        view.send_signal(signal.SIGINT)
        try:
            view.wait(timeout=5)
        except subprocess.TimeoutExpired:
            view.kill()
    print("viewer_live: %.1f s, %s" % (time.monotonic() - t0, "%d checks failed" % len(FAILS) if FAILS
                                        else "all checks passed"))
    return 1 if FAILS else 0


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    for flag in ("--source", "--bridge", "--robot", "--inject", "--ctl", "--work"):
        p.add_argument(flag, required=True)
    p.add_argument("--node", default="")
    p.add_argument("--inside", action="store_true", help=argparse.SUPPRESS)
    a = p.parse_args()
    if a.inside:
        return inside(a)
    return run_in_netns("viewer_live", __file__, sys.argv[1:])


if __name__ == "__main__":
    sys.exit(main())
