#!/usr/bin/env bash
# The embedded default: builds a look-up table on this machine with one spingrasp-coordinator and N
# local spingrasp-worker processes (one per core by default) on the loopback interface
# (deploy/cyclonedds-loopback.xml, a random DDS domain unless --domain is given) and a SQLite file.
# Waits for the coordinator to finish the table, stops the workers, and prints how to look at the
# result with sqlite3. Run it again with the same arguments to resume an interrupted table.
#
# The demo defaults (paper-demo grid, 3 starts, 20 solver iterations per start) finish in well under
# 10 minutes on 2 cores; a real table uses --starts 100 and the solver preset (--max-iterations 0).
set -euo pipefail

repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
workers="$(nproc)"
grid="$repo/grids/paper-demo"
scenario="$repo/scenarios/reference/scenario.yaml"
starts=3
max_iterations=20
seed=1
db="out/spingrasp.db"
domain=""
table=""
lease_s=20
max_attempts=3
mating_point=off
stage1_stall=""
linear_solver=""
bin_dir="${SPINGRASP_BIN_DIR:-}"
log_dir=""

usage() {
  cat <<EOF
Usage: deploy/run-local.sh [options]
Builds a look-up table with a coordinator and local workers over DDS on loopback.

  --workers N          worker processes (default: nproc = $(nproc))
  --scenario FILE      scenario YAML (default: scenarios/reference/scenario.yaml; scenarios/rim-top,
                       scenarios/rim-top-rolled: the main job's, each with its README)
  --grid FILE          grid file (default: grids/paper-demo, 64 points; grids/full-560, grids/protocol-dense, grids/tiny)
  --starts N           random starts per grid point (default: $starts; the paper: 100)
  --max-iterations N   solver iterations per start (default: $max_iterations; 0 = the table-generation preset,
                       as spingrasp-coordinator and deploy/spingrasp.slurm read it)
  --seed N             table seed (default: $seed)
  --db FILE            SQLite database (default: $db, relative to the current folder)
  --table NAME         table name (default: <grid>-s<starts>-seed<seed>[-it<max-iterations>][-mp|-mpf][-nostall|-stall<W>][-mumps])
  --mating-point MODE  off (default: the Observation Point, as the paper), free (the mating point an NLP
                       variable at every point) or fallback (freed only where no start from the
                       Observation Point is feasible: twice the CPU at those points); see
                       spingrasp-coordinator --help
  --stage1-stall RULE  stop a start's first approach stage once it stalls: W,REDUCTION,INFEASIBILITY or
                       off (default: the coordinator's, 30,0.9,0.1; see spingrasp-coordinator --help)
  --linear-solver S    the KKT systems' linear solver: kkt-ldl (default, the coordinator's) or mumps (the
                       default until 2026-12-21: resume a table built with MUMPS with --linear-solver mumps)
  --domain ID          DDS domain id 0..230 (default: random in 116..230; the tests use 1..115)
  --lease-s S          task lease (default: $lease_s)
  --max-attempts N     attempts before a task is marked failed (default: $max_attempts)
  --bin DIR            folder with spingrasp-coordinator and spingrasp-worker
                       (default: \$SPINGRASP_BIN_DIR, else the first of build/bin, build-*/bin, an installed
                       tree's bin/ that has both)
  --logs DIR           worker logs (default: <db folder>/logs)
  -h, --help           this text

Exit code: the coordinator's (0 complete, 1 complete with failed tasks, 2 bad input, 3 internal
error, 4 interrupted: run again to resume).
EOF
}

die() { echo "run-local.sh: $*" >&2; exit 2; }
need_value() { [[ $# -ge 2 && -n "$2" ]] || die "$1 needs a value"; }

while [[ $# -gt 0 ]]; do
  case "$1" in
    --workers) need_value "$@"; workers="$2"; shift 2 ;;
    --grid) need_value "$@"; grid="$2"; shift 2 ;;
    --scenario) need_value "$@"; scenario="$2"; shift 2 ;;
    --starts) need_value "$@"; starts="$2"; shift 2 ;;
    --max-iterations) need_value "$@"; max_iterations="$2"; shift 2 ;;
    --seed) need_value "$@"; seed="$2"; shift 2 ;;
    --db) need_value "$@"; db="$2"; shift 2 ;;
    --table) need_value "$@"; table="$2"; shift 2 ;;
    --domain) need_value "$@"; domain="$2"; shift 2 ;;
    --lease-s) need_value "$@"; lease_s="$2"; shift 2 ;;
    --max-attempts) need_value "$@"; max_attempts="$2"; shift 2 ;;
    --mating-point) need_value "$@"; mating_point="$2"; shift 2 ;;
    --stage1-stall) need_value "$@"; stage1_stall="$2"; shift 2 ;;
    --linear-solver) need_value "$@"; linear_solver="$2"; shift 2 ;;
    --bin) need_value "$@"; bin_dir="$2"; shift 2 ;;
    --logs) need_value "$@"; log_dir="$2"; shift 2 ;;
    -h|--help) usage; exit 0 ;;
    *) usage >&2; die "unknown option '$1'" ;;
  esac
done

[[ "$workers" =~ ^[1-9][0-9]*$ ]] || die "--workers must be a positive integer, got '$workers'"
[[ "$starts" =~ ^[1-9][0-9]*$ ]] || die "--starts must be a positive integer, got '$starts'"
[[ "$max_iterations" =~ ^[0-9]+$ ]] || die "--max-iterations must be a non-negative integer, got '$max_iterations'"
[[ "$seed" =~ ^[0-9]+$ ]] || die "--seed must be a non-negative integer, got '$seed'"
# 116..230: the tests take 1..115 (tests/support/dds_test_domain.h), so a local job never meets them.
if [[ -z "$domain" ]]; then domain=$(( (RANDOM % 115) + 116 )); fi
[[ "$domain" =~ ^[0-9]+$ && "$domain" -le 230 ]] || die "--domain must be in 0..230, got '$domain'"

if [[ -z "$bin_dir" ]]; then
  # A repository's build, or an installed tree (this script in <prefix>/share/spingrasp/deploy).
  for candidate in "$repo/build/bin" "$repo"/build-*/bin "$repo/../../bin"; do
    if [[ -x "$candidate/spingrasp-coordinator" && -x "$candidate/spingrasp-worker" ]]; then
      bin_dir="$(cd "$candidate" && pwd)"
      break
    fi
  done
fi
[[ -n "$bin_dir" && -x "$bin_dir/spingrasp-coordinator" && -x "$bin_dir/spingrasp-worker" ]] ||
  die "spingrasp-coordinator and spingrasp-worker not found; build them (cmake --build build --target spingrasp-coordinator spingrasp-worker) or pass --bin"

grid_name="$(basename "$grid")"
if [[ -z "$table" ]]; then
  table="${grid_name}-s${starts}-seed${seed}"
  [[ "$max_iterations" -gt 0 ]] && table="${table}-it${max_iterations}"
  # The coordinator's own default names (coordinator/service.h DefaultTableName).
  [[ "$mating_point" == free ]] && table="${table}-mp"
  [[ "$mating_point" == fallback ]] && table="${table}-mpf"
  [[ "$stage1_stall" == off ]] && table="${table}-nostall"
  [[ -n "$stage1_stall" && "$stage1_stall" != off && "$stage1_stall" != 30,0.9,0.1 ]] &&
    table="${table}-stall${stage1_stall%%,*}"
  [[ "$linear_solver" == mumps ]] && table="${table}-mumps"
fi
[[ -n "$log_dir" ]] || log_dir="$(dirname "$db")/logs"
export CYCLONEDDS_URI="file://$repo/deploy/cyclonedds-loopback.xml"

coordinator_args=(--db "$db" --grid "$grid" --scenario "$scenario" --table "$table" --starts "$starts"
                  --seed "$seed" --domain "$domain" --lease-s "$lease_s" --max-attempts "$max_attempts"
                  --max-iterations "$max_iterations" --mating-point "$mating_point" --exit-when-done)
[[ -n "$stage1_stall" ]] && coordinator_args+=(--stage1-stall "$stage1_stall")
[[ -n "$linear_solver" ]] && coordinator_args+=(--linear-solver "$linear_solver")

worker_pids=()
coordinator_pid=""
stop_workers() {
  [[ ${#worker_pids[@]} -gt 0 ]] || return 0
  kill -TERM "${worker_pids[@]}" 2>/dev/null || true
  # A worker stops after its current start; give it time, then a second signal stops it at once.
  for _ in $(seq 1 100); do
    local alive=0
    for pid in "${worker_pids[@]}"; do kill -0 "$pid" 2>/dev/null && alive=1; done
    [[ $alive -eq 0 ]] && break
    sleep 0.2
  done
  kill -TERM "${worker_pids[@]}" 2>/dev/null || true
  wait "${worker_pids[@]}" 2>/dev/null || true
  worker_pids=()
}
on_signal() {
  echo "run-local.sh: interrupted; stopping the coordinator and the workers (run again to resume)" >&2
  [[ -n "$coordinator_pid" ]] && kill -TERM "$coordinator_pid" 2>/dev/null || true
}
trap on_signal INT TERM
trap stop_workers EXIT

# Bad input (grid, scenario, database) makes the coordinator exit 2 at once; the workers are then stopped.
mkdir -p "$log_dir"
budget="$max_iterations"
[[ "$max_iterations" -eq 0 ]] && budget="preset"
echo "run-local.sh: table '$table' in $db: grid $grid, $starts starts, max iterations $budget," \
     "$workers workers, DDS domain $domain (loopback); worker logs in $log_dir" >&2
start_time=$(date +%s)
for i in $(seq 1 "$workers"); do
  "$bin_dir/spingrasp-worker" --domain "$domain" --worker-id "$(hostname)-local$i" >"$log_dir/worker-$i.log" 2>&1 &
  worker_pids+=($!)
done

set +e
"$bin_dir/spingrasp-coordinator" "${coordinator_args[@]}" &
coordinator_pid=$!
wait "$coordinator_pid"
code=$?
# A signal interrupts `wait`; wait again for the coordinator's own exit.
while kill -0 "$coordinator_pid" 2>/dev/null; do wait "$coordinator_pid"; code=$?; done
set -e
stop_workers
elapsed=$(( $(date +%s) - start_time ))
echo "run-local.sh: coordinator exited with code $code after ${elapsed} s" >&2

if [[ $code -eq 0 || $code -eq 1 ]]; then
  q="'${table//\'/\'\'}'"
  cat <<EOF

The table is in $db. Its state (tables, progress, failed tasks and why):

  $bin_dir/spingrasp-status --db $db --table $q

Look at it with sqlite3 (docs/table-service.md has more):

  # progress and attempts per state
  sqlite3 -header -column $db "SELECT state, count(*), sum(attempts), sum(duplicates) FROM tasks JOIN tables USING (table_id) WHERE name = $q GROUP BY state;"
  # convergence per grid point: feasible and converged starts
  sqlite3 -header -column $db "SELECT t.task_id, t.phi1_deg, t.phi2_deg, t.phi3_deg, t.spin_deg_s, sum(s.feasible) AS feasible, sum(s.approach_status IN ('solved','acceptable')) AS converged, count(*) AS starts FROM tasks t JOIN tables USING (table_id) JOIN starts s USING (table_id, task_id) WHERE name = $q GROUP BY t.task_id;"
  # the look-up entries (best feasible start by Gamma_margin per grid point)
  sqlite3 -header -column $db "SELECT task_id, phi1_deg, phi2_deg, phi3_deg, spin_deg_s, start_index, gamma_margin, feasible_starts FROM lookup JOIN tables USING (table_id) WHERE name = $q ORDER BY gamma_margin;"
  # p1 of an entry, element by element
  sqlite3 $db "SELECT json_extract(p1, '\\\$[0]'), json_extract(p1, '\\\$[1]'), json_array_length(p1) FROM lookup JOIN tables USING (table_id) WHERE name = $q LIMIT 1;"
EOF
  if command -v sqlite3 >/dev/null 2>&1; then
    echo
    sqlite3 -header -column "$db" "SELECT state, count(*) AS tasks, sum(attempts) AS attempts, sum(duplicates) AS duplicates FROM tasks JOIN tables USING (table_id) WHERE name = $q GROUP BY state;"
  fi
fi
exit "$code"
