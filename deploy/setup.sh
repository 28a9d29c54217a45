#!/usr/bin/env bash
# The README's two set-up commands, for a fresh Debian 12 machine:
#   deploy/setup.sh run    install dependencies, build, run the main job (embedded default table build,
#                          then the planning daemon on it and the paper's evaluation against it)
#   deploy/setup.sh test   install dependencies, build, run the test suite (what CI runs)
# Environment: BUILD_DIR (default build), JOBS (default nproc). Extra arguments after `run` go to
# deploy/run-local.sh (see its --help).
set -euo pipefail
repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$repo"
mode="${1:-}"
shift || true
build_dir="${BUILD_DIR:-build}"
jobs="${JOBS:-$(nproc)}"
case "$mode" in
  run|test) ;;
  *) echo "usage: deploy/setup.sh run|test [run-local options]" >&2; exit 2 ;;
esac
"$repo/deploy/install-deps.sh"
cmake -S . -B "$build_dir" -DCMAKE_BUILD_TYPE=Release
cmake --build "$build_dir" -j"$jobs"
if [ "$mode" = test ]; then
  # Tests run 2 at a time; those that start several processes occupy both cores (PROCESSORS 2) and
  # run alone. A test that skips itself fails the run unless SPINGRASP_EXPECTED_SKIPS names it
  # (deploy/check-skips.sh), and every skip is listed with its reason.
  skip_log="$repo/$build_dir/skipped-tests.log"
  rm -f "$skip_log"
  test_status=0
  SPINGRASP_SKIP_LOG="$skip_log" ctest --test-dir "$build_dir" --output-on-failure -j2 --timeout 900 || test_status=$?
  skip_status=0
  "$repo/deploy/check-skips.sh" "$skip_log" || skip_status=$?
  [ "$test_status" -eq 0 ] || exit "$test_status"
  exit "$skip_status"
else
  # The main job: a table built by the coordinator and local workers over DDS, then the daemon on it
  # and the paper's evaluation against the daemon. The default is the rim-top-rolled scenario (the
  # grasp point on the ring's top and the arm's ready pose rolled out of the orbital plane,
  # scenarios/rim-top-rolled/README.md) on the tiny grid (one Cartesian point, phi3 0 and 45 deg, spin
  # -4 and +4 deg/s) at the paper's 100 starts with the mating-point fallback, its trials drawn from
  # the region it covers; then the table the project ships for that scenario
  # (scenarios/rim-top-rolled/tables/), imported into the same database, evaluated over the paper's
  # whole region. Arguments replace the table-build defaults (run-local.sh --help) and skip the
  # shipped table, e.g. `deploy/setup.sh run --grid grids/paper-demo --starts 100 --max-iterations 0`
  # (the reference scenario unless --scenario says otherwise).
  export SPINGRASP_BIN_DIR="$repo/$build_dir/bin"
  db="out/spingrasp.db"
  main_scenario=rim-top-rolled
  shipped=""
  if [ $# -eq 0 ]; then
    set -- --scenario "$repo/scenarios/$main_scenario/scenario.yaml" --grid "$repo/grids/tiny" --starts 100 \
      --max-iterations 0 --mating-point fallback --db "$db" --table "$main_scenario-tiny-s100-mpf"
    region=(--table "$main_scenario-tiny-s100-mpf" -- --phi1 30 30 --phi2 0 0 --phi3 0 45 --spin -4 4)
    shipped="$repo/scenarios/$main_scenario/tables/protocol-dense-s10-seed5-mpf.json"
  else
    region=()
  fi
  table_status=0
  "$repo/deploy/run-local.sh" "$@" || table_status=$?
  # 0 complete, 1 complete with failed tasks: the table is usable either way.
  [ "$table_status" -le 1 ] || exit "$table_status"
  "$repo/deploy/evaluate-local.sh" ${region[@]+"${region[@]}"}
  if [ -n "$shipped" ]; then
    shipped_table="shipped-$main_scenario-$(basename "$shipped" .json)"
    if ! sqlite3 -readonly "$db" "SELECT 1 FROM tables WHERE name = '$shipped_table'" | grep -q 1; then
      "$SPINGRASP_BIN_DIR/spingrasp-table" import --db "$db" --file "$shipped" --table "$shipped_table" \
        --scenario "$repo/scenarios/$main_scenario/scenario.yaml"
    fi
    # The two nearest entries tried at once on the two cores, as docs/benchmarks.md measures it.
    "$repo/deploy/evaluate-local.sh" --db "$db" --table "$shipped_table" --trials 100 \
      --daemon-option --paper-neighbours=2
  fi
fi
