#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""Checks of strider-jitter that a noisy machine cannot fail.
  --mode timing:     runs it briefly at 1 kHz and asserts only loose bounds: exit 0 (or 1 for a tick_overrun fault
                     alone, which a loaded host can cause), a complete JSON, period-error p50 below a few ms, overrun
                     fraction below a generous bound; prints every figure and the privileges it had (bounds are
                     relaxed, and say so, when SCHED_FIFO or mlockall were not granted).
  --mode require-rt: takes the RT privileges away (setpriv drops CAP_SYS_NICE and CAP_IPC_LOCK when run as root;
                     RLIMIT_RTPRIO = 0, RLIMIT_MEMLOCK = 64 KiB) and checks that --require-rt refuses with exit 2 and a
                     message naming what was refused, while without --require-rt the run completes and reports the
                     missing privileges. Exit 77 (skipped) when the privileges cannot be taken away.
usage: check_jitter.py --jitter PATH --mode timing|require-rt [--hal null|sim] [--duration S] [--out DIR]"""
import argparse
import json
import os
import resource
import shutil
import subprocess
import sys
import tempfile

KEYS = ["rate_hz", "duration_s", "hal", "requested", "privileges", "ticks", "periods", "overruns",
        "overrun_fraction", "skipped_periods", "rt_heap_allocations", "period_error_us", "compute_us",
        "loop_stats", "mode_final", "faults", "machine", "exit_code"]
STAT_KEYS = ["count", "min", "mean", "p50", "p99", "p999", "max", "histogram"]


def fail(msg):
    print(f"check_jitter: FAIL: {msg}")
    sys.exit(1)


def check_json(j, rate, duration):
    missing = [k for k in KEYS if k not in j]
    if missing:
        fail(f"JSON lacks {missing}")
    for name in ("period_error_us", "compute_us"):
        s = j[name]
        miss = [k for k in STAT_KEYS if k not in s]
        if miss:
            fail(f"{name} lacks {miss}")
        h = s["histogram"]
        if h["bin_us"] != 1 or len(h["counts"]) != h["max_us"]:
            fail(f"{name}.histogram: expected {h['max_us']} bins of 1 us, got {len(h['counts'])}")
        if sum(h["counts"]) + h["overflow"] != s["count"]:
            fail(f"{name}.histogram: bins + overflow = {sum(h['counts']) + h['overflow']} != count {s['count']}")
        # Percentiles are 1 us bin edges and min/max exact: p50 may sit up to one bin below min (min 19.1, p50 19).
        if not (s["min"] - h["bin_us"] <= s["p50"] <= s["p99"] <= s["p999"] <= s["max"] + h["bin_us"]):
            fail(f"{name}: percentiles not ordered: {s}")
    expected = rate * duration
    if abs(j["periods"] - expected) > 2:
        fail(f"periods {j['periods']} != rate x duration = {expected:.0f} (the loop drifted off its grid)")
    if j["ticks"] + j["skipped_periods"] != j["periods"]:
        fail(f"ticks {j['ticks']} + skipped {j['skipped_periods']} != periods {j['periods']}")
    if j["period_error_us"]["count"] < j["ticks"] - 1:
        fail(f"{j['period_error_us']['count']} period errors for {j['ticks']} ticks")


def run_timing(a):
    rate = 1000.0
    out = a.out or tempfile.mkdtemp(prefix="jitter-")
    os.makedirs(out, exist_ok=True)
    js = os.path.join(out, f"jitter_{a.hal}.json")
    cmd = [a.jitter, "--rate", str(rate), "--duration", str(a.duration), "--hal", a.hal, "--json", js,
           "--no-histogram"]
    p = subprocess.run(cmd, capture_output=True, text=True, timeout=120 + 10 * a.duration)
    sys.stdout.write(p.stdout)
    sys.stdout.write(p.stderr)
    if p.returncode not in (0, 1):
        fail(f"strider-jitter exited {p.returncode}")
    with open(js) as f:
        j = json.load(f)
    faults = [x["id"] for x in j["faults"]]
    if p.returncode == 1 and faults != ["tick_overrun"]:
        fail(f"faults other than a load-induced tick_overrun: {faults}")
    check_json(j, rate, a.duration)
    pr = j["privileges"]
    rt = pr["fifo"] and pr["memory_locked"]
    pe, ct = j["period_error_us"], j["compute_us"]
    print(f"check_jitter: hal {a.hal}, {j['ticks']} ticks; privileges: {pr['describe']}")
    print(f"check_jitter: period error p50 {pe['p50']:.0f} p99 {pe['p99']:.0f} p99.9 {pe['p999']:.0f} "
          f"max {pe['max']:.0f} us; compute p50 {ct['p50']:.0f} p99 {ct['p99']:.0f} max {ct['max']:.0f} us; "
          f"overruns {j['overruns']} ({j['overrun_fraction']:.4f}); rt_heap_allocations {j['rt_heap_allocations']}; "
          f"load average {j['machine'].get('load_average')}")
    # Loose bounds only (DESIGN §7: this VM's own cyclictest p99 ranges from 73 us to over 2 ms).
    p50_bound = 5000.0 if rt else 20000.0
    overrun_bound = (0.25 if a.hal == "null" else 0.5) if rt else 0.9
    if not rt:
        print(f"check_jitter: no SCHED_FIFO/mlockall ({pr['errors'] or 'not requested'}): bounds relaxed")
    if pe["p50"] > p50_bound:
        fail(f"period error p50 {pe['p50']:.0f} us > {p50_bound:.0f} us")
    if j["overrun_fraction"] > overrun_bound:
        fail(f"overrun fraction {j['overrun_fraction']:.3f} > {overrun_bound}")
    if j["malloc_interposed"] and j["rt_heap_allocations"] != 0:
        fail(f"rt_heap_allocations = {j['rt_heap_allocations']} in the loop")
    print("check_jitter: OK")
    return 0


def unprivileged(cmd):
    """The command with SCHED_FIFO/mlockall taken away, or None when that is impossible here."""
    if os.geteuid() == 0:
        setpriv = shutil.which("setpriv")
        if setpriv is None:
            return None
        return [setpriv, "--bounding-set", "-sys_nice,-ipc_lock,-sys_resource", "--"] + cmd
    return cmd


def limit():
    resource.setrlimit(resource.RLIMIT_RTPRIO, (0, 0))
    resource.setrlimit(resource.RLIMIT_MEMLOCK, (65536, 65536))


def run_require_rt(a):
    base = [a.jitter, "--duration", "0.3", "--priority", "80", "--quiet"]
    cmd = unprivileged(base + ["--require-rt"])
    if cmd is None:
        print("check_jitter: cannot drop privileges (root without setpriv): skipped")
        return 77
    p = subprocess.run(cmd, capture_output=True, text=True, preexec_fn=limit, timeout=120)
    print(f"check_jitter: --require-rt without privileges: exit {p.returncode}: {p.stderr.strip()}")
    if p.returncode == 0 and "SCHED_FIFO: yes" in p.stdout:
        print("check_jitter: the privileges could not be taken away (capabilities kept): skipped")
        return 77
    if p.returncode != 2:
        fail(f"--require-rt without privileges exited {p.returncode}, expected 2")
    for word in ("--require-rt", "SCHED_FIFO", "mlockall"):
        if word not in p.stderr:
            fail(f"the refusal message does not name '{word}'")
    if p.stdout.strip():
        fail(f"--require-rt printed results although it refused: {p.stdout.strip()}")
    # Without --require-rt it runs anyway and reports what it did not get.
    with tempfile.TemporaryDirectory() as d:
        js = os.path.join(d, "j.json")
        p = subprocess.run(unprivileged(base + ["--json", js]), capture_output=True, text=True, preexec_fn=limit,
                           timeout=120)
        print(f"check_jitter: without --require-rt: exit {p.returncode}; {p.stdout.strip().splitlines()[1]}")
        if p.returncode not in (0, 1):
            fail(f"strider-jitter without --require-rt exited {p.returncode}")
        with open(js) as f:
            j = json.load(f)
    pr = j["privileges"]
    if pr["fifo"] or pr["memory_locked"] or pr["all_granted"]:
        fail(f"privileges reported as granted although taken away: {pr}")
    if "SCHED_FIFO" not in pr["errors"] or "mlockall" not in pr["errors"]:
        fail(f"privilege errors not reported: {pr['errors']!r}")
    if "warning" not in p.stderr:
        fail("no warning about the missing privileges on stderr")
    print("check_jitter: OK")
    return 0


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--jitter", required=True, help="strider-jitter executable")
    ap.add_argument("--mode", required=True, choices=["timing", "require-rt"])
    ap.add_argument("--hal", default="null", choices=["null", "sim"])
    ap.add_argument("--duration", type=float, default=2.5)
    ap.add_argument("--out", default="", help="directory for the JSON (default: a temporary one)")
    a = ap.parse_args()
    if not os.access(a.jitter, os.X_OK):
        sys.exit(f"check_jitter: --jitter '{a.jitter}' is not an executable")
    return run_timing(a) if a.mode == "timing" else run_require_rt(a)


if __name__ == "__main__":
    sys.exit(main())
