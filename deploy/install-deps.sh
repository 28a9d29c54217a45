#!/usr/bin/env bash
# Installs the Debian 12 packages SpinGrasp builds against (the list below; README "Set-up"),
# only those that are missing, so a second run is a no-op. Needs root (or sudo).
set -euo pipefail
packages=(
  build-essential cmake pkg-config git
  libeigen3-dev libfcl-dev libccd-dev coinor-libipopt-dev
  # LAPACK's Bunch-Kaufman (dsytrf) for the KKT solver KktLdl (planner/solver/kkt_ldl.cc); Ipopt's
  # packages pull it in too, but we call it directly
  liblapack-dev
  cyclonedds-dev cyclonedds-tools libcycloneddsidl0
  libboost-dev libsqlite3-dev sqlite3
  liburdfdom-dev libyaml-cpp-dev nlohmann-json3-dev
  libcli11-dev libspdlog-dev libfmt-dev libgtest-dev
  iproute2 procps openssl
  # The Slurm test (tests/deploy/deploy_slurm_test.cc) starts its own single-machine cluster from a
  # temporary folder: the daemons, the clients and munge (its own key and socket; the packages' own
  # services are not used)
  slurmctld slurmd slurm-client munge
  # The bench scripts and the docs' check (bench/check_figures.py, ctest label docs)
  python3
  # The 3D replay pages (spingrasp view, spingrasp-plan --view): three.js, inlined into each page, and
  # the headless browser the suite loads them in (software WebGL: no GPU needed)
  libjs-three chromium
  # CI's fuzzing step (.ci/run, fuzz/run.sh): clang 14 and its libFuzzer and sanitizer runtimes
  # (libclang-rt-14-dev, only recommended by clang, so named here; it also holds
  # FuzzedDataProvider.h, which the suite's corpus replay uses too). The GCC build stays the default.
  clang libclang-rt-14-dev
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi
SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO="sudo"
echo "install-deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install --no-install-recommends -y -qq "${missing[@]}"
