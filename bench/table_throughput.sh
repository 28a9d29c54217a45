#!/usr/bin/env bash
# Table-service throughput on this machine: the same small table built with 1 and with 2 workers
# (tasks per hour and their ratio; docs/requirements.md targets >= 1.9x on 2 cores), the coordinator's
# overhead per task (its CPU time, the worker-side latency from "finished" to "ack", the database
# work per task), the message sizes, and from the measured per-start time an estimate of the full
# 560-point table (100 starts per point) on N cores. Prints figures; asserts nothing.
#
#   bench/table_throughput.sh [--bin DIR] [--points 8] [--starts 3] [--max-iterations 20]
#                             [--workers "1 2"] [--keep DIR]
# --max-iterations 0 uses the solver's table-generation preset (a realistic per-start time; slow).
set -euo pipefail

repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bin_dir="${SPINGRASP_BIN_DIR:-}"
points=8
starts=3
max_iterations=20
worker_counts="1 2"
keep=""
while [[ $# -gt 0 ]]; do
  case "$1" in
    --bin) bin_dir="$2"; shift 2 ;;
    --points) points="$2"; shift 2 ;;
    --starts) starts="$2"; shift 2 ;;
    --max-iterations) max_iterations="$2"; shift 2 ;;
    --workers) worker_counts="$2"; shift 2 ;;
    --keep) keep="$2"; shift 2 ;;
    -h|--help) sed -n '2,10p' "$0"; exit 0 ;;
    *) echo "table_throughput.sh: unknown option '$1'" >&2; exit 2 ;;
  esac
done
if [[ -z "$bin_dir" ]]; then
  for candidate in "$repo/build/bin" "$repo"/build-*/bin; do
    if [[ -x "$candidate/spingrasp-coordinator" && -x "$candidate/spingrasp-worker" && -x "$candidate/table_throughput_sizes" ]]; then
      bin_dir="$candidate"
      break
    fi
  done
fi
for exe in spingrasp-coordinator spingrasp-worker table_throughput_sizes; do
  [[ -x "$bin_dir/$exe" ]] || { echo "table_throughput.sh: $exe not found (build it, or pass --bin DIR)" >&2; exit 2; }
done
[[ "$points" =~ ^[0-9]+$ && "$points" -ge 2 && $((points % 2)) -eq 0 && "$points" -le 32 ]] ||
  { echo "table_throughput.sh: --points must be even, 2..32" >&2; exit 2; }

work="${keep:-$(mktemp -d /tmp/spingrasp-bench-XXXXXX)}"
mkdir -p "$work"
export CYCLONEDDS_URI="file://$repo/deploy/cyclonedds-loopback.xml"
scenario="$repo/scenarios/reference/scenario.yaml"

# A grid of `points` points: (30, 0) x phi3 0, 22.5, 45, ... x spin -4, 4.
phi3=""
for ((i = 0; i < points / 2; i++)); do phi3+="${phi3:+, }$(echo "22.5 * $i" | bc)"; done
cat >"$work/grid" <<EOF
format: spingrasp-grid 1
name: bench-$points
cartesian: {points: [[30, 0]]}
phi3_deg: [$phi3]
spin_deg_s: [-4, 4]
EOF

cpu_model="$(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2- | sed 's/^ *//')"
echo "== table service throughput"
echo "machine: $(nproc) cores, $cpu_model; load average at start: $(cut -d' ' -f1-3 /proc/loadavg)"
echo "build: $("$bin_dir/spingrasp-coordinator" --version); binaries: $bin_dir"
echo "settings: $points grid points, $starts starts each, max iterations ${max_iterations/#0/preset}, lease 20 s, heartbeat 2 s"

to_s() { date -d "$1" +%s.%N; }  # ISO-8601 UTC log stamp -> unix seconds

# How much parallel CPU the machine gives right now (other jobs share it): the same CPU-bound work
# (SHA-256 of 300 MB of zeros) alone and as two concurrent processes. 2.0 = two free cores.
cpu_work() { head -c 300000000 /dev/zero | sha256sum >/dev/null; }
t0=$(date +%s.%N); cpu_work; t1=$(date +%s.%N)
cpu_work & cpu_work; wait; t2=$(date +%s.%N)
printf "parallel CPU available now: %.2f (1 process %.2f s, 2 concurrent %.2f s; 2.00 = two free cores)\n" \
  "$(echo "2 * ($t1 - $t0) / ($t2 - $t1)" | bc -l)" "$(echo "$t1 - $t0" | bc -l)" "$(echo "$t2 - $t1" | bc -l)"

declare -A rate
declare -A start_s
for w in $worker_counts; do
  db="$work/w$w.db"
  rm -f "$db" "$db"-wal "$db"-shm
  domain=$(( (RANDOM % 115) + 116 ))  # clear of the tests' 1..115 (tests/support/dds_test_domain.h)
  pids=()
  for ((i = 1; i <= w; i++)); do
    "$bin_dir/spingrasp-worker" --domain "$domain" --worker-id "bench-w$i" >"$work/w$w-worker$i.log" 2>&1 &
    pids+=($!)
  done
  args=(--db "$db" --grid "$work/grid" --scenario "$scenario" --table bench --starts "$starts" --domain "$domain"
        --exit-when-done --progress-s 60)
  [[ "$max_iterations" -gt 0 ]] && args+=(--max-iterations "$max_iterations")
  "$bin_dir/spingrasp-coordinator" "${args[@]}" >"$work/w$w-coordinator.log" 2>&1 || true
  kill -TERM "${pids[@]}" 2>/dev/null || true
  wait "${pids[@]}" 2>/dev/null || true
  log="$work/w$w-coordinator.log"
  first="$(grep -m1 'assigned task' "$log" | cut -d' ' -f1)"
  last="$(grep -m1 'complete:' "$log" | cut -d' ' -f1)"
  if [[ -z "$first" || -z "$last" ]]; then
    echo "workers=$w: the run did not complete; see $log" >&2
    continue
  fi
  wall=$(echo "$(to_s "$last") - $(to_s "$first")" | bc -l)
  cpu=$(grep -o 'CPU time [0-9.]* s' "$log" | grep -o '[0-9.]*' | head -1)
  done_tasks=$(sqlite3 "$db" "SELECT count(*) FROM tasks WHERE state = 'done'")
  mean_task=$(sqlite3 "$db" "SELECT printf('%.2f', avg(elapsed_s)) FROM tasks WHERE state = 'done'")
  mean_start=$(sqlite3 "$db" "SELECT printf('%.3f', avg(time_s)) FROM starts")
  start_s[$w]=$(sqlite3 "$db" "SELECT avg(time_s) FROM starts")
  # Worker-side latency from "finished" to the "ack committed" of the same task (same clock).
  ack_ms=$(for f in "$work"/w$w-worker*.log; do
             awk '/ finished table /{ f = $1 } / ack committed /{ if (f != "") { print f, $1; f = "" } }' "$f"
           done | while read -r a b; do echo "($(to_s "$b") - $(to_s "$a")) * 1000"; done | bc -l |
           awk '{ s += $1; n++ } END { if (n) printf "%.1f", s / n; else print "?" }')
  # Solver-thread CPU over wall time per task: 1.00 when each worker had a core to itself.
  cpu_share=$(cat "$work"/w$w-worker*.log | grep -o ' finished table .*' | sed -n 's/.*, \([0-9.]*\) s (cpu \([0-9.]*\) s)$/\1 \2/p' |
              awk '{ wall += $1; cpu += $2 } END { if (wall > 0) printf "%.2f", cpu / wall; else print "?" }')
  mean_cpu=$(cat "$work"/w$w-worker*.log | sed -n 's/.*(cpu \([0-9.]*\) s)$/\1/p' |
             awk '{ s += $1; n++ } END { if (n) printf "%.2f", s / n; else print "?" }')
  rate[$w]=$(echo "$done_tasks / $wall * 3600" | bc -l)
  printf "workers=%d: %d tasks in %.1f s wall = %.1f tasks/h; mean task %s s (solver CPU %s s, CPU/wall %s), mean start %s s; coordinator CPU %s s = %.2f ms/task; finished->ack %s ms\n" \
    "$w" "$done_tasks" "$wall" "${rate[$w]}" "$mean_task" "$mean_cpu" "$cpu_share" "$mean_start" "$cpu" "$(echo "$cpu * 1000 / $done_tasks" | bc -l)" "$ack_ms"
done
if [[ -n "${rate[1]:-}" && -n "${rate[2]:-}" ]]; then
  printf "throughput ratio 2 workers / 1 worker: %.2fx (target >= 1.9x on 2 cores)\n" "$(echo "${rate[2]} / ${rate[1]}" | bc -l)"
fi

echo "== message sizes (CDR, XCDR2, as serialized; RTPS headers and fragmentation on top) and database work"
"$bin_dir/table_throughput_sizes" "$scenario" "$starts" 50 "$work" | while read -r key value; do
  case "$key" in
    size_*) printf "  %-28s %8s bytes\n" "${key#size_}" "$value" ;;
    db_ms_per_task_100_starts) printf "  database per task (lease, 2 renewals, commit of 100 starts, synchronous=FULL): %.2f ms\n" "$value" ;;
  esac
done

w_est=""
for w in $worker_counts; do w_est="$w"; done
if [[ -n "$w_est" && -n "${start_s[$w_est]:-}" ]]; then
  per_start="${start_s[$w_est]}"
  cpu_h=$(echo "560 * 100 * $per_start / 3600" | bc -l)
  echo "== estimate of the full 560-point table, 100 starts per point, at this solver budget"
  printf "  measured mean start %.3f s (with %s workers on %s cores) -> %.1f CPU-hours\n" "$per_start" "$w_est" "$(nproc)" "$cpu_h"
  for n in 2 8 32 128; do
    printf "  on %3d cores (one worker each, linear scaling): %.1f h\n" "$n" "$(echo "$cpu_h / $n" | bc -l)"
  done
  [[ "$max_iterations" -gt 0 ]] && echo "  (max iterations $max_iterations: a demo budget; run with --max-iterations 0 for the real per-start time)"
fi
[[ -z "$keep" ]] && echo "logs and databases: $work"
