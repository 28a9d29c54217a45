#!/usr/bin/env bash
# Cold-start solve time at the four paper-demo corners the solve-time figures use ((30, 0, 45, +4),
# (60, 0, 45, +4), (30, 45, 90, -4), (60, 45, 270, -4)): solve_bench at each, once per value of one
# option, so that two settings are compared side by side on the same seeded starts. Prints
# solve_bench's summary and per-solve profile lines (CPU and wall, iterations, converged and feasible
# counts); asserts nothing.
#
#   bench/corner_solve_times.sh [--starts N (6)] [--bin DIR] [OPTION VALUE1 VALUE2 ...]
#   e.g. bench/corner_solve_times.sh --stage1-stall off 30,0.9,0.1
#        bench/corner_solve_times.sh --stabilisation-aggregation 0 0.05
set -euo pipefail
repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
starts=6
bin="${SPINGRASP_BIN_DIR:-$repo/build/bin}"
while [[ $# -gt 0 ]]; do
  case "$1" in
    --starts) starts="$2"; shift 2 ;;
    --bin) bin="$2"; shift 2 ;;
    -h|--help) sed -n '2,11p' "$0"; exit 0 ;;
    *) break ;;
  esac
done
option="${1:-}"
[[ $# -gt 0 ]] && shift
values=("$@")
[[ -n "$option" && ${#values[@]} -eq 0 ]] && { echo "corner_solve_times.sh: $option needs at least one value" >&2; exit 2; }
[[ -x "$bin/solve_bench" ]] || { echo "corner_solve_times.sh: no solve_bench in $bin (cmake --build build --target solve_bench)" >&2; exit 2; }
[[ -z "$option" ]] && values=("")
cd "$repo"
for corner in "30 0 45 4" "60 0 45 4" "30 45 90 -4" "60 45 270 -4"; do
  set -- $corner
  for value in "${values[@]}"; do
    extra=()
    [[ -n "$option" ]] && extra=("$option" "$value")
    echo "=== ($1, $2, $3, $4) ${extra[*]:-(defaults)}"
    "$bin/solve_bench" --starts "$starts" --fd none --phi "$1" "$2" "$3" --spin "$4" "${extra[@]}" 2>&1 |
      grep -E '^# machine|gradients|^  (profile|stage 1 |stage 2 |stabilisation )'
  done
done
