#!/usr/bin/env bash
# Builds the libFuzzer targets (fuzz/CMakeLists.txt, clang, ASan + UBSan) in build-fuzz/ and runs each
# on its corpus for a given time. Exit status 0 when no target found anything, 1 on any finding
# (the input that crashed is named in the output), 2 on a usage or build error.
set -u -o pipefail

usage() {
  cat <<'USAGE'
Usage: fuzz/run.sh [--help] [--build-dir DIR] [--only NAME[,NAME...]] [SECONDS_PER_TARGET]

Configures and builds the fuzz build when needed (cmake -S fuzz -B build-fuzz with clang/clang++;
Debian 12: apt-get install clang libclang-rt-14-dev), then runs every libFuzzer target in turn, one at a time, for
SECONDS_PER_TARGET seconds (default 30) on a copy of its seed corpus fuzz/corpus/<name>/ kept in
BUILD_DIR/corpus/<name>/ (it grows run after run; the repository's corpus is never written).

Per target it prints the executions, the coverage libFuzzer reports (cov: edges, ft: features,
corp: corpus entries) and the result: ok, or FINDING with the path of the saved input
(BUILD_DIR/findings/<name>/crash-*, timeout-*, leak-*, oom-*) and the log BUILD_DIR/logs/<name>.log.
Reproduce a finding with: BUILD_DIR/bin/<name>_fuzz <saved input>.

  --build-dir DIR   build directory (default: <repo>/build-fuzz)
  --only NAMES      run only these targets (names without _fuzz, comma-separated)
  --help            this text
Environment: JOBS (build parallelism, default 2), CC / CXX (default clang / clang++).
USAGE
}

repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build="$repo/build-fuzz"
only=""
seconds=30
while [ $# -gt 0 ]; do
  case "$1" in
    -h|--help) usage; exit 0 ;;
    --build-dir) build=$2; shift 2 ;;
    --only) only=$2; shift 2 ;;
    -*) echo "run.sh: unknown option $1 (see --help)" >&2; exit 2 ;;
    *)
      if ! [[ "$1" =~ ^[0-9]+$ ]] || [ "$1" -lt 1 ]; then
        echo "run.sh: SECONDS_PER_TARGET must be a positive integer, got '$1'" >&2; exit 2
      fi
      seconds=$1; shift ;;
  esac
done

# name max_len: the largest input each target is given (its seeds fit).
targets=(
  "scenario_yaml 8192"
  "urdf 12288"
  "scenario_bundle 16384"
  "grid 4096"
  "assignment_codec 2048"
  "result_codec 8192"
  "search_json 4096"
  "dds_validate 8192"
  "plan_codec 8192"
  "trajectory_csv 8192"
  "trial_csv 8192"
)

cc=${CC:-clang}
cxx=${CXX:-clang++}
if ! command -v "$cxx" >/dev/null; then
  echo "run.sh: $cxx not found; on Debian 12: apt-get install -y clang libclang-rt-14-dev" >&2
  exit 2
fi
if [ ! -f "$build/CMakeCache.txt" ]; then
  cmake -S "$repo/fuzz" -B "$build" -DCMAKE_C_COMPILER="$cc" -DCMAKE_CXX_COMPILER="$cxx" >"$build.configure.log" 2>&1 \
    || { cat "$build.configure.log" >&2; echo "run.sh: configure failed" >&2; exit 2; }
  mv "$build.configure.log" "$build/configure.log"
fi
build_targets=fuzzers
if [ -n "$only" ]; then build_targets=$(sed 's/\([^,]*\)/\1_fuzz/g; s/,/ /g' <<<"$only"); fi
echo "building $build_targets in $build (-j${JOBS:-2}) ..."
build_started=$SECONDS
# shellcheck disable=SC2086  # one word per target
if ! cmake --build "$build" --target $build_targets -j"${JOBS:-2}" >"$build/build.log" 2>&1; then
  tail -40 "$build/build.log" >&2
  echo "run.sh: build failed (log: $build/build.log)" >&2
  exit 2
fi
echo "built in $((SECONDS - build_started)) s"

mkdir -p "$build/corpus" "$build/findings" "$build/logs"
export ASAN_OPTIONS=${ASAN_OPTIONS:-abort_on_error=1:detect_leaks=1:allocator_may_return_null=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}

findings=0
summary=()
for entry in "${targets[@]}"; do
  read -r name max_len <<<"$entry"
  if [ -n "$only" ] && [[ ",$only," != *",$name,"* ]]; then continue; fi
  exe="$build/bin/${name}_fuzz"
  corpus="$build/corpus/$name"
  artifacts="$build/findings/$name"
  log="$build/logs/$name.log"
  mkdir -p "$corpus" "$artifacts"
  cp -n "$repo/fuzz/corpus/$name/"* "$corpus/" 2>/dev/null || true
  echo "== $name: ${seconds}s, -max_len=$max_len"
  "$exe" -max_total_time="$seconds" -max_len="$max_len" -timeout=25 -rss_limit_mb=4096 -print_final_stats=1 \
    -artifact_prefix="$artifacts/" "$corpus" >"$log" 2>&1
  rc=$?
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  # The last status line: "#N  DONE  cov: E ft: F corp: C/Sb ..." (or the last pulse/NEW before a crash).
  status=$(grep -E '^#[0-9]+' "$log" | tail -1)
  cov=$(sed -n 's/.* cov: \([0-9]*\).*/\1/p' <<<"$status")
  ft=$(sed -n 's/.* ft: \([0-9]*\).*/\1/p' <<<"$status")
  corp=$(sed -n 's/.* corp: \([0-9]*\)\/.*/\1/p' <<<"$status")
  [ -z "$execs" ] && execs=$(sed -n 's/^#\([0-9]*\).*/\1/p' <<<"$status")
  if [ $rc -eq 0 ]; then
    result="ok"
  else
    findings=$((findings + 1))
    input=$(sed -n 's/.*Test unit written to \(.*\)$/\1/p' "$log" | tail -1)
    reason=$(grep -m1 -E 'ERROR: (AddressSanitizer|LeakSanitizer|libFuzzer)|runtime error:|FINDING:' "$log" | cut -c1-200)
    result="FINDING (exit $rc): ${reason:-see log} input: ${input:-none saved} log: $log"
    # The log of a CI run may be all that is left of it: the sanitizer's report and the input itself.
    echo "-- $name: the report (from $log):"
    grep -m1 -A30 -E 'ERROR: (AddressSanitizer|LeakSanitizer|libFuzzer)|runtime error:|FINDING:' "$log" || tail -30 "$log"
    if [ -n "$input" ] && [ -f "$input" ] && [ "$(stat -c %s "$input")" -le 65536 ]; then
      echo "-- $name: $input as base64 (base64 -d > input; $exe input to reproduce):"
      base64 -w 120 "$input"
    fi
  fi
  line=$(printf '%-16s execs %-10s cov %-6s ft %-6s corp %-5s %s' "$name" "${execs:-?}" "${cov:-?}" "${ft:-?}" \
         "${corp:-?}" "$result")
  echo "$line"
  summary+=("$line")
done

echo
echo "== summary (${seconds}s per target, $(nproc) cores, $(date -u +%Y-%m-%dT%H:%MZ))"
printf '%s\n' "${summary[@]}"
if [ $findings -gt 0 ]; then
  echo "$findings target(s) with findings"
  exit 1
fi
echo "no findings"
