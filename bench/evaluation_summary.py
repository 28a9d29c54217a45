#!/usr/bin/env python3
"""Success rates of spingrasp-evaluate trial CSVs (--csv FILE) over several seeds, as the evaluation
figures in docs/benchmarks.md give them: per mode, the successes of all trials with a 95% Wilson
interval, the spread over the files (one file per trial seed), by spin sign, the median and p90 of a
trial's total time (failures included), how many successes were re-checked and passed, the median
distance to the entry used, and the failures by status and by the check named in their message.
Asserts nothing; reads only the CSVs.

  bench/evaluation_summary.py out/eval-seed*/trials.csv
"""
import collections
import csv
import math
import re
import statistics
import sys


def wilson(k, n, z=1.96):
    if n == 0:
        return float("nan"), float("nan")
    p = k / n
    d = 1 + z * z / n
    c = (p + z * z / (2 * n)) / d
    h = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / d
    return c - h, c + h


def quantile(values, p):
    v = sorted(values)
    return v[min(len(v) - 1, int(p * len(v)))] if v else float("nan")


def failed_check(message):
    m = re.search(r"max_violation=[^ ]+ \(([a-z_]+)", message)
    if m:
        return m.group(1)
    m = re.search(r"validation: ([^;)]*)", message)
    return m.group(1)[:40] if m else "-"


def main(paths):
    if not paths:
        sys.exit(__doc__)
    by_mode = collections.defaultdict(list)  # mode -> [(file, row)]
    for path in paths:
        with open(path) as f:
            for row in csv.DictReader(f):
                by_mode[row["mode"]].append((path, row))
    for mode, items in sorted(by_mode.items()):
        rows = [r for _, r in items]
        n = len(rows)
        ok = [r for r in rows if r["success"] == "1"]
        lo, hi = wilson(len(ok), n)
        per_file = collections.OrderedDict()
        for path, r in items:
            per_file.setdefault(path, []).append(r["success"] == "1")
        rates = [100.0 * sum(v) / len(v) for v in per_file.values()]
        total = [float(r["total_s"]) for r in rows]
        rechecked = sum(r["rechecked"] == "1" for r in ok)
        recheck_ok = sum(r["recheck_ok"] == "1" for r in ok)
        print("%s: %d of %d trials (%.1f%%, 95%% interval %.1f-%.1f%%) in %d files (per file %s); "
              "per trial median %.3f s, p90 %.3f s; %d of %d successes re-checked, %d passed"
              % (mode, len(ok), n, 100.0 * len(ok) / n, 100 * lo, 100 * hi, len(per_file),
                 ", ".join("%.0f%%" % x for x in rates), statistics.median(total), quantile(total, 0.9),
                 rechecked, len(ok), recheck_ok))
        for sign, pick in (("spin < 0", lambda s: s < 0), ("spin >= 0", lambda s: s >= 0)):
            sub = [r for r in rows if pick(float(r["spin_deg_s"]))]
            k = sum(r["success"] == "1" for r in sub)
            print("  %s: %d of %d (%.0f%%)" % (sign, k, len(sub), 100.0 * k / len(sub) if sub else float("nan")))
        distances = [float(r["key_distance"]) for r in rows if r["status"] != "no-entry"]
        if distances:
            print("  distance to the entry used: median %.2f, p90 %.2f" % (statistics.median(distances),
                                                                        quantile(distances, 0.9)))
        failures = collections.Counter((r["status"], failed_check(r["message"])) for r in rows if r["success"] != "1")
        for (status, check), count in failures.most_common(8):
            print("  failed: %3d %s %s" % (count, status, check))


if __name__ == "__main__":
    main(sys.argv[1:])
