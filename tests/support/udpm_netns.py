# SPDX-License-Identifier: MIT
"""What the LCM tests over real UDP multicast share: the URL, the check list, and running the test body in its own
network namespace with multicast on its loopback (this kernel routes 239.0.0.0/8 nowhere by default).

A test's main() calls run_in_netns(name, __file__, argv) unless it got --inside, and its inside() starts with
loopback_multicast(name). Exit status 77 (skipped) when no namespace or no multicast route can be made."""
import os
import re
import subprocess
import sys

URL = "udpm://239.255.76.67:7667?ttl=0"
SKIP = 77
FAILS = []
POS = re.compile(r"pos=\(([-\d.]+),([-\d.]+),([-\d.]+)\)")


def run(args, timeout=60):
    """Runs a command to completion: (exit code, stdout, stderr)."""
    r = subprocess.run(args, capture_output=True, text=True, timeout=timeout)
    return r.returncode, r.stdout, r.stderr


def pos(line):
    """The pos=(x,y,z) of a strider-ctl status line (NaNs when there is none)."""
    m = POS.search(line)
    return tuple(float(v) for v in m.groups()) if m else (float("nan"),) * 3


def check(ok, what):
    print(("ok   " if ok else "FAIL ") + what, flush=True)
    if not ok:
        FAILS.append(what)
    return ok


def run_in_netns(name, script, argv):
    """Runs `script --inside argv...` under `unshare -n`; its exit status, or SKIP when no namespace can be made."""
    if subprocess.run(["unshare", "-n", "true"], stderr=subprocess.DEVNULL).returncode != 0:
        print("%s: SKIP: cannot create a network namespace (unshare -n needs root or user namespaces)" % name)
        return SKIP
    return subprocess.run(["unshare", "-n", sys.executable, os.path.abspath(script), "--inside"] + argv).returncode


def loopback_multicast(name):
    """Inside the namespace: lo up, multicast on, 239.0.0.0/8 routed to it. None when done, else SKIP (said why)."""
    for cmd in (["ip", "link", "set", "lo", "up"], ["ip", "link", "set", "lo", "multicast", "on"],
                ["ip", "route", "add", "239.0.0.0/8", "dev", "lo"]):
        if subprocess.run(cmd).returncode != 0:
            print("%s: SKIP: cannot set up multicast on lo in the namespace (%s)" % (name, " ".join(cmd)))
            return SKIP
    return None
