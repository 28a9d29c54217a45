#!/usr/bin/env bash
# The online half of the main job: starts spingrasp-daemon on a table of a SQLite file, runs the
# paper's evaluation protocol against it over DDS on loopback (spingrasp-evaluate --daemon, every plan
# re-checked by the client's own re-simulation), prints the success rates and planning times next to
# the paper's (90%, 102 s mean), and stops the daemon. deploy/setup.sh run calls it after the table
# build; it can be run on its own on any table.
set -euo pipefail
repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
db="out/spingrasp.db"
table=""
trials=20
budget=10
mode="both"
seed=1
domain=""
out_dir=""
bin_dir="${SPINGRASP_BIN_DIR:-}"
extra=()
daemon_options=()
usage() {
  cat <<EOF
Usage: deploy/evaluate-local.sh [options]
Starts spingrasp-daemon on a table and evaluates it over DDS on loopback (the paper's protocol, IV-B).
  --db FILE       SQLite database (default: $db)
  --table NAME    table (default: the most recently updated table in the database)
  --trials N      random trials (default: $trials; the paper: 100)
  --budget S      time budget per plan [s] (default: $budget)
  --mode M        paper, extended or both (default: $mode)
  --seed N        trial seed (default: $seed)
  --domain ID     DDS domain id 0..230 (default: random in 116..230; the tests use 1..115)
  --out DIR       trial CSV, pictures and the replay of the first success, replay.html (default:
                  <db folder>/evaluation-<table>)
  --bin DIR       folder with spingrasp-daemon and spingrasp-evaluate (default: \$SPINGRASP_BIN_DIR,
                  else the first of build/bin, build-*/bin that has both)
  --daemon-option OPT  one more spingrasp-daemon option (repeatable), e.g. --daemon-option
                  --paper-neighbours=2 or --daemon-option --candidate-threads=1 (spingrasp-daemon --help)
  -h, --help      this text
  -- ARGS         further spingrasp-evaluate options, e.g. -- --phi1 30 30 --phi2 0 0 (trial ranges)
Exit code: spingrasp-evaluate's (0 ran, whatever the success rate; 2 bad input; 3 internal error),
or 2 if the daemon could not be started.
EOF
}
die() { echo "evaluate-local.sh: $*" >&2; exit 2; }
need_value() { [[ $# -ge 2 && -n "$2" ]] || die "$1 needs a value"; }
while [[ $# -gt 0 ]]; do
  case "$1" in
    --db) need_value "$@"; db="$2"; shift 2 ;;
    --table) need_value "$@"; table="$2"; shift 2 ;;
    --trials) need_value "$@"; trials="$2"; shift 2 ;;
    --budget) need_value "$@"; budget="$2"; shift 2 ;;
    --mode) need_value "$@"; mode="$2"; shift 2 ;;
    --seed) need_value "$@"; seed="$2"; shift 2 ;;
    --domain) need_value "$@"; domain="$2"; shift 2 ;;
    --out) need_value "$@"; out_dir="$2"; shift 2 ;;
    --bin) need_value "$@"; bin_dir="$2"; shift 2 ;;
    --daemon-option) need_value "$@"; daemon_options+=("$2"); shift 2 ;;
    -h|--help) usage; exit 0 ;;
    --) shift; extra=("$@"); break ;;
    *) usage >&2; die "unknown option '$1'" ;;
  esac
done
[[ -f "$db" ]] || die "database '$db' does not exist (build a table first: deploy/run-local.sh)"
[[ "$trials" =~ ^[1-9][0-9]*$ ]] || die "--trials must be a positive integer, got '$trials'"
[[ "$seed" =~ ^[0-9]+$ ]] || die "--seed must be a non-negative integer, got '$seed'"
# 116..230: the tests take 1..115 (tests/support/dds_test_domain.h), so a local job never meets them.
if [[ -z "$domain" ]]; then domain=$(( (RANDOM % 115) + 116 )); fi
[[ "$domain" =~ ^[0-9]+$ && "$domain" -le 230 ]] || die "--domain must be in 0..230, got '$domain'"
if [[ -z "$bin_dir" ]]; then
  # A repository's build, or an installed tree (this script in <prefix>/share/spingrasp/deploy).
  for candidate in "$repo/build/bin" "$repo"/build-*/bin "$repo/../../bin"; do
    if [[ -x "$candidate/spingrasp-daemon" && -x "$candidate/spingrasp-evaluate" ]]; then
      bin_dir="$(cd "$candidate" && pwd)"
      break
    fi
  done
fi
[[ -n "$bin_dir" && -x "$bin_dir/spingrasp-daemon" && -x "$bin_dir/spingrasp-evaluate" ]] ||
  die "spingrasp-daemon and spingrasp-evaluate not found; build them or pass --bin"
if [[ -z "$table" ]]; then
  command -v sqlite3 > /dev/null || die "no --table given and sqlite3 is not installed to find one"
  table="$(sqlite3 -readonly "$db" "SELECT name FROM tables ORDER BY updated_at DESC LIMIT 1;")" ||
    die "cannot read the tables of '$db'"
  [[ -n "$table" ]] || die "'$db' holds no table"
fi
[[ -n "$out_dir" ]] || out_dir="$(dirname "$db")/evaluation-$table"
mkdir -p "$out_dir"
export CYCLONEDDS_URI="file://$repo/deploy/cyclonedds-loopback.xml"

daemon_log="$out_dir/daemon.log"
"$bin_dir/spingrasp-daemon" --db "$db" --table "$table" --domain "$domain" ${daemon_options[@]+"${daemon_options[@]}"} \
  > "$daemon_log" 2>&1 &
daemon_pid=$!
stop_daemon() {
  kill -TERM "$daemon_pid" 2>/dev/null || true
  wait "$daemon_pid" 2>/dev/null || true
}
trap stop_daemon EXIT
trap 'echo "evaluate-local.sh: interrupted" >&2; exit 4' INT TERM
# The daemon logs each table it loaded; wait for that (or its early exit) before sending trials.
for _ in $(seq 1 300); do
  grep -q "table '$table'" "$daemon_log" 2>/dev/null && break
  kill -0 "$daemon_pid" 2>/dev/null || { cat "$daemon_log" >&2; die "spingrasp-daemon exited early (log above)"; }
  sleep 0.1
done
grep "table '$table'" "$daemon_log" | head -1 | sed 's/^/daemon: /'

echo "evaluating table '$table' of $db: $trials trials, mode $mode, budget $budget s, DDS domain $domain"
status=0
rm -f "$out_dir/replay.html"  # an earlier run's: this one writes its own where a trial succeeds
"$bin_dir/spingrasp-evaluate" --db "$db" --table "$table" --daemon --recheck --domain "$domain" \
  --trials "$trials" --seed "$seed" --mode "$mode" --budget "$budget" \
  --csv "$out_dir/trials.csv" --plots "$out_dir" --view "$out_dir/replay.html" ${extra[@]+"${extra[@]}"} || status=$?
echo "trials: $out_dir/trials.csv; pictures: $out_dir/*.svg; daemon log: $daemon_log"
[[ -f "$out_dir/replay.html" ]] && echo "the first successful trial in 3D: open $out_dir/replay.html in a browser"
exit "$status"
