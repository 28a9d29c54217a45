#!/usr/bin/env bash
# Builds one look-up table on a Slurm allocation: the coordinator on the first node (in this batch
# shell, which Slurm runs there), one worker per core on every node (an srun step; the first node's
# workers share it with the coordinator, which needs little CPU), DDS over the cluster network without
# multicast (deploy/cyclonedds-cluster.xml; every worker's only peer is the first node). From an
# installed tree (cmake --install build --prefix /opt/spingrasp):
#
#   sbatch --nodes=8 /opt/spingrasp/share/spingrasp/deploy/spingrasp.slurm --grid grids/full-560 --starts 100 --max-iterations 0
#
# Arguments after the script go to spingrasp-coordinator; a relative --grid is looked up in the
# submit folder, then in the installed data (spingrasp-coordinator --help). Environment:
#   SPINGRASP_PREFIX     an installed tree (P/bin, P/share/spingrasp); default: the prefix this script
#                        was installed into, else SPINGRASP_REPO
#   SPINGRASP_REPO       a repository with its build in build/ (default: the submit folder)
#   SPINGRASP_BIN_DIR    the executables (default: <prefix>/bin, or <repo>/build/bin)
#   SPINGRASP_OUT        the database kept between jobs (default: <submit folder>/spingrasp.db): copied to
#                        the first node's local disk at the start when it exists, copied back at the end
#                        (also after a stop or scancel), so submitting again resumes the table
#   SPINGRASP_DB         the working copy on the FIRST node's local disk (default: /tmp/spingrasp-$SLURM_JOB_ID.db;
#                        SQLite WAL does not work over NFS/Lustre)
#   SPINGRASP_DOMAIN     DDS domain id (default: 1 + job id mod 230, so concurrent jobs do not meet)
#   SPINGRASP_DDS_INTERFACE  cluster network interface (default eth0)
#   SPINGRASP_SECURITY_DIR   set it (deploy/make-security.sh) to run secured
#   SPINGRASP_WORKERS_PER_NODE  default: the CPUs Slurm gives the node
# Stopping: at the time limit (--signal below) or `scancel --batch --signal=TERM JOB`, the workers get
# SIGTERM, finish their current start and give their task back, then the coordinator stops; a plain
# `scancel JOB` stops the coordinator at once and kills the workers (their tasks go back to pending
# when the table is resumed). Either way the database is copied back to SPINGRASP_OUT.
# Exit code: the coordinator's (0 complete, 1 complete with failed tasks, 2 bad input, 3 internal
# error, 4 stopped: submit again with the same arguments to resume the table).
#SBATCH --job-name=spingrasp-table
#SBATCH --nodes=2
#SBATCH --ntasks-per-node=1
#SBATCH --exclusive
#SBATCH --time=24:00:00
#SBATCH --signal=B:TERM@120
set -euo pipefail

installed_prefix=""   # written by cmake --install
submit="${SLURM_SUBMIT_DIR:-$PWD}"
if [[ -n "${SPINGRASP_PREFIX:-}" || ( -z "${SPINGRASP_REPO:-}" && -n "$installed_prefix" ) ]]; then
  prefix="${SPINGRASP_PREFIX:-$installed_prefix}"
  bin="${SPINGRASP_BIN_DIR:-$prefix/bin}"
  share="$prefix/share/spingrasp"
else
  share="${SPINGRASP_REPO:-$submit}"
  bin="${SPINGRASP_BIN_DIR:-$share/build/bin}"
fi
job="${SLURM_JOB_ID:?run this with sbatch}"
db="${SPINGRASP_DB:-/tmp/spingrasp-$job.db}"
out="${SPINGRASP_OUT:-$submit/spingrasp.db}"
domain="${SPINGRASP_DOMAIN:-$(( job % 230 + 1 ))}"
mapfile -t nodes < <(scontrol show hostnames "$SLURM_JOB_NODELIST")
first="${nodes[0]}"
for exe in spingrasp-coordinator spingrasp-worker; do
  [[ -x "$bin/$exe" ]] || { echo "spingrasp.slurm: $bin/$exe not found (set SPINGRASP_PREFIX, SPINGRASP_REPO or SPINGRASP_BIN_DIR)" >&2; exit 2; }
done
[[ -f "$share/deploy/cyclonedds-cluster.xml" ]] ||
  { echo "spingrasp.slurm: $share/deploy/cyclonedds-cluster.xml not found (set SPINGRASP_PREFIX or SPINGRASP_REPO)" >&2; exit 2; }

export SPINGRASP_DDS_INTERFACE="${SPINGRASP_DDS_INTERFACE:-eth0}"
# The peer is the first node's address on that interface, not its name: every process binds its DDS
# sockets to that address (deploy/README.md, "Bound to the interface"), and a node's own name may
# resolve to 127.0.1.1 there (Debian's /etc/hosts), where nothing listens. This script runs on the
# first node.
first_address="$(ip -4 -o addr show dev "$SPINGRASP_DDS_INTERFACE" 2>/dev/null | awk '{ split($4, a, "/"); print a[1]; exit }')"
[[ -n "$first_address" ]] || {
  echo "spingrasp.slurm: interface '$SPINGRASP_DDS_INTERFACE' has no IPv4 address on $first (set SPINGRASP_DDS_INTERFACE)" >&2
  exit 2
}
export SPINGRASP_DDS_PEER_COORDINATOR="$first_address"
export CYCLONEDDS_URI="file://$share/deploy/cyclonedds-cluster.xml"
if [[ -n "${SPINGRASP_SECURITY_DIR:-}" ]]; then
  export CYCLONEDDS_URI="$CYCLONEDDS_URI,file://$share/deploy/cyclonedds-secure.xml"
fi
export SPINGRASP_LOG_FORMAT="${SPINGRASP_LOG_FORMAT:-json}"
# Relative paths among the coordinator's arguments are the submit folder's (sbatch runs this there)
# or the installed data's; the executables look there themselves.
export SPINGRASP_DATA_DIR="${SPINGRASP_DATA_DIR:-$share}"
log_dir="$submit/spingrasp-$job-logs"
mkdir -p "$log_dir"
if [[ -f "$out" ]]; then
  sqlite3 "$out" ".backup '$db'" || { echo "spingrasp.slurm: cannot copy $out to $first:$db" >&2; exit 2; }
  resumed=" (from $out)"
else
  resumed=""
fi
echo "spingrasp.slurm: job $job, ${#nodes[@]} nodes, coordinator on $first, DDS domain $domain, database $first:$db$resumed," \
     "logs in $log_dir" >&2

# Workers: one srun task per node starting one worker per CPU. Slurm signals every process of a step,
# so a step signal reaches each worker itself; its shell only notes the signal and waits for them, so
# that the step lasts until the last worker has stopped. A signal that comes while the shell is still
# starting workers (a coordinator that exits at once, on bad input) reaches only those already
# running: the shell starts no more and passes it on to any started since, which would otherwise
# wait for a coordinator forever and hold the job. A signal sent before the shell ran at all is lost,
# so signal_workers also leaves a marker in the log folder (which every node writes to), and a shell
# that finds it starts no worker. Worker ids carry the Slurm node name, which is unique where host
# names may not be.
srun --nodes="${#nodes[@]}" --ntasks-per-node=1 --overlap --kill-on-bad-exit=0 --job-name=spingrasp-workers \
  env SPINGRASP_IDENTITY=worker bash -c '
    n="${SPINGRASP_WORKERS_PER_NODE:-${SLURM_CPUS_ON_NODE:-$(nproc)}}"
    node="${SLURMD_NODENAME:-$(hostname -s)}"
    pids=() stopped=0 running_at_stop=0
    trap "stopped=1; running_at_stop=\${#pids[@]}" TERM INT
    [ ! -e "'"$log_dir"'/workers-stopped" ] || stopped=1
    for i in $(seq "$n"); do
      [ "$stopped" -eq 0 ] || break
      "'"$bin"'/spingrasp-worker" --domain "'"$domain"'" --worker-id "$node-$i" \
        >"'"$log_dir"'/worker-$node-$i.log" 2>&1 &
      pids+=($!)
    done
    if [ "$stopped" -eq 1 ] && [ "${#pids[@]}" -gt "$running_at_stop" ]; then
      kill -TERM "${pids[@]:$running_at_stop}" 2>/dev/null
    fi
    until wait; do :; done' &
workers=$!

# SIGTERM to the worker step (not to srun, which would answer with SIGKILL): each worker finishes its
# current start, gives its task back to the coordinator and says goodbye; then the step ends.
workers_signalled=0
signal_workers() {
  [[ $workers_signalled -eq 0 ]] || return 0
  workers_signalled=1
  : > "$log_dir/workers-stopped" 2>/dev/null || true  # the signal below must go out regardless
  local steps
  steps="$(squeue -h -s -j "$job" -o '%i %j' 2>/dev/null | awk '$2 == "spingrasp-workers" { print $1 }')"
  if [[ -z "$steps" ]] || ! scancel --signal=TERM $steps 2>/dev/null; then
    kill -TERM "$workers" 2>/dev/null || true
  fi
}

set +e
env SPINGRASP_IDENTITY=coordinator "$bin/spingrasp-coordinator" --db "$db" --domain "$domain" \
  --scenario "$share/scenarios/reference/scenario.yaml" --exit-when-done "$@" 2>"$log_dir/coordinator.log" &
coordinator=$!
# A TERM (the time limit's --signal, scancel) cuts a wait short: the workers are stopped first, so that
# their tasks go back while the coordinator still listens, then the coordinator. A plain scancel has
# stopped the coordinator as well; then the workers are not waited for before the copy back.
stop_requested=0
trap 'stop_requested=1' TERM INT
code=""
while [[ -z "$code" ]]; do
  wait "$coordinator"
  status=$?
  if [[ $stop_requested -eq 0 || $status -le 128 ]]; then code=$status; break; fi
  # The trap cut the wait short; the next wait returns the coordinator's own code.
  stop_requested=0
  [[ $workers_signalled -eq 0 ]] || continue
  echo "spingrasp.slurm: stop requested; stopping the workers, then the coordinator" >&2
  signal_workers
  # Polled, not `wait -n`, which older bash (4.x, still on many clusters) lacks.
  while kill -0 "$workers" 2>/dev/null && kill -0 "$coordinator" 2>/dev/null; do sleep 1; done
  kill -TERM "$coordinator" 2>/dev/null
done
set -e

if [[ $code -eq 0 || $code -eq 1 || $code -eq 4 ]]; then
  # .backup reads a consistent snapshot; the rename makes the copy appear whole or not at all.
  if sqlite3 "$db" ".backup '$out.part-$job'" && mv -f "$out.part-$job" "$out"; then
    echo "spingrasp.slurm: database copied to $out" >&2
    [[ -n "${SPINGRASP_DB:-}" ]] || rm -f "$db" "$db-wal" "$db-shm" "$db.lock"
  else
    rm -f "$out.part-$job"
    echo "spingrasp.slurm: copying the database back failed; it is at $first:$db (copy it to $out to resume)" >&2
  fi
fi
echo "spingrasp.slurm: coordinator exited with code $code" >&2
signal_workers
wait "$workers" 2>/dev/null || true
exit "$code"
