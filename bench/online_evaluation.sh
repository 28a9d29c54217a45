#!/usr/bin/env bash
# Online planning benchmark: the paper's evaluation protocol (IV-B) against spingrasp-daemon
# over DDS on loopback, on an existing table: success rates (overall, approach with tracking,
# stabilisation) and planning-time mean / median / p90 / max per configuration (paper mode with the
# first-found and best-margin entries, extended mode), next to the paper's 90% and 102 s. Every plan
# the daemon calls a success is re-simulated and validated by the client. Prints the machine first;
# asserts nothing. The targets (docs/requirements.md): >= 97% success, median <= 0.3 s, p90 <= 1 s on one core.
#
#   bench/online_evaluation.sh --db FILE [--table NAME] [--trials N (20; the paper: 100)] [--budget 10] [-- evaluate options]
# Everything after the script's own options goes to deploy/evaluate-local.sh (see its --help).
set -euo pipefail
repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
case "${1:-}" in -h|--help) sed -n '2,10p' "$0"; exit 0 ;; esac
echo "# online_evaluation: $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'), $(nproc) cores online, load $(cut -d' ' -f1-3 /proc/loadavg)"
echo "# daemon: one plan at a time (one core); budget per plan as given (default 10 s)"
exec "$repo/deploy/evaluate-local.sh" "$@"
