#!/usr/bin/env bash
# Planning throughput of one daemon and of a group of daemons on one domain serving one table (the
# shipped entries, imported with spingrasp-table): R requests (16 by default) from R spingrasp-plan
# processes started at once, each at another entry's key (a success of about half a second of
# planning), answered by 1 daemon, then by a --group of 2 (each --candidate-threads 1, so that each
# plans on one core). Prints the wall time from the first start to the last reply, the requests per
# minute, the ratio, and how the group split the requests, with the machine and the settings.
# Asserts nothing.
#
#   bench/daemon_group_throughput.sh [--bin DIR] [--requests 16] [--daemons "1 2"] [--keep DIR]
set -euo pipefail

repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bin_dir="${SPINGRASP_BIN_DIR:-}"
requests=16
daemon_counts="1 2"
keep=""
while [[ $# -gt 0 ]]; do
  case "$1" in
    --bin) bin_dir="$2"; shift 2 ;;
    --requests) requests="$2"; shift 2 ;;
    --daemons) daemon_counts="$2"; shift 2 ;;
    --keep) keep="$2"; shift 2 ;;
    -h|--help) sed -n '2,10p' "$0"; exit 0 ;;
    *) echo "daemon_group_throughput.sh: unknown option '$1'" >&2; exit 2 ;;
  esac
done
[[ "$requests" =~ ^[0-9]+$ && "$requests" -ge 1 && "$requests" -le 64 ]] ||
  { echo "daemon_group_throughput.sh: --requests must be 1..64" >&2; exit 2; }

bench_name=daemon_group_throughput.sh
source "$repo/bench/daemon_bench_env.sh"

daemons=()
cleanup() {
  for pid in "${daemons[@]}"; do kill "$pid" 2>/dev/null || true; wait "$pid" 2>/dev/null || true; done
  daemons=()
}
trap 'cleanup; [[ -n "$keep" ]] || rm -rf "$work"' EXIT

keys=("0 0 0" "0 0 2" "0 0 4" "0 15 0" "0 15 2" "0 15 4" "0 30 2" "0 30 4" "0 45 2" "0 45 4" "15 0 0" "15 0 2"
      "15 0 4" "15 15 0" "15 15 2" "15 15 4")
echo "daemon_group_throughput: $(date -u +%Y-%m-%dT%H:%MZ), $(nproc) cores, $(grep -m1 "model name" /proc/cpuinfo | cut -d: -f2 | xargs), load average $(cut -d" " -f1-3 /proc/loadavg)"
echo "settings: $requests requests at once (entries' keys, paper mode), daemons --candidate-threads 1, DDS loopback"
declare -A per_minute
for n in $daemon_counts; do
  domain=$((116 + ($$ + n) % 115))
  run="$work/daemons-$n"
  mkdir -p "$run"
  for ((d = 0; d < n; d++)); do
    group=()
    [[ "$n" -gt 1 ]] && group=(--group bench --daemon-id "d$d")
    "$bin_dir/spingrasp-daemon" --db "$work/tables.db" --domain "$domain" --candidate-threads 1 "${group[@]}" \
      >"$run/daemon-$d.out" 2>"$run/daemon-$d.err" &
    daemons+=($!)
  done
  for ((d = 0; d < n; d++)); do
    for _ in $(seq 600); do
      if [[ "$n" -gt 1 ]]; then grep -q "group 'bench': $n daemons alive" "$run/daemon-$d.err" && break
      else grep -q "ready" "$run/daemon-$d.err" && break; fi
      sleep 0.1
    done
  done
  start=$(date +%s.%N)
  clients=()
  for ((i = 0; i < requests; i++)); do
    read -r phi2 phi3 spin <<<"${keys[i % ${#keys[@]}]}"
    "$bin_dir/spingrasp-plan" --domain "$domain" --table shipped --client-id "c$i" --phi 30 "$phi2" "$phi3" \
      --spin "$spin" --key-at-grasp --send-key --scenario "$scenario" --budget 60 --deadline 900 --timeout 960 \
      >"$run/client-$i.out" 2>"$run/client-$i.err" &
    clients+=($!)
  done
  for pid in "${clients[@]}"; do wait "$pid" || true; done
  end=$(date +%s.%N)
  successes=$(grep -l "^status: success" "$run"/client-*.out 2>/dev/null | wc -l)
  wall=$(echo "$end - $start" | bc -l)
  per_minute[$n]=$(echo "60 * $requests / $wall" | bc -l)
  split=""
  for ((d = 0; d < n; d++)); do split+="${split:+, }d$d planned $(grep -c ': computing' "$run/daemon-$d.err" || true)"; done
  printf '%d daemon(s): %d requests (%d successes) in %.1f s: %.1f requests/min; %s\n' "$n" "$requests" "$successes" \
    "$wall" "${per_minute[$n]}" "$split"
  cleanup
done
if [[ -n "${per_minute[1]:-}" && -n "${per_minute[2]:-}" ]]; then
  printf 'ratio 2 daemons / 1 daemon: %.2f\n' "$(echo "${per_minute[2]} / ${per_minute[1]}" | bc -l)"
fi
