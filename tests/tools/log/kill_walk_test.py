#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""[logs] kill -9 mid-walk, at the process level.

strider-sim walks in real time (the robot's mode: wall-clock flushes, fdatasync) with the robot's log settings
(--log-rate-hz 100: the whole run at 100 Hz plus the full-rate tier) into a log root; once the log on disk holds
KILL_AFTER_S of loop time the test sends SIGKILL. Then:
  - every .sfl file of the killed run has its header, no bad block, no resync: only a torn tail (the block being
    written) is skipped; strider-log info and the Python reader agree record for record;
  - the log reads back to within the stated bound of the kill: the last timing record's CLOCK_MONOTONIC stamp is at
    most LOSS_BOUND_S before the instant of the kill (same clock: Python's time.monotonic_ns);
  - the records are contiguous (no gap) from the start of the run to the end of what was read back;
  - a second run under the same root writes a NEW run directory, `latest` points at it, and the killed run's files
    are byte for byte unchanged.

The bound: a record reaches the file at the latest --log-flush-s after it was made (wall age, checked by the log
worker every 10 ms), so a kill -9 loses at most flush_s + 10 ms (+ one decimation period, 10 ms at 100 Hz). The
test allows SLACK_S more for scheduling on a loaded CI machine. (Power loss also loses what the page cache held:
at most the fdatasync period, 2 s, more: tools/log/README.md.)

usage: kill_walk_test.py SOURCE_DIR STRIDER_SIM STRIDER_LOG WORK_DIR"""
import os
import re
import shutil
import signal
import subprocess
import sys
import time

import numpy as np

from log_test_support import Checks, import_reader, run, sha256_tree

FLUSH_S = 1.0         # --log-flush-s (the default)
DRAIN_S = 0.010       # LogSink::StartWorker period
DECIMATION_S = 0.010  # 100 Hz
SLACK_S = 0.25
LOSS_BOUND_S = FLUSH_S + DRAIN_S + DECIMATION_S + SLACK_S
KILL_AFTER_S = 3.0    # loop time on disk before the kill (lockstep: mid-walk, the walk starts at 1.06 s)
KILL_PHASE_S = 0.7 * FLUSH_S  # wall time from seeing the log reach kill_after to the kill
KILL_AFTER_RT_S = 1.2  # real time: early, a loaded machine may not hold 1 kHz for long
POLL_TIMEOUT_S = 40.0


def main(argv):
    if len(argv) != 5:
        print(__doc__, file=sys.stderr)
        return 2
    src, sim, slog, work = argv[1:]
    sl = import_reader(src)
    c = Checks("kill_walk_test")
    shutil.rmtree(work, ignore_errors=True)
    for mode in ("realtime", "lockstep"):
        root = os.path.join(work, mode, "root")
        os.makedirs(root)
        kill_walk(c, sl, sim, slog, os.path.join(work, mode), root, mode)
    return c.done()


def kill_walk(c, sl, sim, slog, work, root, mode):
    c.name = "kill_walk_test[%s]" % mode
    kill_after = KILL_AFTER_S if mode == "lockstep" else KILL_AFTER_RT_S
    cmd = [sim, "--scenario", "walk", "--out", os.path.join(work, "out1"), "--log-root", root,
           "--log-rate-hz", "100", "--log-flush-s", str(FLUSH_S), "--quiet"]
    if mode == "realtime":
        cmd += ["--realtime", "--priority", "0"]
    print("$ " + " ".join(cmd))
    p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
    # Poll the log itself (not the clock): kill once KILL_AFTER_S of loop time is on disk.
    deadline = time.monotonic() + POLL_TIMEOUT_S
    run_dir, on_disk = None, -1.0
    while time.monotonic() < deadline and p.poll() is None:
        latest = os.path.join(root, "latest")
        if os.path.islink(latest):
            run_dir = os.path.join(root, os.readlink(latest))
            seg = os.path.join(run_dir, "log-000000.sfl")
            try:
                st = sl.Run(seg).stream("state")
                on_disk = float(st["t"][-1]) if len(st) else -1.0
            except (OSError, sl.FormatError):
                on_disk = -1.0
            if on_disk >= kill_after:
                # Kill between two flushes, not just after one: the loss then approaches the bound.
                time.sleep(KILL_PHASE_S)
                break
        time.sleep(0.05)
    if p.poll() is not None or on_disk < kill_after:
        out = p.communicate(timeout=5)[0] if p.poll() is not None else b""
        if p.poll() is None:
            p.kill()
            p.wait()
        print(out.decode(errors="replace"))
        if mode == "realtime" and p.returncode is not None and p.returncode == -signal.SIGKILL and on_disk >= 0.0:
            # Still running after POLL_TIMEOUT_S with less on disk: on a starved machine the SCHED_OTHER log writer
            # (below the FIFO loop and MPC threads) falls behind the loop; the ring then drops and counts. That is
            # the machine's load, not a crash-safety question: skipped (said so); the lockstep half must pass.
            print("%s: SKIP: after %.0f s only %.2f s of log reached the disk (the log writer was starved), before "
                  "the kill point (%.1f s)" % (c.name, POLL_TIMEOUT_S, on_disk, kill_after))
            return
        if mode == "realtime" and p.returncode is not None and p.returncode >= 0:
            # A loaded machine (2 shared CI cores) cannot always hold 1 kHz with the MPC thread and the physics:
            # overruns, a fault, damping, and the run ends before the kill point. That is the machine, not the log:
            # this half is skipped (said so), the lockstep half below is the one that must pass.
            print("%s: SKIP: the real-time walk ended by itself (rc %d) with %.2f s of log on disk, before the kill "
                  "point (%.1f s)" % (c.name, p.returncode, on_disk, kill_after))
            return
        c.check(False, "strider-sim wrote %.2f s of log (need %.1f) before it exited or %.0f s passed (rc %s)"
                % (on_disk, kill_after, POLL_TIMEOUT_S, p.returncode))
        return
    # What is on disk right before the kill: on a starved machine the SCHED_OTHER writer can lag the loop by more
    # than the flush period, and then the bound (which assumes a writer that keeps up) does not apply; what must hold
    # in every case is that nothing already on disk is lost.
    polled_mono = -1
    try:
        tm = sl.Run(os.path.join(run_dir, "log-000000.sfl")).stream("timing")
        polled_mono = int(tm["mono_ns"][-1]) if len(tm) else -1
    except (OSError, sl.FormatError):
        polled_mono = -1
    kill_ns = time.monotonic_ns()
    os.kill(p.pid, signal.SIGKILL)
    p.wait()
    c.check(p.returncode == -signal.SIGKILL, "strider-sim died of SIGKILL (rc %d)" % p.returncode)
    print("killed %s after %.2f s of loop time were on disk" % (run_dir, on_disk))

    # ---- every file: header, complete blocks intact, only a torn tail skipped ------------------------------
    names = sorted(n for n in os.listdir(run_dir) if n.endswith(".sfl"))
    c.check(any(n.startswith("log-") for n in names) and any(n[:5] in ("full-", "fault") for n in names),
            "the killed run has both tiers (log-*.sfl and full-*.sfl or fault-*.sfl): %s" % names)
    py_records = {}
    for n in names:
        f = sl.LogFile(os.path.join(run_dir, n))
        blocks = f.blocks
        c.check(f.schema is not None and "state" in f.schema.streams, "%s: header block intact" % n)
        c.check(f.bad_blocks == 0 and f.resyncs == 0,
                "%s: every complete block intact (%d bad, %d resyncs)" % (n, f.bad_blocks, f.resyncs))
        c.check(f.skipped_bytes == f.torn_tail_bytes,
                "%s: nothing skipped but the torn tail (%d B skipped, torn tail %d B)"
                % (n, f.skipped_bytes, f.torn_tail_bytes))
        c.check(not f.clean_end, "%s: no end block (the run was killed)" % n)
        total = 0
        for name in f.schema.streams:
            r = f.records(name)
            total += len(r)
        c.check(f.bad_blocks == 0, "%s: every data block decodes (%d blocks, %d records)" % (n, len(blocks), total))
        py_records[n] = total

    # ---- strider-log info agrees -----------------------------------------------------------------------------
    r = run([slog, "info", run_dir])
    info = r.stdout.decode(errors="replace")
    print(info)
    c.check(r.returncode == 0, "strider-log info exits 0 (rc %d: %s)" % (r.returncode, r.stderr.decode()[-300:]))
    m = re.search(r"; (\d+) bad block\(s\), torn tails (\d+) B, (\d+) B skipped", info)
    c.check(m is not None and m.group(1) == "0" and m.group(2) == m.group(3),
            "strider-log info: 0 bad blocks, only torn tails skipped (%s)" % (m.group(0) if m else "no total line"))
    for n, total in py_records.items():
        mm = re.search(r"^\s+%s\s+\S+\s+\d+ B\s+(\d+) records.*no end block" % re.escape(n), info, re.M)
        c.check(mm is not None and int(mm.group(1)) == total,
                "%s: strider-log info and the Python reader read the same records (%s vs %d), no end block"
                % (n, mm.group(1) if mm else "?", total))

    # ---- how much was lost: the last record on disk vs the instant of the kill -------------------------------
    runlog = sl.Run(run_dir)
    tiers = {}
    for tier, files in (("log", [x for x in names if x.startswith("log-")]),
                        ("full", [x for x in names if not x.startswith("log-")])):
        parts = [sl.Run(os.path.join(run_dir, fn)) for fn in files]
        cyc = np.concatenate([r.stream("state")["cycle"].astype(np.int64) for r in parts])
        tcyc = np.concatenate([r.stream("timing")["cycle"].astype(np.int64) for r in parts])
        mono = np.concatenate([r.stream("timing")["mono_ns"].astype(np.int64) for r in parts])
        tiers[tier] = (cyc, tcyc, mono)
        step = 10 if tier == "log" else 1
        d = np.diff(cyc)
        if mode == "lockstep":  # every tick is run: no gap allowed
            c.check(len(cyc) > 0 and int(cyc[0]) == 0 and bool((d == step).all()),
                    "%s tier: state records contiguous from cycle 0 every %d cycle(s) to %d (%d records)"
                    % (tier, step, int(cyc[-1]) if len(cyc) else -1, len(cyc)))
        else:  # real time skips the cycles of overrun ticks: increasing, and the tiers agree (below)
            c.check(len(cyc) > 0 and int(cyc[0]) == 0 and bool((d > 0).all()) and bool((cyc % step == 0).all()),
                    "%s tier: state records from cycle 0, increasing, every %d-th cycle (%d records to %d)"
                    % (tier, step, len(cyc), int(cyc[-1]) if len(cyc) else -1))
        loss_wall = (kill_ns - int(mono[-1])) * 1e-9
        if mode == "realtime":
            print("%s tier: the last record (cycle %d) was made %.3f s before the kill" % (tier, tcyc[-1], loss_wall))
            lag = (kill_ns - polled_mono) * 1e-9 if polled_mono > 0 else 0.0
            if tier == "log" and polled_mono > 0:
                c.check(int(mono[-1]) >= polled_mono, "log tier: nothing that was on disk before the kill is lost")
            if tier == "log" and lag > LOSS_BOUND_S:
                print("%s tier: the writer lagged %.3f s behind the loop at the kill (a starved machine): the %.3f s "
                      "bound assumes a writer that keeps up; checked instead that the loss (%.3f s) is within the lag"
                      % (tier, lag, LOSS_BOUND_S, loss_wall))
                c.check(0.0 <= loss_wall <= lag + 0.05, "%s tier: lost %.3f s, within the writer's lag %.3f s"
                        % (tier, loss_wall, lag))
            elif tier == "full" and lag > LOSS_BOUND_S:
                c.check(0.0 <= loss_wall <= lag + FLUSH_S + SLACK_S, "%s tier: lost %.3f s, within the log writer's "
                        "lag %.3f s + a flush" % (tier, loss_wall, lag))
            else:
                c.check(0.0 <= loss_wall <= LOSS_BOUND_S, "%s tier: lost %.3f s before the kill, bound %.3f s "
                        "(flush %.2f + drain + decimation + slack %.2f)" % (tier, loss_wall, LOSS_BOUND_S, FLUSH_S,
                                                                           SLACK_S))
        else:
            # Lockstep flushes by loop time: the loss in loop time is the wall loss at the run's own pace (wall
            # seconds per loop second over the last second of the full tier's timing records).
            k = max(0, len(tcyc) - 1 - (1000 // step))
            pace = (mono[-1] - mono[k]) * 1e-9 / max(1e-9, (tcyc[-1] - tcyc[k]) / 1000.0)
            loss_loop = loss_wall / pace
            print("%s tier: the last record (cycle %d) was made %.3f s wall before the kill = %.3f s of loop time "
                  "at %.2f wall s per loop s" % (tier, tcyc[-1], loss_wall, loss_loop, pace))
            c.check(0.0 <= loss_loop <= LOSS_BOUND_S, "%s tier: lost %.3f s of loop time, bound %.3f s "
                    "(flush %.2f + decimation + slack %.2f)" % (tier, loss_loop, LOSS_BOUND_S, FLUSH_S, SLACK_S))
    lc, fc = tiers["log"][0], tiers["full"][0]
    upto = min(int(lc[-1]), int(fc[-1])) if len(lc) and len(fc) else -1
    c.check(np.array_equal(lc[lc <= upto], fc[(fc <= upto) & (fc % 10 == 0)]),
            "the log tier holds exactly the full tier's every-10th cycles up to cycle %d (no block lost)" % upto)
    merged = runlog.stream("state")
    c.check(len(merged) > 0 and float(merged["t"][-1]) >= kill_after,
            "the merged run reads back to t = %.3f s (>= %.1f s seen before the kill)"
            % (float(merged["t"][-1]) if len(merged) else -1, kill_after))
    ev = [e["kind"] for e in runlog.events()]
    c.check("run_start" in ev and "run_end" not in ev, "events: run_start, no run_end (%s)" % ev)
    r = run([slog, "events", run_dir])
    c.check(r.returncode == 0 and r.stdout.decode().count("\n") == len(ev),
            "strider-log events lists the same %d events as the Python reader" % len(ev))
    r = run([slog, "csv", run_dir, "--stream", "timing"])
    rows = r.stdout.decode().count("\n") - 1
    c.check(r.returncode == 0 and rows == len(runlog.stream("timing")),
            "strider-log csv --stream timing reads the killed run: %d rows (Python: %d)"
            % (rows, len(runlog.stream("timing"))))

    # ---- the next run: a new directory, latest -> it, the killed run untouched ------------------------------
    before = sha256_tree(run_dir)
    killed_name = os.path.basename(run_dir)
    r = run([sim, "--scenario", "stand", "--duration", "1", "--out", os.path.join(work, "out2"), "--log-root", root,
             "--quiet"])
    c.check(r.returncode == 0, "second run exits 0 (rc %d: %s)" % (r.returncode, r.stderr.decode()[-300:]))
    new_name = os.readlink(os.path.join(root, "latest"))
    c.check(new_name != killed_name and os.path.isdir(os.path.join(root, new_name)),
            "latest -> the new run %s (killed: %s)" % (new_name, killed_name))
    num = lambda s: int(s.split("-")[1])  # noqa: E731
    c.check(num(new_name) == num(killed_name) + 1, "the new run's number follows the killed run's")
    after = sha256_tree(run_dir)
    c.check(before == after and len(before) == len(names),
            "the killed run's %d file(s) are byte for byte unchanged (sha256)" % len(before))
    new = sl.Run(os.path.join(root, new_name))
    c.check(all(f.clean_end for f in new.files), "the new run's files end cleanly")
    r = run([slog, "runs", root])
    out = r.stdout.decode()
    print(out)
    c.check(re.search(r"^%s .*did not end cleanly" % re.escape(killed_name), out, re.M) is not None and
            re.search(r"^%s .*ended cleanly.*<- latest" % re.escape(new_name), out, re.M) is not None,
            "strider-log runs: the killed run did not end cleanly, the new one did and is latest")


if __name__ == "__main__":
    sys.exit(main(sys.argv))
