#!/usr/bin/env bash
# Says which tests of a suite run skipped themselves and why, and fails on a skip nobody declared.
#   deploy/check-skips.sh SKIP_LOG
# SKIP_LOG is the file the suite's test binaries append to when SPINGRASP_SKIP_LOG names it (one line
# per skipped case: binary, case, reason, tab-separated; tests/support/gtest_main.cc). A skip is
# expected only when its binary is named in SPINGRASP_EXPECTED_SKIPS (names separated by spaces or
# commas), which a machine that cannot give a test what it needs sets, e.g. one without root for the
# network-namespace tests and the Slurm cluster test:
# SPINGRASP_EXPECTED_SKIPS="deploy_netns_test deploy_bind_test deploy_slurm_test".
# Exit codes: 0 no skip or only expected ones, 1 an unexpected skip, 2 bad arguments.
set -euo pipefail
if [ $# -ne 1 ]; then
  echo "usage: deploy/check-skips.sh SKIP_LOG" >&2
  exit 2
fi
log="$1"
if [ ! -s "$log" ]; then
  echo "skips: none"
  exit 0
fi
expected=" $(echo "${SPINGRASP_EXPECTED_SKIPS:-}" | tr ',' ' ') "
unexpected=0
while IFS=$'\t' read -r binary case reason; do
  if [[ "$expected" == *" $binary "* ]]; then
    echo "skips: expected: $binary $case: $reason"
  else
    echo "skips: UNEXPECTED: $binary $case: $reason"
    unexpected=$((unexpected + 1))
  fi
done < "$log"
if [ "$unexpected" -gt 0 ]; then
  echo "skips: $unexpected skipped case(s) not declared in SPINGRASP_EXPECTED_SKIPS: the suite did not pass" >&2
  exit 1
fi
