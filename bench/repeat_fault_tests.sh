#!/usr/bin/env bash
# The fault tests again and again: ROUNDS (default 20) rounds of ctest -j2 over the tests that kill,
# stop, cut or drop (chaos, worker kill, coordinator kill, sigstop, packet loss, hang, writer,
# namespaces), each round followed by one more chaos run whose kill count it prints. A test that
# places its faults by event gives the same kills in every round, on a quiet machine or beside a CPU
# hog. One line per round: time, load average, ctest's verdict, the chaos test's kill line.
#   ROUNDS=20 bench/repeat_fault_tests.sh [BUILD_DIR (default build)]
set -uo pipefail
repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${1:-build}"
cd "$repo"
echo "# repeat_fault_tests: $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'), $(nproc) cores, ${ROUNDS:-20} rounds"
for i in $(seq 1 "${ROUNDS:-20}"); do
  verdict=$(ctest --test-dir "$build" -j2 --timeout 900 \
    -R "table_chaos|table_worker_kill|table_coordinator_kill|table_sigstop|table_packet_loss|table_hang|table_writer|deploy_netns" \
    2>&1 | grep -E "tests passed|tests failed")
  kills=$(SPINGRASP_SOURCE_DIR="$repo" SPINGRASP_BINARY_DIR="$repo/$build" "$build/tests/integration/table_chaos_test" 2>&1 |
    grep "chaos: .* kills")
  echo "round $i $(date +%T) load $(cut -d' ' -f1 /proc/loadavg): $verdict | $kills"
done
