#!/usr/bin/env python3
"""Re-simulates every entry of a look-up entry file (spingrasp-table export) with `spingrasp simulate`
(the dense validator, 100 Hz) and prints what the requirements ask of the plans: how many entries are
still feasible, the Servicer's attitude change (median, p90, max) and the largest joint speed, by spin
sign. An independent look at a table's entries: their key, p1, p3 and mating point go through the
simulator and validator again, nothing is read from the table's own figures. Asserts nothing.

  bench/entry_figures.py --entries scenarios/rim-top/tables/protocol-dense-s10-seed5-mpf.json \
      --scenario scenarios/rim-top/scenario.yaml [--every 1] [--spingrasp build/bin/spingrasp]
"""
import argparse
import json
import os
import platform
import re
import statistics
import subprocess
import sys
import tempfile


def quantile(values, q):
    values = sorted(values)
    return values[min(len(values) - 1, int(q * len(values)))] if values else float("nan")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--entries", required=True)
    ap.add_argument("--scenario", required=True)
    ap.add_argument("--every", type=int, default=1, help="re-simulate every N-th entry")
    ap.add_argument("--spingrasp", default="build/bin/spingrasp")
    args = ap.parse_args()

    with open(args.entries) as f:
        entries = json.load(f).get("entries", [])
    if not entries:
        sys.exit(f"{args.entries}: no entries found")
    entries = entries[:: args.every]
    cpu = next((l.split(":", 1)[1].strip() for l in open("/proc/cpuinfo") if l.startswith("model name")), "?")
    print(f"# entry_figures: {args.entries}, scenario {args.scenario}; {len(entries)} entries; {cpu}, {os.cpu_count()} cores; {platform.node()}")
    rows = []
    for i, e in enumerate(entries):
        phi1, phi2, phi3, spin = e["key"]
        s = e["start"]
        params = {"phi_deg": [phi1, phi2, phi3], "spin_deg_s": spin, "p1": s["p1"], "p3": s["p3"]}
        if s.get("mating_point") is not None:
            params["mating_point"] = s["mating_point"]
        with tempfile.NamedTemporaryFile("w", suffix=".json", delete=False) as tmp:
            json.dump(params, tmp)
        out = subprocess.run([args.spingrasp, "--scenario", args.scenario, "simulate", "--params", tmp.name],
                             capture_output=True, text=True)
        os.unlink(tmp.name)
        text = out.stdout + out.stderr
        feasible = re.search(r"validation: feasible", text) is not None
        turn = re.search(r"base rotation ([0-9.eE+-]+) deg", text)
        speed = re.search(r"max speed ([0-9.eE+-]+) rad/s", text)
        if turn is None or speed is None:
            sys.exit(f"entry {e['key']}: no validation figures in the output of spingrasp simulate:\n{text}")
        rows.append((spin, feasible, float(turn.group(1)), float(speed.group(1))))
        print(f"[{i + 1}/{len(entries)}] {e['key']}: {'feasible' if feasible else 'INFEASIBLE'}, base turn "
              f"{float(turn.group(1)):.1f} deg", file=sys.stderr, flush=True)
    for label, pick in (("all", lambda r: True), ("spin < 0", lambda r: r[0] < 0), ("spin >= 0", lambda r: r[0] >= 0)):
        sub = [r for r in rows if pick(r)]
        if not sub:
            continue
        turns = [r[2] for r in sub]
        print(f"{label}: {sum(r[1] for r in sub)} of {len(sub)} entries feasible on re-simulation; base turn median "
              f"{statistics.median(turns):.1f} deg, p90 {quantile(turns, 0.9):.1f}, max {max(turns):.1f}; joint speed max "
              f"{max(r[3] for r in sub):.2f} rad/s")


if __name__ == "__main__":
    main()
