#!/usr/bin/env bash
# The README's two set-up commands, for a fresh Debian 12 machine:
#   deploy/setup.sh run    install dependencies, build, run the main job (embedded default table build)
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
  SPINGRASP_BIN_DIR="$repo/$build_dir/bin" "$repo/deploy/run-local.sh" "$@"
fi
