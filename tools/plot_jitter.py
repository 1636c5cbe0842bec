#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""Side-by-side loop jitter: strider-jitter's period error (its --json) against cyclictest's wake-up latency (its
--histfile, 1 us bins). Prints both summaries (p50/p99/p99.9/max from the 1 us histograms, nearest rank, whole
microseconds as cyclictest reports them), writes a plot of both histograms and their tail distributions, and ends
with the line `p99 ratio (strider/cyclictest): R`.
usage: tools/plot_jitter.py --strider FILE.json --cyclictest HISTFILE [--out PNG] [--label TEXT]"""
import argparse
import json
import math
import os
import sys


class Hist:
    """1 us bins: counts[i] = samples in [i, i+1) us; `overflow` samples above the tracked range."""

    def __init__(self, counts, overflow, maximum, minimum=None, mean=None):
        self.counts, self.overflow, self.max = counts, overflow, maximum
        self.n = sum(counts) + overflow
        self.min = minimum if minimum is not None else next((i for i, c in enumerate(counts) if c), 0)
        self.mean = mean

    def percentile(self, p):
        """(value in us, True when it fell into the overflow and is only the max, an upper bound)."""
        if self.n == 0:
            return 0.0, False
        if p >= 100:
            return float(self.max), False
        target = max(1, math.ceil(p / 100.0 * self.n))
        seen = 0
        for i, c in enumerate(self.counts):
            seen += c
            if seen >= target:
                return float(i), False
        return float(self.max), True


def read_cyclictest(path):
    counts, stats = [], {}
    with open(path) as f:
        for line in f:
            line = line.strip()
            if not line:
                continue
            if line.startswith("#"):
                if ":" in line:
                    key, _, val = line[1:].partition(":")
                    stats[key.strip()] = val.strip()
                continue
            parts = line.split()
            if len(parts) < 2:
                continue
            b, c = int(parts[0]), int(parts[1])
            if b >= len(counts):
                counts.extend([0] * (b + 1 - len(counts)))
            counts[b] += c
    if not counts:
        sys.exit(f"plot_jitter: no histogram lines in cyclictest file '{path}'")

    def num(key, default=0):
        v = stats.get(key, "").split()
        return int(v[0]) if v and v[0].lstrip("-").isdigit() else default

    overflow = num("Histogram Overflows")
    maximum = num("Max Latencies", default=len(counts) - 1)
    return Hist(counts, overflow, maximum, minimum=num("Min Latencies", None), mean=num("Avg Latencies", None))


def read_strider(path):
    with open(path) as f:
        j = json.load(f)
    pe = j["period_error_us"]
    h = pe["histogram"]
    hist = Hist(h["counts"], h["overflow"], pe["max"], minimum=pe["min"], mean=pe["mean"])
    return j, hist


def fmt(h, p):
    v, over = h.percentile(p)
    return (">=" if over else "") + f"{v:.0f}"


def summary(name, h):
    mean = f", mean {h.mean:.0f}" if h.mean is not None else ""
    return (f"{name:<15} p50 {fmt(h, 50):>6}  p99 {fmt(h, 99):>6}  p99.9 {fmt(h, 99.9):>6}  max {h.max:>8.0f} us"
            f"  (n {h.n}, min {h.min:.0f}{mean})")


def plot(out, strider, cyc, label):
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("plot_jitter: matplotlib is not installed (python3-matplotlib): no plot")
        return
    top = max(strider.percentile(99.9)[0], cyc.percentile(99.9)[0], 50.0) * 1.5
    top = int(min(top, max(len(strider.counts), len(cyc.counts))))
    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(10, 8))
    for h, name, color in ((cyc, "cyclictest latency", "tab:gray"), (strider, "strider-jitter period error",
                                                                      "tab:blue")):
        xs = list(range(min(top, len(h.counts))))
        ax1.step(xs, [h.counts[i] for i in xs], where="post", color=color, label=name, alpha=0.85)
        for p, style in ((50, ":"), (99, "--")):
            v, _ = h.percentile(p)
            ax1.axvline(v, color=color, linestyle=style, linewidth=1)
        # Tail: fraction of samples at or above x (the overflow counts at the tracked range's end).
        above, tail = h.n, []
        for c in h.counts:
            tail.append(above / h.n if h.n else 0.0)
            above -= c
        xs2 = list(range(len(tail)))
        ax2.step(xs2, tail, where="post", color=color, label=name)
    ax1.set_yscale("log")
    ax1.set_xlim(0, top)
    ax1.set_xlabel("latency / period error [us] (1 us bins; dotted p50, dashed p99)")
    ax1.set_ylabel("samples")
    ax1.legend()
    ax1.set_title(label)
    ax2.set_xscale("log")
    ax2.set_yscale("log")
    ax2.set_xlabel("latency / period error [us]")
    ax2.set_ylabel("fraction >= x")
    ax2.grid(True, which="both", alpha=0.3)
    ax2.legend()
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    print(f"plot: {out}")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--strider", required=True, help="strider-jitter --json output")
    ap.add_argument("--cyclictest", required=True, help="cyclictest --histfile output (-h US)")
    ap.add_argument("--out", default="", help="PNG to write (default: none)")
    ap.add_argument("--label", default="loop jitter", help="plot title")
    a = ap.parse_args()
    for path in (a.strider, a.cyclictest):
        if not os.path.isfile(path):
            sys.exit(f"plot_jitter: no such file '{path}'")
    j, strider = read_strider(a.strider)
    cyc = read_cyclictest(a.cyclictest)
    pr = j["privileges"]
    ct = j["compute_us"]
    print(summary("cyclictest", cyc))
    print(summary("strider-jitter", strider))
    print(f"strider-jitter: hal {j['hal']}, {j['ticks']} ticks, overruns {j['overruns']} "
          f"(skipped periods {j['skipped_periods']}), compute p50 {ct['p50']:.0f} p99 {ct['p99']:.0f} "
          f"max {ct['max']:.0f} us, rt_heap_allocations {j['rt_heap_allocations']}; {pr['describe']}")
    if a.out:
        plot(a.out, strider, cyc, a.label)
    s99, s_over = strider.percentile(99)
    c99, c_over = cyc.percentile(99)
    if c99 <= 0:
        print("p99 ratio (strider/cyclictest): nan")
        return 0
    note = ""
    if s_over or c_over:
        note = "  (a p99 lies beyond the histogram range: its max was used)"
        print(f"plot_jitter: warning:{note}")
    print(f"p99 ratio (strider/cyclictest): {s99 / c99:.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
