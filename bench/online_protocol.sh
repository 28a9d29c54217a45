#!/usr/bin/env bash
# The paper's online protocol over several trial seeds against spingrasp-daemon over DDS on loopback
# (deploy/evaluate-local.sh once per seed: 100 trials each by default, paper and extended mode, every
# success re-checked by the client), then bench/evaluation_summary.py over the trial files: success
# with 95% intervals, the spread over seeds, by spin sign, per-trial median and p90, failures by check.
# Prints the machine and the settings first; asserts nothing.
#
#   bench/online_protocol.sh --db FILE --table NAME --out DIR [--seeds "101 102 103 104 105"]
#                            [--trials 100] [--mode both] [--budget 10] [--daemon-option OPT]...
set -euo pipefail
repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
db="" table="" out="" seeds="101 102 103 104 105" trials=100 mode=both budget=10
daemon_options=()
die() { echo "online_protocol.sh: $*" >&2; exit 2; }
while [[ $# -gt 0 ]]; do
  case "$1" in
    --db) db="$2"; shift 2 ;;
    --table) table="$2"; shift 2 ;;
    --out) out="$2"; shift 2 ;;
    --seeds) seeds="$2"; shift 2 ;;
    --trials) trials="$2"; shift 2 ;;
    --mode) mode="$2"; shift 2 ;;
    --budget) budget="$2"; shift 2 ;;
    --daemon-option) daemon_options+=(--daemon-option "$2"); shift 2 ;;
    -h|--help) sed -n '2,9p' "$0"; exit 0 ;;
    *) die "unknown option '$1' (--help)" ;;
  esac
done
[[ -n "$db" && -n "$table" && -n "$out" ]] || die "--db, --table and --out are required"
mkdir -p "$out"
{
  echo "# online_protocol: $(date -u +%Y-%m-%dT%H:%MZ), $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'),"
  echo "#   $(nproc) cores, load $(cut -d' ' -f1-3 /proc/loadavg); table '$table' of $db; seeds $seeds;"
  echo "#   $trials trials per seed, mode $mode, budget $budget s; daemon options: ${daemon_options[*]:-none}"
} | tee "$out/settings.txt"
files=()
for seed in $seeds; do
  "$repo/deploy/evaluate-local.sh" --db "$db" --table "$table" --trials "$trials" --seed "$seed" --mode "$mode" \
    --budget "$budget" --out "$out/seed$seed" ${daemon_options[@]+"${daemon_options[@]}"} > "$out/seed$seed.log" 2>&1 ||
    die "seed $seed failed (see $out/seed$seed.log)"
  files+=("$out/seed$seed/trials.csv")
  echo "seed $seed done"
done
python3 "$repo/bench/evaluation_summary.py" "${files[@]}" | tee "$out/summary.txt"
