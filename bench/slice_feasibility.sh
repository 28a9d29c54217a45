#!/usr/bin/env bash
# How many keys of one spin slice of the protocol's region have a feasible manoeuvre, for a scenario
# (or a copy of one with a value changed): `spingrasp search` at each of the 64 keys phi1 30-60 step
# 10, phi2 0-45 step 15, phi3 0-45 step 15 deg (the protocol-dense grid's keys), N starts from the
# Observation Point (no mating-point pass, so a variant of the scenario is judged on its own approach),
# one process at a time. Prints the keys with a feasible start, the feasible starts and their base
# turn (median, p90, max), with the machine and settings. Resumable: keys already in OUT_DIR are kept.
#
#   bench/slice_feasibility.sh --scenario Y --spin S [--starts 4] [--seed 11] --out OUT_DIR
#   then, for what blocked the failed starts: python3 bench/spin_sign_blockers.py OUT_DIR/*.json
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
scenario="" spin="" starts=4 seed=11 out="" bin="${SPINGRASP_BIN_DIR:-$here/build/bin}"
usage() { sed -n '2,11p' "$0" | sed 's/^# \{0,1\}//'; }
while [ $# -gt 0 ]; do
  case "$1" in
    --scenario) scenario=$2; shift 2 ;;
    --spin) spin=$2; shift 2 ;;
    --starts) starts=$2; shift 2 ;;
    --seed) seed=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    -h|--help) usage; exit 0 ;;
    *) echo "slice_feasibility.sh: unknown argument '$1' (--help)" >&2; exit 2 ;;
  esac
done
[ -n "$scenario" ] && [ -n "$spin" ] && [ -n "$out" ] || { echo "slice_feasibility.sh: --scenario, --spin and --out are required (--help)" >&2; exit 2; }
[ -f "$scenario" ] || { echo "slice_feasibility.sh: no scenario file '$scenario'" >&2; exit 2; }
mkdir -p "$out"
for p1 in 30 40 50 60; do for p2 in 0 15 30 45; do for p3 in 0 15 30 45; do
  f="$out/${p1}_${p2}_${p3}.json"
  [ -s "$f" ] && continue
  rc=0
  "$bin/spingrasp" --scenario "$scenario" search --phi "$p1" "$p2" "$p3" --spin="$spin" --starts "$starts" \
    --seed "$seed" --mating-point off --jobs 1 --out "$f.tmp" > /dev/null 2>&1 || rc=$?
  # Exit 1: the search ran and no start was feasible (docs/exit-codes.md); anything else is an error.
  [ "$rc" -le 1 ] || { echo "slice_feasibility.sh: spingrasp search at ($p1, $p2, $p3, $spin) exited $rc" >&2; exit "$rc"; }
  mv "$f.tmp" "$f"
done; done; done
echo "# $(date -u +%Y-%m-%dT%H:%MZ), $(lscpu | sed -n 's/^Model name: *//p' | head -1), $(nproc) cores, load $(cut -d' ' -f1-3 /proc/loadavg)"
echo "# scenario $scenario, spin $spin deg/s, $starts starts per key from the Observation Point, seed $seed"
python3 - "$out" <<'PY'
import glob, json, re, statistics, sys
keys = feasible = starts = 0
turns = []
files = sorted(glob.glob(sys.argv[1] + "/*.json"))
for f in files:
    d = json.load(open(f))
    keys += d["feasible_count"] > 0
    starts += len(d["starts"])
    for s in d["starts"]:
        if s["feasible"]:
            feasible += 1
            turns.append(float(re.search(r"base rotation ([0-9.e+-]+) deg", s["validation"]).group(1)))
turns.sort()
print(f"keys with a feasible start: {keys} of {len(files)}; feasible starts {feasible} of {starts}")
if turns:
    print(f"base turn of the feasible starts: median {statistics.median(turns):.1f}, "
          f"p90 {turns[int(0.9 * (len(turns) - 1))]:.1f}, max {turns[-1]:.1f} deg")
PY
