#!/usr/bin/env python3
"""Per-successful-plan figures of spingrasp-evaluate's trial CSVs (--csv FILE), the ones
docs/benchmarks.md quotes: success count, median and p90 of a successful plan's total time, the
median of its solve and validation times, and the median over all trials. Asserts nothing.

  bench/evaluation_stats.py docs/evaluations/2026-12-21-protocol-dense-*-cull-trials.csv
"""
import csv
import statistics
import sys


def quantile(sorted_values, p):
    return sorted_values[min(len(sorted_values) - 1, int(p * len(sorted_values)))] if sorted_values else float("nan")


def main(paths):
    if not paths:
        sys.exit(__doc__)
    for path in paths:
        with open(path) as f:
            rows = list(csv.DictReader(f))
        ok = [r for r in rows if r["success"] == "1"]
        total = sorted(float(r["total_s"]) for r in ok)
        median = lambda key: statistics.median(float(r[key]) for r in ok) if ok else float("nan")
        print("%s: %d trials, %d successful; per successful plan median %.3f s, p90 %.3f s, solve median %.3f s, "
              "validation median %.3f s; all trials median %.3f s"
              % (path, len(rows), len(ok), statistics.median(total) if total else float("nan"), quantile(total, 0.9),
                 median("solve_s"), median("validation_s"),
                 statistics.median(float(r["total_s"]) for r in rows) if rows else float("nan")))


if __name__ == "__main__":
    main(sys.argv[1:])
