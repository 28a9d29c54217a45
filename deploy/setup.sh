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
  # Tests run 2 at a time: the integration tests start several processes each.
  ctest --test-dir "$build_dir" --output-on-failure -j2 --timeout 900
else
  # The main job: a table built by the coordinator and local workers over DDS, then the daemon on it
  # and the paper's evaluation against the daemon. The default is the tiny grid (one Cartesian point,
  # phi3 0 and 45 deg, spin -4 and +4 deg/s) with 12 starts at the full solver budget, and trials drawn
  # from the region that table covers; arguments replace the table-build defaults (run-local.sh --help),
  # e.g. `deploy/setup.sh run --grid grids/paper-demo --starts 100 --max-iterations 0` for the paper's subset.
  export SPINGRASP_BIN_DIR="$repo/$build_dir/bin"
  if [ $# -eq 0 ]; then
    set -- --grid "$repo/grids/tiny" --starts 12 --max-iterations 0
    region=(-- --phi1 30 30 --phi2 0 0 --phi3 0 45 --spin -4 4)
  else
    region=()
  fi
  table_status=0
  "$repo/deploy/run-local.sh" "$@" || table_status=$?
  # 0 complete, 1 complete with failed tasks: the table is usable either way.
  [ "$table_status" -le 1 ] || exit "$table_status"
  "$repo/deploy/evaluate-local.sh" ${region[@]+"${region[@]}"}
fi
