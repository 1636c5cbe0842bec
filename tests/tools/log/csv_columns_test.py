#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""[logs] `strider-log csv` reproduces today's CSV for a paper scenario (walk, push, obstacle).

strider-sim runs SCENARIO (lockstep, its full duration) and writes log.csv / timing.csv from its flight log. Asserted:
  - log.csv's header is exactly the columns of the per-tick CSV before the flight log (LOG_COLUMNS below: the header
    of firmware/runtime/log_sink.cpp at 6ba48dd, what the paper's plots and the viewer read), which is also the list
    of the readers (tools/log/strider_log.py LEGACY_LOG_COLUMNS); timing.csv's likewise;
  - one row per tick (duration * 1000 + 1), every row with that many numeric fields, t == cycle / 1000;
  - `strider-log csv OUT` is byte-identical to log.csv, `strider-log csv OUT --stream timing` to timing.csv;
  - the Python reader writes the same text (write_legacy_csv), so both readers give the same rows;
  - the scenario's content is in it: walk mode rows; obstacle: the obstacle columns are filled.

usage: csv_columns_test.py SOURCE_DIR STRIDER_SIM STRIDER_LOG WORK_DIR SCENARIO"""
import io
import json
import os
import shutil
import subprocess
import sys

from log_test_support import Checks, import_reader, run

LOG_COLUMNS = (
    "t,cycle,mode,faults,est_x,est_y,est_z,roll,pitch,yaw,com_x,com_y,com_z,com_ref_x,com_ref_y,com_ref_z,"
    "lfoot_x,lfoot_y,lfoot_z,rfoot_x,rfoot_y,rfoot_z,stance_l,stance_r,lfoot_ref_x,lfoot_ref_y,lfoot_ref_z,"
    "rfoot_ref_x,rfoot_ref_y,rfoot_ref_z,fz_l,fz_r,mpc_seq,mpc_age,plan_seq,mpc_solved,mpc_iterations,"
    "planner_ran,planner_iterations,planner_clearance,planner_safe,wbc_iterations,wbc_status,"
    "true_x,true_y,true_z,true_com_x,true_com_y,true_com_z,true_lfoot_x,true_lfoot_y,true_lfoot_z,"
    "true_rfoot_x,true_rfoot_y,true_rfoot_z,clearance,obstacles,o0_x,o0_y,o0_z,o1_x,o1_y,o1_z").split(",")
TIMING_COLUMNS = "t,cycle,tick_us,wbc_us,planner_us,mpc_solve_ms".split(",")


def main(argv):
    if len(argv) != 6:
        print(__doc__, file=sys.stderr)
        return 2
    src, sim, slog, work, scenario = argv[1:]
    sl = import_reader(src)
    c = Checks("csv_columns_test[%s]" % scenario)
    shutil.rmtree(work, ignore_errors=True)
    out = os.path.join(work, scenario)
    r = run([sim, "--scenario", scenario, "--out", out, "--quiet"], timeout=50)
    if not c.check(r.returncode == 0, "strider-sim exits 0 (rc %d: %s)" % (r.returncode, r.stderr.decode()[-300:])):
        return c.done()
    with open(os.path.join(out, "summary.json")) as f:
        duration = json.load(f)["sim_time_s"]
    with open(os.path.join(out, "log.csv"), "rb") as f:
        log_csv = f.read()
    with open(os.path.join(out, "timing.csv"), "rb") as f:
        timing_csv = f.read()

    lines = log_csv.decode().split("\n")
    header = lines[0].split(",")
    c.check(header == LOG_COLUMNS, "log.csv header: exactly the %d documented columns%s" % (
        len(LOG_COLUMNS), "" if header == LOG_COLUMNS else " (got %s)" % sorted(set(header) ^ set(LOG_COLUMNS))))
    c.check(list(sl.LEGACY_LOG_COLUMNS) == LOG_COLUMNS, "strider_log.LEGACY_LOG_COLUMNS is that list")
    c.check(timing_csv.decode().split("\n")[0].split(",") == TIMING_COLUMNS, "timing.csv header: %s" %
            ",".join(TIMING_COLUMNS))
    rows = [x for x in lines[1:] if x]
    ticks = int(round(duration * 1000)) + 1
    c.check(len(rows) == ticks, "log.csv: one row per tick (%d rows, %d ticks)" % (len(rows), ticks))
    bad = None
    mode_i, obs_i, o0x_i = header.index("mode"), header.index("obstacles"), header.index("o0_x")
    modes, max_obs, o0x = set(), 0, 0.0
    for n, line in enumerate(rows, 2):
        v = line.split(",")
        try:
            x = [float(a) for a in v]
        except ValueError:
            bad = "line %d: a field is not a number" % n
            break
        if len(v) != len(LOG_COLUMNS) or abs(x[0] - x[1] / 1000.0) > 5e-7:
            bad = "line %d: %d fields, t %s cycle %s" % (n, len(v), v[0], v[1])
            break
        modes.add(int(x[mode_i]))
        max_obs = max(max_obs, int(x[obs_i]))
        o0x = max(o0x, abs(x[o0x_i]))
    c.check(bad is None, "every row: %d numeric fields, t == cycle / 1000%s" % (len(LOG_COLUMNS),
                                                                             "" if bad is None else " (%s)" % bad))
    c.check(3 in modes, "rows in walk mode (modes %s)" % sorted(modes))
    if scenario == "obstacle":
        c.check(max_obs >= 1 and o0x > 0.0, "obstacle columns filled (max obstacles %d, max |o0_x| %.3f)"
                % (max_obs, o0x))

    r = run([slog, "csv", out])
    c.check(r.returncode == 0 and r.stdout == log_csv, "strider-log csv OUT is byte-identical to log.csv "
            "(%d vs %d bytes%s)" % (len(r.stdout), len(log_csv), first_difference(r.stdout, log_csv)))
    r = run([slog, "csv", out, "--stream", "timing"])
    c.check(r.returncode == 0 and r.stdout == timing_csv, "strider-log csv OUT --stream timing is byte-identical "
            "to timing.csv (%d vs %d bytes)" % (len(r.stdout), len(timing_csv)))
    buf = io.StringIO()
    sl.write_legacy_csv(sl.open_run(out), buf)
    py = buf.getvalue().encode()
    c.check(py == log_csv, "the Python reader writes the same rows (%d vs %d bytes%s)" % (
        len(py), len(log_csv), first_difference(py, log_csv)))
    return c.done()


def first_difference(a, b):
    if a == b:
        return ""
    la, lb = a.split(b"\n"), b.split(b"\n")
    for i, (x, y) in enumerate(zip(la, lb)):
        if x != y:
            return "; first difference at line %d: %r vs %r" % (i + 1, x[:120], y[:120])
    return "; one is a prefix of the other"


if __name__ == "__main__":
    sys.exit(main(sys.argv))
