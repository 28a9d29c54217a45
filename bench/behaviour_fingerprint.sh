#!/usr/bin/env bash
# What the planner decides, without its timings, for a refactoring's before-and-after diff: the global
# search's JSON of fixed grid points, seeds and mating-point modes (the per-start "time_s" removed), and
# the NLPs' values and derivatives at fixed points (bench/nlp_fingerprint), both feasibility checks'
# full reports of those starts (bench/report_fingerprint), and online plans of fixed trials against the shipped reference table (bench/plan_fingerprint: exact
# doubles, attempt reports, trajectory files). Two runs on builds that must agree are compared with
# `diff -r OUT_A OUT_B`.
#   bench/behaviour_fingerprint.sh BUILD_DIR OUT_DIR
set -euo pipefail
build=${1:?usage: behaviour_fingerprint.sh BUILD_DIR OUT_DIR}
out=${2:?usage: behaviour_fingerprint.sh BUILD_DIR OUT_DIR}
here=$(cd "$(dirname "$0")/.." && pwd)
mkdir -p "$out/search" "$out/online"
"$build/bin/nlp_fingerprint" "$here/scenarios/reference/scenario.yaml" > "$out/nlp.txt"
# The search: 3 grid points x 5 starts, the Observation Point and the mating point free.
for key in "30 0 0 4" "45 15 30 -2" "60 30 15 2"; do
  set -- $key
  for mp in off free; do
    name="search_${1}_${2}_${3}_${4}_${mp}.json"
    rm -f "$out/search/raw.json"
    # Exit 1 is "nothing feasible", a result like any other.
    "$build/bin/spingrasp" --scenario "$here/scenarios/reference/scenario.yaml" search --phi "$1" "$2" "$3" \
      --spin="$4" --starts 5 --seed 7 --mating-point "$mp" --out "$out/search/raw.json" 2> /dev/null || [ $? -eq 1 ]
    jq -S 'del(.starts[].time_s)' "$out/search/raw.json" > "$out/search/$name"
  done
done
rm -f "$out/search/raw.json"
# Both checks' full reports of every start above (the search JSON holds only the validator's summary).
"$build/bin/report_fingerprint" "$here/scenarios/reference/scenario.yaml" "$out"/search/search_*.json > "$out/reports.txt"
# Online: the shipped table imported into a fresh database, 10 trials per configuration.
db="$out/online/table.db"
rm -f "$db" "$db"-* "$db".lock
"$build/bin/spingrasp-table" import --db "$db" --file "$here/scenarios/reference/tables/protocol-dense-s10-seed5-mpf.json" \
  --scenario "$here/scenarios/reference/scenario.yaml" --table ref > /dev/null
run() {  # name, then plan_fingerprint options
  local name=$1; shift
  mkdir -p "$out/online/$name"
  "$build/bin/plan_fingerprint" --db "$db" --table ref --out "$out/online/$name" "$@"
}
run paper --mode paper --trials 10 --seed 3
run extended --mode extended --trials 10 --seed 3
run extended_shift_first_found --mode extended --rule first-found --trials 6 --seed 4 --grasp-shift 5
run cold --mode paper --trials 4 --seed 5 --cold-starts 3
rm -f "$db" "$db"-* "$db".lock
