# SPDX-License-Identifier: MIT
"""Shared helpers of the flight-log process tests (tests/tools/log): the Python reader, runs, hashes, checks."""
import hashlib
import os
import subprocess
import sys


def import_reader(src):
    sys.path.insert(0, os.path.join(src, "tools", "log"))
    import strider_log  # noqa: E402
    return strider_log


class Checks:
    """Collects failures so that one run reports every broken property, then exits 1."""

    def __init__(self, name):
        self.name, self.failures = name, []

    def check(self, ok, what):
        print("%s: %s: %s" % (self.name, "ok  " if ok else "FAIL", what))
        if not ok:
            self.failures.append(what)
        return ok

    def done(self):
        if self.failures:
            print("%s: FAILED (%d): %s" % (self.name, len(self.failures), "; ".join(self.failures)))
            return 1
        print("%s: passed" % self.name)
        return 0


def sha256_tree(d):
    """{relative path: sha256} of every regular file under d."""
    out = {}
    for base, _, names in os.walk(d):
        for n in names:
            p = os.path.join(base, n)
            if os.path.isfile(p) and not os.path.islink(p):
                with open(p, "rb") as f:
                    out[os.path.relpath(p, d)] = hashlib.sha256(f.read()).hexdigest()
    return out


def run(cmd, timeout=120, **kw):
    print("$ " + " ".join(cmd))
    return subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, timeout=timeout, **kw)
