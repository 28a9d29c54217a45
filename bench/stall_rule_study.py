#!/usr/bin/env python3
"""What a stall rule (StallRule, planner/solver/solver.h) would cost and save, from the Ipopt
histories that `region_scan run --trace FILE` records (one row per start and solve, rule off).

For each rule it replays the rule on every recorded stage-1 history (and, if given, stage 2's):
where the rule stops a solve, the rest of that solve and every later solve of the start are saved
(by the solve's own time per iteration), and a start the validator called feasible is lost. The stop
decision is exact (Ipopt's iterates up to the stop are the same with the rule on); the time saved is
an estimate. Prints one line per rule: feasible starts lost, grid points still with a feasible
start, share of the recorded solve time saved.

  bench/stall_rule_study.py docs/scans/stall-trace-seed2.*.csv.gz [--rules "W,R,T[/W,R,T] ..."]
"""
import argparse
import csv
import gzip
import sys


def read_traces(paths):
    starts = {}
    for path in paths:
        opener = gzip.open if path.endswith(".gz") else open
        with opener(path, "rt") as f:
            for r in csv.DictReader(f):
                key = (r["phi1"], r["phi2"], r["phi3"], r["spin"], r["start"])
                starts.setdefault(key, {})[r["stage"]] = r
    return starts


def stop_at(history, rule):
    """Number of history entries when the rule stops the solve (None: it never does)."""
    if rule is None:
        return None
    w, reduction, floor = rule
    for n in range(w + 1, len(history) + 1):
        before, recent = min(history[: n - w]), min(history[n - w : n])
        if recent > floor and recent > reduction * before:
            return n
    return None


def study(starts, stage1_rule, stage2_rule):
    saved = lost = 0.0
    points = set()
    for key, solves in starts.items():
        feasible = solves["stage1"]["feasible"] == "1"
        stopped = False
        for stage, later, rule in (("stage1", ("stage2", "stabilisation"), stage1_rule),
                                   ("stage2", ("stabilisation",), stage2_rule)):
            if stage not in solves:
                continue
            h = [float(x) for x in solves[stage]["history"].split()]
            n = stop_at(h, rule)
            if n is None or n >= len(h):
                continue
            saved += float(solves[stage]["seconds"]) * (len(h) - n) / len(h)
            saved += sum(float(solves[s]["seconds"]) for s in later if s in solves)
            stopped = True
            break
        lost += feasible and stopped
        if feasible and not stopped:
            points.add(key[:4])
    return int(lost), len(points), saved


def parse_rule(text):
    if text in ("off", "-"):
        return None
    w, r, t = text.split(",")
    return int(w), float(r), float(t)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("traces", nargs="+")
    ap.add_argument("--rules", default="off 40,0.9,0.1 30,0.9,0.1 25,0.9,0.1 30,0.99,0.1 30,0.9,0.1/30,0.9,0.001",
                    help="space-separated STAGE1[/STAGE2] rules, each off or W,REDUCTION,INFEASIBILITY")
    a = ap.parse_args()
    starts = read_traces(a.traces)
    if not starts:
        sys.exit("no trace rows in " + " ".join(a.traces))
    total = sum(float(s[x]["seconds"]) for s in starts.values() for x in s)
    feasible = sum(s["stage1"]["feasible"] == "1" for s in starts.values())
    print(f"# {len(starts)} starts, {feasible} feasible, {total:.0f} s of recorded solve time")
    for spec in a.rules.split():
        parts = spec.split("/")
        r1 = parse_rule(parts[0])
        r2 = parse_rule(parts[1]) if len(parts) > 1 else None
        lost, points, saved = study(starts, r1, r2)
        print(f"stage 1 {parts[0]:>13} stage 2 {parts[1] if len(parts) > 1 else 'off':>13}: "
              f"lost {lost} of {feasible} feasible, {points} points with one, saved {100 * saved / total:.0f}%")


if __name__ == "__main__":
    main()
