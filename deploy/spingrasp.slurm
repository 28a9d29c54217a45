#!/usr/bin/env bash
# Builds one look-up table on a Slurm allocation: the coordinator on the first node, one worker per
# core on every node (the first node's workers share it with the coordinator, which needs little CPU),
# DDS over the cluster network without multicast (deploy/cyclonedds-cluster.xml; every worker's only
# peer is the first node). Submit from the repository (or set SPINGRASP_REPO):
#
#   SPINGRASP_BIN_DIR=$PWD/build/bin sbatch --nodes=8 deploy/spingrasp.slurm --grid grids/full-560 --starts 100
#
# Arguments after the script go to spingrasp-coordinator. Environment:
#   SPINGRASP_BIN_DIR    executables (default: $SPINGRASP_REPO/build/bin)
#   SPINGRASP_DB         database on the FIRST node's local disk (default: /tmp/spingrasp-$SLURM_JOB_ID.db;
#                        SQLite WAL does not work over NFS/Lustre); copied to the submit folder at the end
#   SPINGRASP_DOMAIN     DDS domain id (default: 1 + job id mod 230, so concurrent jobs do not meet)
#   SPINGRASP_DDS_INTERFACE  cluster network interface (default eth0)
#   SPINGRASP_SECURITY_DIR   set it (deploy/make-security.sh) to run secured
#   SPINGRASP_WORKERS_PER_NODE  default: the CPUs Slurm gives the node
# Exit code: the coordinator's (0 complete, 1 complete with failed tasks, 2 bad input, 3 internal
# error, 4 stopped: submit again with the same arguments to resume the table).
#SBATCH --job-name=spingrasp-table
#SBATCH --nodes=2
#SBATCH --ntasks-per-node=1
#SBATCH --exclusive
#SBATCH --time=24:00:00
#SBATCH --signal=B:TERM@120
set -euo pipefail

repo="${SPINGRASP_REPO:-${SLURM_SUBMIT_DIR:-$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)}}"
bin="${SPINGRASP_BIN_DIR:-$repo/build/bin}"
job="${SLURM_JOB_ID:?run this with sbatch}"
db="${SPINGRASP_DB:-/tmp/spingrasp-$job.db}"
domain="${SPINGRASP_DOMAIN:-$(( job % 230 + 1 ))}"
mapfile -t nodes < <(scontrol show hostnames "$SLURM_JOB_NODELIST")
first="${nodes[0]}"
for exe in spingrasp-coordinator spingrasp-worker; do
  [[ -x "$bin/$exe" ]] || { echo "spingrasp.slurm: $bin/$exe not found (set SPINGRASP_BIN_DIR)" >&2; exit 2; }
done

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
export CYCLONEDDS_URI="file://$repo/deploy/cyclonedds-cluster.xml"
if [[ -n "${SPINGRASP_SECURITY_DIR:-}" ]]; then
  export CYCLONEDDS_URI="$CYCLONEDDS_URI,file://$repo/deploy/cyclonedds-secure.xml"
fi
export SPINGRASP_LOG_FORMAT="${SPINGRASP_LOG_FORMAT:-json}"
log_dir="${SLURM_SUBMIT_DIR:-$PWD}/spingrasp-$job-logs"
mkdir -p "$log_dir"
echo "spingrasp.slurm: job $job, ${#nodes[@]} nodes, coordinator on $first, DDS domain $domain, database $first:$db," \
     "logs in $log_dir" >&2

# Workers: one srun task per node starting one worker per CPU; each stops on SIGTERM after its start.
srun --nodes="${#nodes[@]}" --ntasks-per-node=1 --overlap --kill-on-bad-exit=0 \
  env SPINGRASP_IDENTITY=worker bash -c '
    n="${SPINGRASP_WORKERS_PER_NODE:-${SLURM_CPUS_ON_NODE:-$(nproc)}}"
    pids=()
    for i in $(seq "$n"); do
      "'"$bin"'/spingrasp-worker" --domain "'"$domain"'" --worker-id "$(hostname -s)-$i" \
        >"'"$log_dir"'/worker-$(hostname -s)-$i.log" 2>&1 &
      pids+=($!)
    done
    trap "kill -TERM \${pids[*]} 2>/dev/null" TERM INT
    wait' &
workers=$!

set +e
srun --nodes=1 --ntasks=1 --nodelist="$first" --overlap \
  env SPINGRASP_IDENTITY=coordinator "$bin/spingrasp-coordinator" --db "$db" --domain "$domain" \
  --scenario "$repo/scenarios/reference/scenario.yaml" --exit-when-done "$@" 2>"$log_dir/coordinator.log" &
coordinator=$!
trap 'kill -TERM "$coordinator" 2>/dev/null' TERM INT
wait "$coordinator"
code=$?
while kill -0 "$coordinator" 2>/dev/null; do wait "$coordinator"; code=$?; done
set -e

kill -TERM "$workers" 2>/dev/null || true   # srun forwards SIGTERM to the worker tasks
wait "$workers" 2>/dev/null || true
if [[ "$db" == /tmp/* && ( $code -eq 0 || $code -eq 1 || $code -eq 4 ) ]]; then
  srun --nodes=1 --ntasks=1 --nodelist="$first" --overlap sqlite3 "$db" ".backup '${SLURM_SUBMIT_DIR:-$PWD}/spingrasp-$job.db'" ||
    echo "spingrasp.slurm: copying the database back failed; it is at $first:$db" >&2
fi
echo "spingrasp.slurm: coordinator exited with code $code" >&2
exit "$code"
