#!/usr/bin/env python3
"""What stops the starts of `spingrasp search` runs, by spin sign.

Reads search JSON files (one grid point each, as `spingrasp search --out F` writes them) and prints
1. per grid point: feasible starts of the first pass (the Observation Point) and of the fallback's
   second pass (the mating point free), and whether the point has an entry;
2. per spin sign: the failed starts by what blocked them. A start that reached the validator is
   classified by the validator's first violation (its kind and, for a distance, the pair); one whose
   approach solve ended unconverged without a feasible point by the solver's worst constraint row at
   its end (the last stage that ran).

  python3 bench/spin_sign_blockers.py build/spinsign/runs/*.json
"""
import collections
import json
import re
import sys

BODY = r"(arm_link_\d|gripper|servicer_bus|servicer_wing_pos|servicer_wing_neg|target_bus|target_ring|target_panel_pos|target_panel_neg)"
PAIR = re.compile(BODY + r"(?:, | and |/| - )" + BODY)


def phase_of(text):
    # The reference's clock: approach [0, 10] s, tracking to 12.5 s (its extension to 14.5 s), then the
    # stabilisation; the validator names the time of a violation.
    if text.startswith("stabilisation"):
        return "stabilisation"
    m = re.match(r"t=(-?\d+(?:\.\d+)?)", text)
    if not m:
        return "?"
    t = float(m.group(1))
    return "approach" if t <= 10.0 else "tracking" if t <= 12.5 else "stabilisation"


def classify(start):
    validation = start.get("validation", "")
    if validation:
        m = re.search(r"first violation: (.*)$", validation)
        if not m:
            return ("validated", "no violation named", "")
        v = m.group(1)
        pair = PAIR.search(v)
        if pair:
            return ("validator", "distance " + "/".join(sorted(pair.groups())), phase_of(v))
        kind = re.sub(r"[-+]?\d[\d.e+-]*", "#", v)
        return ("validator", kind[:70], phase_of(v))
    report = start.get("solver_report", "")
    worst = re.findall(r"max_violation=\S+ \(([^)]*)\)", report)
    status = start.get("approach_status", "?")
    if not worst:
        return ("solver " + status, "no row named", "")
    row = worst[-1]
    pair = PAIR.search(row)
    if pair:
        where = "tracking" if "track" in row else "servicer manoeuvre" if "servicer_maneuver" in row else "approach"
        return ("solver " + status, "distance " + "/".join(sorted(pair.groups())), where)
    return ("solver " + status, re.sub(r"\[[^]]*\]", "[.]", row), "tracking" if "track" in row else "approach")


def main(paths):
    per_point = []
    blockers = collections.defaultdict(collections.Counter)
    pairs = collections.defaultdict(collections.Counter)
    totals = collections.defaultdict(lambda: [0, 0])
    for path in paths:
        with open(path) as f:
            r = json.load(f)
        g = r["grid_point"]
        spin = g["spin_deg_s"]
        sign = "+" if spin > 0 else "-" if spin < 0 else "0"
        n = r.get("starts_per_pass") or len([s for s in r["starts"] if s["start_index"] < 10])
        first = [s for s in r["starts"] if s["start_index"] < n]
        second = [s for s in r["starts"] if s["start_index"] >= n]
        f1 = sum(s["feasible"] for s in first)
        f2 = sum(s["feasible"] for s in second)
        per_point.append((g["phi1_deg"], g["phi2_deg"], g["phi3_deg"], spin, f1, len(first), f2, len(second)))
        for s in r["starts"]:
            passname = "OP" if s["start_index"] < n else "MP"
            totals[(sign, passname)][0] += s["feasible"]
            totals[(sign, passname)][1] += 1
            if s["feasible"]:
                continue
            source, what, phase = classify(s)
            blockers[(sign, passname)][(source, what, phase)] += 1
            if what.startswith("distance"):
                pairs[(sign, passname)][what[len("distance "):]] += 1
    print("| phi1 | phi2 | phi3 | spin | feasible (Observation Point) | feasible (mating point, fallback) | entry |")
    print("|---|---|---|---|---|---|---|")
    for p in sorted(per_point, key=lambda x: (x[0], x[1], x[2], -x[3])):
        second = f"{p[6]}/{p[7]}" if p[7] else "not run"
        print(f"| {p[0]:g} | {p[1]:g} | {p[2]:g} | {p[3]:+g} | {p[4]}/{p[5]} | {second} | {'yes' if p[4] + p[6] else 'no'} |")
    print()
    for key in sorted(totals):
        f, t = totals[key]
        print(f"spin {key[0]}, {key[1]} pass: {f}/{t} starts feasible")
    for key in sorted(blockers):
        print(f"\n### failed starts, spin {key[0]}, {key[1]} pass")
        print("| count | decided by | what | phase |")
        print("|---|---|---|---|")
        for (source, what, phase), c in blockers[key].most_common():
            print(f"| {c} | {source} | {what} | {phase} |")
    for key in sorted(pairs):
        print(f"\n### distance blockers by pair, spin {key[0]}, {key[1]} pass")
        for pair, c in pairs[key].most_common():
            print(f"  {c:3d}  {pair}")


if __name__ == "__main__":
    main(sys.argv[1:])
