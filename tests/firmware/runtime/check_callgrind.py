#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""Compute budget of one control tick as a deterministic instruction count: runs tick_callgrind_driver under
valgrind --tool=callgrind (collecting only the measured ticks), prints instructions per STAND and WALK tick,
writes them to --json for the README, and fails when a WALK tick exceeds --max-walk (a loose regression bound).
Exit 77 (CTest: skipped) when valgrind is not installed.
usage: check_callgrind.py --driver PATH [--ticks N] [--max-walk INSTR] [--max-stand INSTR] [--json FILE]"""
import argparse
import glob
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile


def parse_dump(path):
    trigger, total = None, None
    with open(path) as f:
        for line in f:
            if line.startswith("desc: Trigger:"):
                trigger = line.split(":", 2)[2].strip()
            m = re.match(r"^(?:summary|totals):\s+(\d+)", line)
            if m:
                total = int(m.group(1))
    return trigger, total


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--driver", required=True)
    ap.add_argument("--ticks", type=int, default=300)
    ap.add_argument("--max-walk", type=float, default=20e6, help="upper bound on instructions per WALK tick")
    ap.add_argument("--max-stand", type=float, default=4e6, help="upper bound on instructions per STAND tick")
    ap.add_argument("--json", default="")
    a = ap.parse_args()
    valgrind = shutil.which("valgrind")
    if valgrind is None:
        print("check_callgrind: valgrind not installed: skipped")
        return 77
    if not os.access(a.driver, os.X_OK):
        sys.exit(f"check_callgrind: --driver '{a.driver}' is not an executable")
    with tempfile.TemporaryDirectory() as d:
        out = os.path.join(d, "callgrind.out")
        cmd = [valgrind, "--tool=callgrind", "--collect-atstart=no", "--instr-atstart=no",
               f"--callgrind-out-file={out}", a.driver, str(a.ticks)]
        p = subprocess.run(cmd, capture_output=True, text=True)
        if p.returncode != 0:
            sys.stderr.write(p.stdout + p.stderr)
            sys.exit(f"check_callgrind: driver failed under callgrind (exit {p.returncode})")
        groups = {}
        for path in glob.glob(out + "*"):
            trigger, total = parse_dump(path)
            for name in ("stand", "walk"):
                if trigger is not None and trigger.endswith(name) and total is not None:
                    groups[name] = total
    if set(groups) != {"stand", "walk"}:
        sys.exit(f"check_callgrind: expected dumps 'stand' and 'walk', got {sorted(groups)}")
    per = {k: v / a.ticks for k, v in groups.items()}
    print(p.stdout.strip())
    print(f"callgrind: {per['walk']:,.0f} instructions per WALK tick, {per['stand']:,.0f} per STAND tick "
          f"(mean of {a.ticks} ticks each; estimator + reference + controller + supervisor, HAL calls null)")
    if a.json:
        with open(a.json, "w") as f:
            json.dump({"ticks": a.ticks, "instructions_per_walk_tick": round(per["walk"]),
                       "instructions_per_stand_tick": round(per["stand"]),
                       "valgrind": subprocess.run([valgrind, "--version"], capture_output=True,
                                                  text=True).stdout.strip()}, f, indent=2)
            f.write("\n")
        print(f"callgrind: written to {a.json}")
    if per["walk"] > a.max_walk:
        print(f"check_callgrind: FAIL: {per['walk']:,.0f} instructions per WALK tick exceeds the bound "
              f"{a.max_walk:,.0f}")
        return 1
    if per["stand"] > a.max_stand:
        print(f"check_callgrind: FAIL: {per['stand']:,.0f} instructions per STAND tick exceeds the bound "
              f"{a.max_stand:,.0f}")
        return 1
    if per["walk"] <= 0 or per["stand"] <= 0:
        print("check_callgrind: FAIL: nothing was collected")
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
