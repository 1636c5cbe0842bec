#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""[logs] A full disk during a walk, at the process level: strider-sim walks (lockstep, 12 s) with RLIMIT_FSIZE at
LIMIT bytes (set in the child by preexec_fn; unprivileged, unlike a tmpfs). Every file the process writes is limited:
summary.json (~3 KB), footsteps.csv and the solve tables fit, the flight log's segment and log.csv do not, so the
log's writes fail with EFBIG mid-walk (SIGXFSZ is ignored by the writer).

Two runs:
  every-tick  the sim's default (--log-rate-hz 0): the log tier itself hits the limit at ~4.5 s;
  robot       the robot's settings (--log-rate-hz 100): the full-rate tier hits it, is switched off, and the
              decimated log tier (~60 KB) holds the whole walk.
Asserted: exit code 0 (no crash, no signal), the walk completes (sim_time_s = 12 s, fell = false),
rt_heap_allocations == 0, the degradation is counted in summary.json's log section (state degraded, write_errors,
blocks_lost, records_lost, first_loss_t_s, last_error naming EFBIG) and printed; every record is either written or
counted as lost (robot: the full-rate tier, once off, is flagged full_rate_tier_off); what reached the disk reads back (header, no bad block) up to the loss.

usage: full_disk_walk_test.py SOURCE_DIR STRIDER_SIM STRIDER_LOG WORK_DIR"""
import json
import os
import resource
import shutil
import subprocess
import sys

import numpy as np

from log_test_support import Checks, import_reader

LIMIT = 1 << 20  # bytes per file
DURATION_S = 12.0  # the walk scenario's
FLUSH_S = 1.0


def limited():
    resource.setrlimit(resource.RLIMIT_FSIZE, (LIMIT, LIMIT))


def main(argv):
    if len(argv) != 5:
        print(__doc__, file=sys.stderr)
        return 2
    src, sim, slog, work = argv[1:]
    sl = import_reader(src)
    c = Checks("full_disk_walk_test")
    shutil.rmtree(work, ignore_errors=True)
    for variant, rate in (("every-tick", "0"), ("robot", "100")):
        c.name = "full_disk_walk_test[%s]" % variant
        out = os.path.join(work, variant)
        cmd = [sim, "--scenario", "walk", "--out", out, "--log-rate-hz", rate, "--quiet"]
        print("$ (RLIMIT_FSIZE=%d) %s" % (LIMIT, " ".join(cmd)))
        p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, timeout=50, preexec_fn=limited)
        text = p.stdout.decode(errors="replace") + p.stderr.decode(errors="replace")
        print(text.strip())
        c.check(p.returncode == 0, "exit code 0 (got %d%s)" % (p.returncode, ": killed by a signal"
                                                               if p.returncode < 0 else ""))
        try:
            with open(os.path.join(out, "summary.json")) as f:
                s = json.load(f)
        except (OSError, ValueError) as e:
            c.check(False, "summary.json readable (%s)" % e)
            continue
        lg = s["log"]
        print("summary.json log: %s" % json.dumps(lg))
        c.check(abs(s["sim_time_s"] - DURATION_S) < 1e-6 and s["fell"] is False,
                "the walk completes: sim_time_s %.3f, fell %s" % (s["sim_time_s"], s["fell"]))
        c.check(s["rt_heap_allocations"] == 0, "rt_heap_allocations == 0 (%d)" % s["rt_heap_allocations"])
        c.check(lg["state"] == "degraded", "log.state == degraded (%s)" % lg["state"])
        c.check(lg["write_errors"] >= 1 and lg["blocks_lost"] >= 1 and lg["records_lost"] >= 1,
                "losses counted: write_errors %d, blocks_lost %d, records_lost %d"
                % (lg["write_errors"], lg["blocks_lost"], lg["records_lost"]))
        c.check(0.0 < lg["first_loss_t_s"] < DURATION_S, "log.first_loss_t_s mid-walk (%.3f)" % lg["first_loss_t_s"])
        c.check("File too large" in lg["last_error"], "log.last_error names EFBIG ('%s')" % lg["last_error"])
        c.check("flight log degraded" in text, "the degradation is printed")
        c.check(lg["ticks"] == int(DURATION_S * 1000) + 1, "the writer got every tick (%d)" % lg["ticks"])
        if variant == "every-tick":  # every record is written or counted: the 4 per-tick streams at least
            per_tick = 4 * lg["ticks"]  # state truth joints timing
            c.check(lg["records_written"] + lg["records_lost"] >= per_tick,
                    "records written + lost = %d >= %d produced" % (lg["records_written"] + lg["records_lost"],
                                                                    per_tick))
        # (robot: once the full-rate tier is off it takes no records; full_rate_tier_off says so, checked below)
        sfl = sorted(n for n in os.listdir(out) if n.endswith(".sfl"))
        for n in sfl:
            size = os.path.getsize(os.path.join(out, n))
            f = sl.LogFile(os.path.join(out, n))
            c.check(size <= LIMIT and f.schema is not None and f.bad_blocks == 0 and f.resyncs == 0,
                    "%s: %d B <= limit, header intact, no bad block, no resync" % (n, size))
        log_run = sl.Run(os.path.join(out, "log-000000.sfl"))
        st = log_run.stream("state")
        cyc = st["cycle"].astype(np.int64)
        step = 1 if rate == "0" else 10
        c.check(len(cyc) > 0 and int(cyc[0]) == 0 and bool((np.diff(cyc) == step).all()),
                "log tier: contiguous from cycle 0 to %d" % (int(cyc[-1]) if len(cyc) else -1))
        if variant == "every-tick":
            last_t = float(st["t"][-1])
            c.check(lg["first_loss_t_s"] - FLUSH_S - 0.1 <= last_t <= lg["first_loss_t_s"],
                    "the log on disk runs to %.3f s, within flush_s of the first loss at %.3f s"
                    % (last_t, lg["first_loss_t_s"]))
            c.check(not lg["full_rate_tier"], "no full-rate tier at --log-rate-hz 0")
            c.check("cannot write the CSV: File too large" in text, "log.csv's failure is reported, not fatal")
        else:
            c.check(lg["full_rate_tier"] and lg["full_rate_tier_off"],
                    "the full-rate tier gave up first (full_rate_tier_off)")
            c.check(int(cyc[-1]) == int(DURATION_S * 1000), "the decimated log tier holds the whole walk (to %d)"
                    % int(cyc[-1]))
            c.check(sl.LogFile(os.path.join(out, "log-000000.sfl")).clean_end, "the log tier ends cleanly")
            r = subprocess.run([slog, "info", out], stdout=subprocess.PIPE, stderr=subprocess.PIPE)
            c.check(r.returncode == 0 and b"0 bad block(s)" in r.stdout, "strider-log info reads the run")
    return c.done()


if __name__ == "__main__":
    sys.exit(main(sys.argv))
