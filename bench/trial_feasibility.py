#!/usr/bin/env python3
"""How much of the online planner's failure is the problem itself: for each trial of a
spingrasp-evaluate trial CSV (--csv FILE), a cold global search at the trial's own key (`spingrasp
search`, N seeded starts, the mating point as the table's fallback) says whether the key has a feasible
manoeuvre at all. A trial the online planner failed whose key the cold search solves is the online
planner's failure; one whose key it does not solve is (as far as N starts can tell) a hole.

Resumable: trials already in OUT are skipped. Prints a summary when done; asserts nothing.

  bench/trial_feasibility.py --trials docs/evaluations/.../A1-seed101-trials.csv --mode paper \
      --starts 20 --out out/feasibility-A1-101.csv [--only-failed] [--spingrasp build/bin/spingrasp]
"""
import argparse
import csv
import json
import os
import subprocess
import sys
import tempfile


def summarise(rows):
    def count(pred):
        return sum(1 for r in rows if pred(r))
    n = len(rows)
    ok = count(lambda r: r["online_success"] == "1")
    solvable = count(lambda r: int(r["feasible_starts"]) > 0)
    failed_solvable = count(lambda r: r["online_success"] != "1" and int(r["feasible_starts"]) > 0)
    failed_hole = count(lambda r: r["online_success"] != "1" and int(r["feasible_starts"]) == 0)
    ok_hole = count(lambda r: r["online_success"] == "1" and int(r["feasible_starts"]) == 0)
    print(f"{n} trials: online success {ok}; key solvable by the cold search {solvable}")
    print(f"  failed online, key solvable (the online planner's): {failed_solvable}")
    print(f"  failed online, no cold start feasible (a hole at these starts): {failed_hole}")
    print(f"  succeeded online though no cold start was feasible: {ok_hole}")
    for sign, pred in (("spin < 0", lambda r: float(r["spin_deg_s"]) < 0), ("spin >= 0", lambda r: float(r["spin_deg_s"]) >= 0)):
        sub = [r for r in rows if pred(r)]
        print(f"  {sign}: {len(sub)} trials, online {sum(r['online_success'] == '1' for r in sub)}, "
              f"solvable {sum(int(r['feasible_starts']) > 0 for r in sub)}")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--trials", required=True)
    ap.add_argument("--mode", default="paper", help="the trial CSV's mode column to read (paper|extended)")
    ap.add_argument("--starts", type=int, default=20)
    ap.add_argument("--seed", type=int, default=1, help="the cold search's table seed")
    ap.add_argument("--out", required=True)
    ap.add_argument("--only-failed", action="store_true")
    ap.add_argument("--spingrasp", default="build/bin/spingrasp")
    ap.add_argument("--scenario", default="scenarios/reference/scenario.yaml",
                    help="the scenario to search in (another scenario's ceiling at the same keys)")
    args = ap.parse_args()

    trials = [r for r in csv.DictReader(open(args.trials)) if r["mode"] == args.mode]
    if args.only_failed:
        trials = [r for r in trials if r["success"] != "1"]
    done = {}
    # An empty file is a run stopped before its first row: start it afresh (header included).
    if os.path.exists(args.out) and os.path.getsize(args.out) > 0:
        done = {r["trial"]: r for r in csv.DictReader(open(args.out))}
    fields = ["trial", "phi1_deg", "phi2_deg", "phi3_deg", "spin_deg_s", "online_status", "online_success",
              "feasible_starts", "starts", "second_pass", "best_margin"]
    new_file = not os.path.exists(args.out) or os.path.getsize(args.out) == 0
    with open(args.out, "a", newline="") as f:
        w = csv.DictWriter(f, fieldnames=fields)
        if new_file:
            w.writeheader()
            f.flush()
        for i, t in enumerate(trials):
            if t["trial"] in done:
                continue
            with tempfile.NamedTemporaryFile(suffix=".json") as tmp:
                cmd = [args.spingrasp, "--scenario", args.scenario, "search", "--phi", t["phi1_deg"], t["phi2_deg"], t["phi3_deg"],
                       "--spin", t["spin_deg_s"], "--starts", str(args.starts), "--seed", str(args.seed),
                       "--mating-point", "fallback", "--out", tmp.name]
                # exit 1: the search ran and no start was feasible (docs/exit-codes.md)
                rc = subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL).returncode
                if rc not in (0, 1):
                    sys.exit(f"{' '.join(cmd)} exited {rc}")
                d = json.load(open(tmp.name))
            margins = [s["gamma_margin"] for s in d["starts"] if s["feasible"]]
            row = {"trial": t["trial"], "phi1_deg": t["phi1_deg"], "phi2_deg": t["phi2_deg"],
                   "phi3_deg": t["phi3_deg"], "spin_deg_s": t["spin_deg_s"], "online_status": t["status"],
                   "online_success": t["success"], "feasible_starts": d["feasible_count"],
                   "starts": len(d["starts"]), "second_pass": int(bool(d.get("second_pass"))),
                   "best_margin": max(margins) if margins else ""}
            w.writerow(row)
            f.flush()
            done[t["trial"]] = row
            print(f"[{i + 1}/{len(trials)}] trial {t['trial']} online {t['status']}: "
                  f"{row['feasible_starts']}/{row['starts']} feasible", file=sys.stderr, flush=True)
    summarise(list(done.values()))


if __name__ == "__main__":
    main()
