# Sourced by the daemon benchmarks (reply_isolation.sh, daemon_group_throughput.sh): finds the
# executables, makes the work folder, points Cyclone DDS at loopback and imports the shipped
# reference entries as table 'shipped' of "$work/tables.db". Expects $repo, $bin_dir (may be empty),
# $keep (may be empty) and $bench_name; sets $bin_dir, $work and $scenario.
if [[ -z "$bin_dir" ]]; then
  for candidate in "$repo/build/bin" "$repo"/build-*/bin; do
    if [[ -x "$candidate/spingrasp-daemon" && -x "$candidate/spingrasp-plan" && -x "$candidate/spingrasp-table" ]]; then
      bin_dir="$candidate"
      break
    fi
  done
fi
for exe in spingrasp-daemon spingrasp-plan spingrasp-table; do
  [[ -x "$bin_dir/$exe" ]] || { echo "$bench_name: $exe not found (build it, or pass --bin DIR)" >&2; exit 2; }
done
work="${keep:-$(mktemp -d /tmp/spingrasp-bench-XXXXXX)}"
mkdir -p "$work"
export CYCLONEDDS_URI="file://$repo/deploy/cyclonedds-loopback.xml"
scenario="$repo/scenarios/reference/scenario.yaml"
"$bin_dir/spingrasp-table" import --db "$work/tables.db" --file "$repo/scenarios/reference/tables/protocol-dense-s10-seed5-mpf.json" \
  --table shipped --scenario "$scenario" >"$work/import.log" 2>&1
