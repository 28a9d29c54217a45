#!/usr/bin/env bash
# What each client of the planning daemon receives when several ask at once: N spingrasp-plan
# processes (8 by default) start together against one spingrasp-daemon on the shipped entries
# (scenarios/reference/tables/, imported with spingrasp-table), each asking for a plan at another
# entry's key; each prints what its reply reader took (replies, bytes of CDR, replies of other
# clients), and this script prints them per client with the machine and the settings. With the
# reply partitions (docs/client-protocol.md) a client receives its own reply only. Asserts nothing.
#
#   bench/reply_isolation.sh [--bin DIR] [--clients 8] [--budget 60] [--keep DIR]
set -euo pipefail

repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bin_dir="${SPINGRASP_BIN_DIR:-}"
clients=8
budget=60
keep=""
while [[ $# -gt 0 ]]; do
  case "$1" in
    --bin) bin_dir="$2"; shift 2 ;;
    --clients) clients="$2"; shift 2 ;;
    --budget) budget="$2"; shift 2 ;;
    --keep) keep="$2"; shift 2 ;;
    -h|--help) sed -n '2,9p' "$0"; exit 0 ;;
    *) echo "reply_isolation.sh: unknown option '$1'" >&2; exit 2 ;;
  esac
done
[[ "$clients" =~ ^[0-9]+$ && "$clients" -ge 1 && "$clients" -le 32 ]] ||
  { echo "reply_isolation.sh: --clients must be 1..32" >&2; exit 2; }

bench_name=reply_isolation.sh
source "$repo/bench/daemon_bench_env.sh"
# A domain of the local jobs' range (116..230; tests use 1..115), from this shell's pid.
domain=$((116 + $$ % 115))
"$bin_dir/spingrasp-daemon" --db "$work/tables.db" --domain "$domain" >"$work/daemon.out" 2>"$work/daemon.err" &
daemon=$!
trap 'kill "$daemon" 2>/dev/null || true; wait "$daemon" 2>/dev/null || true; [[ -n "$keep" ]] || rm -rf "$work"' EXIT
for _ in $(seq 600); do grep -q "ready" "$work/daemon.err" && break; sleep 0.1; done
grep -q "ready" "$work/daemon.err" || { echo "reply_isolation.sh: the daemon did not start" >&2; cat "$work/daemon.err" >&2; exit 1; }

# Entries of the shipped table (phi1 30, phi2 0 or 15), one per client in turn.
keys=("0 0 0" "0 0 2" "0 0 4" "0 15 0" "0 15 2" "0 15 4" "0 30 2" "0 30 4" "0 45 2" "0 45 4" "15 0 0" "15 0 2")
pids=()
for ((i = 0; i < clients; i++)); do
  read -r phi2 phi3 spin <<<"${keys[i % ${#keys[@]}]}"
  "$bin_dir/spingrasp-plan" --domain "$domain" --table shipped --client-id "bench-$i" --phi 30 "$phi2" "$phi3" \
    --spin "$spin" --key-at-grasp --send-key --scenario "$scenario" --budget "$budget" --timeout $((budget * clients + 60)) \
    >"$work/client-$i.out" 2>"$work/client-$i.err" &
  pids+=($!)
done
for pid in "${pids[@]}"; do wait "$pid" || true; done

echo "reply_isolation: $(date -u +%Y-%m-%dT%H:%MZ), $(nproc) cores, $(grep -m1 "model name" /proc/cpuinfo | cut -d: -f2 | xargs), load average $(cut -d" " -f1-3 /proc/loadavg)"
echo "settings: $clients clients at once, one request each, budget $budget s, daemon defaults (--reply-rate 100), DDS loopback"
printf '%-10s %-14s %-8s %-8s %-12s %s\n' client status replies foreign bytes "reply size"
total=0
for ((i = 0; i < clients; i++)); do
  status=$(sed -n 's/^status: //p' "$work/client-$i.out")
  read -r replies bytes foreign < <(sed -n 's/^received: \([0-9]*\) replies (\([0-9]*\) bytes of CDR), \([0-9]*\) of other clients$/\1 \2 \3/p' \
    "$work/client-$i.out")
  samples=$(sed -n 's/^trajectory: \([0-9]*\) samples.*/\1/p' "$work/client-$i.out")
  printf '%-10s %-14s %-8s %-8s %-12s %s\n' "bench-$i" "${status:-none}" "${replies:-?}" "${foreign:-?}" "${bytes:-?}" \
    "${samples:-0} samples"
  total=$((total + ${bytes:-0}))
done
echo "total bytes of CDR received by all clients: $total"
