#!/usr/bin/env bash
# Scenario tuning aid: short cold-start global searches at the paper-demo corners, to compare
# scenario variants before a table is built with one. For each (phi1, phi2) corner and phi3 value it
# runs solve_bench (N seeded starts of the global search: stage 1, stage 2, stabilisation, dense
# validation; exact derivatives) and prints the feasible count, then one line per corner with the
# points that have at least one feasible start. Prints the machine and settings; asserts nothing.
#
#   bench/corner_scan.sh [--scenario FILE] [--starts N (4)] [--spin S (4)] [--phi3 "0 90 180 270"]
#                        [--corners "30,0 60,0 30,45 60,45"] [--bin DIR]
#
# A variant is a copy of scenarios/reference/ with its values edited (the YAML and, for the arm, the
# URDF beside it); pass its scenario.yaml. With 4 starts a point's count is a coarse estimate (the
# reference table's points range from 1 to 84 feasible of 100): compare variants over many points.
set -euo pipefail
repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
scenario="$repo/scenarios/reference/scenario.yaml"
starts=4
spin=4
phi3_values="0 90 180 270"
corners="30,0 60,0 30,45 60,45"
bin_dir="${SPINGRASP_BIN_DIR:-}"
die() { echo "corner_scan: $*" >&2; exit 2; }
need_value() { [[ $# -ge 2 && -n "$2" ]] || die "$1 needs a value"; }
while [[ $# -gt 0 ]]; do
  case "$1" in
    --scenario) need_value "$@"; scenario="$2"; shift 2 ;;
    --starts) need_value "$@"; starts="$2"; shift 2 ;;
    --spin) need_value "$@"; spin="$2"; shift 2 ;;
    --phi3) need_value "$@"; phi3_values="$2"; shift 2 ;;
    --corners) need_value "$@"; corners="$2"; shift 2 ;;
    --bin) need_value "$@"; bin_dir="$2"; shift 2 ;;
    -h|--help) sed -n '2,13p' "$0"; exit 0 ;;
    *) die "unknown option '$1' (see --help)" ;;
  esac
done
[[ -f "$scenario" ]] || die "scenario file '$scenario' does not exist"
[[ "$starts" =~ ^[1-9][0-9]*$ ]] || die "--starts must be a positive integer, got '$starts'"
[[ "$spin" =~ ^[+-]?[0-9]+([.][0-9]+)?$ ]] || die "--spin must be a number in deg/s, got '$spin'"
for p in $phi3_values; do [[ "$p" =~ ^[0-9]+([.][0-9]+)?$ ]] || die "--phi3 values must be numbers in deg, got '$p'"; done
for c in $corners; do [[ "$c" =~ ^-?[0-9]+,-?[0-9]+$ ]] || die "--corners takes phi1,phi2 pairs in deg, got '$c'"; done
if [[ -z "$bin_dir" ]]; then
  for candidate in "$repo/build/bin" "$repo"/build-*/bin; do
    if [[ -x "$candidate/solve_bench" ]]; then bin_dir="$candidate"; break; fi
  done
fi
[[ -n "$bin_dir" && -x "$bin_dir/solve_bench" ]] || die "no solve_bench found (build first, or pass --bin DIR)"

echo "# corner_scan: $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'), $(nproc) cores online, load $(cut -d' ' -f1-3 /proc/loadavg)"
echo "# scenario $scenario; $starts starts per point (table seed 1), spin $spin deg/s, phi3 in {$phi3_values}; $bin_dir/solve_bench"
summary=()
for c in $corners; do
  phi1="${c%,*}" phi2="${c#*,}"
  with_entry=0 points=0 feasible_total=0
  for phi3 in $phi3_values; do
    line=$("$bin_dir/solve_bench" --scenario "$scenario" --starts "$starts" --phi "$phi1" "$phi2" "$phi3" --spin "$spin" --fd none 2>/dev/null |
           grep 'exact (AD)') || die "solve_bench failed at ($phi1, $phi2, $phi3, $spin)"
    feasible=$(sed -E 's/.*feasible ([0-9]+) of.*/\1/' <<<"$line")
    echo "($phi1, $phi2, $phi3, $spin): feasible $feasible of $starts"
    points=$((points + 1))
    feasible_total=$((feasible_total + feasible))
    [[ "$feasible" -gt 0 ]] && with_entry=$((with_entry + 1))
  done
  summary+=("corner ($phi1, $phi2): $with_entry of $points points with a feasible start, $feasible_total of $((points * starts)) starts feasible")
done
printf '%s\n' "${summary[@]}"
