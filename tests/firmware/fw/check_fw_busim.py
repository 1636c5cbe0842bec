#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""Host integration of the robot image: strider-fw against strider-busim over socketpair(AF_UNIX, SOCK_SEQPACKET)
transports (the same 16/72-byte frames as AF_CAN), bus-paced so that the run does not depend on the machine's speed.

  check_fw_busim.py --fw FW --busim BUSIM --case stand|walk4|faults [--walk-file FILE] [--out DIR]

stand:  10 s standing: exit 0, no fault, no fall, every reply received.
walk4:  the stand ramp and 4 footsteps: exit 0, no fault, no fall, the base moved forward > 0.3 m.
faults: every fault kind strider-busim can inject, one run each (standing, injected at 0.6 s): strider-fw exits 1
        with the expected fault latched within 3 control cycles of the first frame the fault changed, the drivers
        are all in damping within 4 steps, the robot did not fall while controlled and nothing crashed.
"""
import argparse
import os
import socket
import subprocess
import sys
import time

NUM_BUSES = 5  # firmware/params/can_topology.yaml: can0..can3 (limbs), can4 (neck + IMU)
# Bus pacing's only wall-clock element is the longest wait for a cycle's replies (strider-fw --bus-wait-ms, 100 ms by
# default). On a loaded 2-core CI runner strider-busim was once descheduled for longer than that (CI, 2026-12-24:
# reply_timeout at cycle 580 of a 10 s stand), which made the run depend on the machine after all. The tests wait
# 3 s: a dead or silent peer is still detected (the fault cases), only a slow one is no longer mistaken for it.
BUS_WAIT_MS = "3000"

# (fault spec for strider-busim, fault ids strider-fw may latch first, target strider-fw must name)
FAULTS = [
    ("silent:r_ankle_fe@0.6", {"reply_timeout"}, "r_ankle_fe"),
    ("drop:can1@0.6,fraction=1,dir=tx", {"reply_timeout"}, None),
    ("delay:l_knee_fe_jd@0.6,cycles=8", {"reply_timeout"}, "l_knee_fe_jd"),
    ("driver_error:l_hip_fe@0.6", {"driver_error"}, "l_hip_fe"),
    ("bus_off:can1@0.6", {"bus_off"}, "can1"),
    ("error_passive:can2@0.6", {"bus_error_passive"}, "can2"),
    ("corrupt:l_hip_aa@0.6,mode=length", {"reply_timeout", "hal_read_error"}, "l_hip_aa"),
    ("corrupt:r_hip_aa@0.6,mode=node", {"reply_timeout", "hal_read_error"}, "r_hip_aa"),
    ("out_of_range:l_hip_ie@0.6,field=position", {"joint_position_limit", "hal_read_error"}, "l_hip_ie"),
    ("out_of_range:r_ankle_ie@0.6,field=velocity", {"joint_velocity_limit", "hal_read_error"}, "r_ankle_ie"),
]


def fields(line):
    out = {}
    for tok in line.split():
        if "=" in tok:
            k, v = tok.split("=", 1)
            out[k] = v
    return out


def result_line(text, tag):
    lines = [ln for ln in text.splitlines() if ln.startswith(tag + " RESULT")]
    return fields(lines[-1]) if lines else None


def run_pair(fw, busim, fw_args, busim_args, timeout_s):
    """Runs strider-busim and strider-fw joined by one socketpair per bus; returns (fw rc, fw out, busim rc, busim
    out, stderr texts)."""
    pairs = [socket.socketpair(socket.AF_UNIX, socket.SOCK_SEQPACKET) for _ in range(NUM_BUSES)]
    fw_fds = [a.fileno() for a, _ in pairs]
    bs_fds = [b.fileno() for _, b in pairs]
    bs = subprocess.Popen([busim, "--transport", "socketpair-fd", "--bus-fds", ",".join(map(str, bs_fds)),
                           "--idle-exit", "30", "--quiet"] + busim_args,
                          pass_fds=bs_fds, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    fwp = subprocess.Popen([fw, "--transport", "socketpair-fd", "--bus-fds", ",".join(map(str, fw_fds)),
                            "--pace", "bus", "--bus-wait-ms", BUS_WAIT_MS, "--quiet"] + fw_args,
                           pass_fds=fw_fds, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    for a, b in pairs:  # the children hold their ends; closing ours lets each see the other's exit
        a.close()
        b.close()
    try:
        fw_out, fw_err = fwp.communicate(timeout=timeout_s)
    except subprocess.TimeoutExpired:
        fwp.kill()
        fw_out, fw_err = fwp.communicate()
        fw_err += "\n[check_fw_busim] strider-fw killed after %d s" % timeout_s
    try:
        bs_out, bs_err = bs.communicate(timeout=60)
    except subprocess.TimeoutExpired:
        bs.kill()
        bs_out, bs_err = bs.communicate()
        bs_err += "\n[check_fw_busim] strider-busim killed"
    return fwp.returncode, fw_out, bs.returncode, bs_out, fw_err + bs_err


class Checker:
    def __init__(self):
        self.failures = 0

    def check(self, what, ok):
        print(("ok   " if ok else "FAIL ") + what, flush=True)
        if not ok:
            self.failures += 1


def normal_run(c, args, name, fw_args, min_moved_x):
    t0 = time.monotonic()
    frc, fout, brc, bout, err = run_pair(args.fw, args.busim, fw_args, [], 600)
    f = result_line(fout, "STRIDER-FW")
    b = result_line(bout, "STRIDER-BUSIM")
    print("%s: %.1f s wall\n  %s\n  %s" % (name, time.monotonic() - t0, fout.strip(), bout.strip()))
    if f is None or b is None:
        c.check(name + ": both programs printed their result line", False)
        print(err)
        return
    c.check(name + ": strider-fw exit 0 (got %s)" % frc, frc == 0)
    c.check(name + ": strider-busim exit 0 (got %s)" % brc, brc == 0)
    c.check(name + ": no fault latched (got %s)" % f.get("fault"), f.get("fault") == "none")
    c.check(name + ": no fall while controlled", b.get("fell_under_control") == "0")
    c.check(name + ": no allocation in the RT loop (%s)" % f.get("rt_heap_allocations"),
            f.get("rt_heap_allocations") == "0")
    c.check(name + ": no malformed or unknown frames (%s, %s)" % (f.get("rx_malformed"), f.get("rx_unknown")),
            f.get("rx_malformed") == "0" and f.get("rx_unknown") == "0")
    c.check(name + ": no missed replies (%s)" % f.get("missed_replies"), f.get("missed_replies") == "0")
    moved = float(b.get("moved_x", "nan"))
    if min_moved_x is not None:
        c.check(name + ": walked forward (moved_x = %.3f m > %.2f m)" % (moved, min_moved_x), moved > min_moved_x)
    else:
        c.check(name + ": stood in place (|moved_x| = %.3f m < 0.05 m)" % abs(moved), abs(moved) < 0.05)
    if frc != 0 or brc != 0:
        print(err)


def fault_runs(c, args):
    for spec, expected, target in FAULTS:
        t0 = time.monotonic()
        frc, fout, brc, bout, err = run_pair(args.fw, args.busim, ["--scenario", "stand", "--duration", "0.9"],
                                             ["--fault", spec], 300)
        f = result_line(fout, "STRIDER-FW")
        b = result_line(bout, "STRIDER-BUSIM")
        name = "fault " + spec
        if f is None or b is None:
            c.check(name + ": both programs printed their result line", False)
            print(fout, bout, err)
            continue
        eff = int(b.get("fault0", "x:x:0:-1:0").split(":")[3])
        cyc = int(f.get("fault_cycle", "-1"))
        damp = int(b.get("first_damping_step", "-1"))
        print("%s: %.1f s wall; fw fault=%s target=%s cycle=%d; busim effective step %d, first damping step %d" %
              (name, time.monotonic() - t0, f.get("fault"), f.get("fault_target"), cyc, eff, damp))
        c.check(name + ": strider-fw exit 1, a runtime fault (got %s)" % frc, frc == 1)
        c.check(name + ": strider-busim ended cleanly (got %s)" % brc, brc == 0)
        c.check(name + ": first fault in %s (got %s)" % (sorted(expected), f.get("fault")), f.get("fault") in expected)
        if target is not None:
            got = f.get("fault_target", "")  # a joint is named "<joint>_(<bus>_id_<node>)"
            c.check(name + ": names %s (got %s)" % (target, got), got == target or got.startswith(target + "_("))
        c.check(name + ": the fault changed a frame (effective step %d)" % eff, eff > 0)
        c.check(name + ": detected within 3 cycles (latched at %d, %d after)" % (cyc, cyc - eff),
                eff > 0 and 0 <= cyc - eff <= 3)
        c.check(name + ": every driver in damping within 4 steps (step %d)" % damp, eff > 0 and 0 < damp - eff <= 4)
        c.check(name + ": no fall while controlled", b.get("fell_under_control") == "0")
        if frc not in (0, 1) or brc != 0:
            print(err)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--fw", required=True)
    ap.add_argument("--busim", required=True)
    ap.add_argument("--case", choices=["stand", "walk4", "faults"], required=True)
    ap.add_argument("--walk-file", help="the 4-step walk scenario (tests/vcan/walk4.yaml)")
    args = ap.parse_args()
    for exe in (args.fw, args.busim):
        if not os.access(exe, os.X_OK):
            print("check_fw_busim: %s is not executable" % exe)
            return 2
    c = Checker()
    if args.case == "stand":
        normal_run(c, args, "stand 10 s", ["--scenario", "stand", "--duration", "10"], None)
    elif args.case == "walk4":
        if not args.walk_file:
            print("check_fw_busim: --case walk4 needs --walk-file")
            return 2
        normal_run(c, args, "walk 4 steps", ["--scenario", args.walk_file], 0.3)
    else:
        fault_runs(c, args)
    print("check_fw_busim: %s (%d failed checks)" % ("FAIL" if c.failures else "PASS", c.failures))
    return 1 if c.failures else 0


if __name__ == "__main__":
    sys.exit(main())
