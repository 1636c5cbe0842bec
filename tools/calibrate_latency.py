#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""Calibrates lockstep's latency models on measured solves, and checks a model against them.

Reads every mpc_solves.csv and planner_solves.csv under the given directories (strider-sim writes them in lockstep:
one row per MPC / planner solve with its wall-clock time, its deterministic work and the latency the run modelled),
skips each run's first MPC solve (the cold initialisation while standing), and prints:
  - the coverage of the models the runs used (share of solves whose measured time <= modelled latency);
  - a fitted model: per-unit costs by least squares on the work counters, the fixed part raised until the
    measured time is <= the model for the --coverage share of the solves, as a params YAML snippet.

  tools/calibrate_latency.py DIR... [--coverage 0.995] [--json FILE]
"""
import argparse
import csv
import json
import os
import sys

import numpy as np


def tables(dirs, name):
    rows = []
    for d in dirs:
        if not os.path.isdir(d):
            sys.exit("calibrate_latency: %s: not a directory" % d)
        for root, _, files in os.walk(d):
            if name in files:
                with open(os.path.join(root, name), newline="") as f:
                    run = list(csv.DictReader(f))
                if name == "mpc_solves.csv":
                    run = run[1:]  # cold initialisation
                rows.extend(run)
    return rows


def fit(wall, features, coverage):
    """Least squares of wall on features (non-negative slopes), then the fixed part lifted to the coverage."""
    x = np.column_stack([np.ones(len(wall))] + features)
    coef, *_ = np.linalg.lstsq(x, wall, rcond=None)
    slopes = np.maximum(coef[1:], 0.0)
    resid = wall - sum(s * f for s, f in zip(slopes, features))
    fixed = float(np.quantile(resid, coverage))
    model = fixed + sum(s * f for s, f in zip(slopes, features))
    return fixed, [float(s) for s in slopes], float(np.mean(wall <= model + 1e-12))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("dirs", nargs="+", help="run or campaign directories")
    ap.add_argument("--coverage", type=float, default=0.995, help="share of solves the fitted model must cover")
    ap.add_argument("--json", help="also write the result here")
    a = ap.parse_args()
    if not 0.5 <= a.coverage < 1.0:
        sys.exit("calibrate_latency: --coverage must be in [0.5, 1) (got %g)" % a.coverage)
    result = {}
    m = tables(a.dirs, "mpc_solves.csv")
    if m:
        wall = np.array([float(r["wall_ms"]) for r in m])
        modelled = np.array([float(r["modelled_ms"]) for r in m])
        it = np.array([float(r["iterations"]) for r in m])
        extra = np.maximum(np.array([float(r["factorizations"]) for r in m]) - it, 0.0)
        fixed, (b, c), cov = fit(wall, [it, extra], a.coverage)
        result["mpc"] = {
            "solves": len(m), "wall_ms_p50": float(np.median(wall)), "wall_ms_p99": float(np.quantile(wall, 0.99)),
            "wall_ms_max": float(wall.max()), "capped": sum(r["outcome"] == "capped" for r in m),
            "coverage_of_run_model": float(np.mean(wall <= modelled)), "exceeded_run_model": int(np.sum(wall > modelled)),
            "fit": {"latency_fixed_ms": round(fixed, 3), "latency_per_iteration_ms": round(b, 3),
                    "latency_per_factorization_ms": round(c, 3), "coverage": cov}}
    p = tables(a.dirs, "planner_solves.csv")
    if p:
        wall = np.array([float(r["wall_us"]) for r in p])
        modelled = np.array([float(r["modelled_us"]) for r in p])
        it = np.array([float(r["iterations"]) for r in p])
        inner = np.array([float(r["inner_iterations"]) for r in p])
        fixed, (b, c), cov = fit(wall, [it, inner], a.coverage)
        result["planner"] = {
            "solves": len(p), "wall_us_p50": float(np.median(wall)), "wall_us_p99": float(np.quantile(wall, 0.99)),
            "wall_us_max": float(wall.max()), "coverage_of_run_model": float(np.mean(wall <= modelled)),
            "exceeded_run_model": int(np.sum(wall > modelled)),
            "fit": {"latency_fixed_us": round(fixed, 1), "latency_per_iteration_us": round(b, 2),
                    "latency_per_inner_us": round(c, 2), "coverage": cov}}
    if not result:
        sys.exit("calibrate_latency: no mpc_solves.csv or planner_solves.csv under %s (lockstep strider-sim runs "
                 "write them)" % " ".join(a.dirs))
    for k, v in result.items():
        print("%s: %d solves; measured p50 %.3g, p99 %.3g, max %.3g; the runs' model covered %.2f %% (%d above it)"
              % (k, v["solves"], *[v[x] for x in v if x.startswith("wall_")], 100 * v["coverage_of_run_model"],
                 v["exceeded_run_model"]))
        print("  fitted (covers %.2f %%):" % (100 * v["fit"]["coverage"]))
        print("    %s:" % k)
        for f, x in v["fit"].items():
            if f != "coverage":
                print("      %s: %g" % (f, x))
    if a.json:
        with open(a.json, "w") as f:
            json.dump(result, f, indent=1)


if __name__ == "__main__":
    main()
