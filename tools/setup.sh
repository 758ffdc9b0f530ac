#!/usr/bin/env bash
# Installs the Debian packages morpheus-sim needs and builds it (Release) into build/.
# Run from anywhere, as root (or with sudo available) on Debian 12. Idempotent: apt runs only
# for missing packages, npm only when a lockfile is newer than its node_modules, and the build
# is incremental (ccache, when installed, caches the compiles).
#
#   bash tools/setup.sh            # to run: the libraries the CLI links, and the CLI alone
#                                  #   (build/app/morpheus-sim)
#   bash tools/setup.sh --tests    # to test: every package of the tests and tools, node packages
#                                  #   (npm ci), and every target: tests, benchmarks, examples,
#                                  #   the Python module
#
# Prerequisite not installed here: node 20 with npm (the machine's, never Debian's npm) for the
# glTF validator and the browser viewer (tools/gltf, tools/viewer). Without it --tests says so
# and the tests that need them (labels browser) fail.
set -euo pipefail
cd "$(dirname "$0")/.."

mode=run
case "${1:-}" in
  "") ;;
  --tests) mode=tests ;;
  -h | --help) sed -n '2,16p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
  *) echo "setup.sh: unknown option '$1' (expected nothing or --tests)" >&2; exit 2 ;;
esac

# What the CLI builds with and links.
run_packages=(
  build-essential cmake pkg-config ccache
  libeigen3-dev libyaml-cpp-dev libsundials-dev libassimp-dev libfcl-dev
  libcli11-dev libfmt-dev nlohmann-json3-dev libtinygltf-dev
)
# What configuring with tests, benchmarks and the Python module needs (find_package), installed
# with the above before the build starts.
configure_packages=(libgtest-dev libgmock-dev libbenchmark-dev python3 python3-dev pybind11-dev)
# The rest: clang for the sanitizer and fuzz builds and clang-tidy, Python (tools/plot, the
# module's tests), JUnit schema checks (xmllint), the cluster recipes (GNU parallel, Slurm, munge)
# and the browser tests. No compile needs them: they are installed while the build runs.
test_packages=(
  clang clang-tidy libclang-rt-14-dev
  python3-numpy python3-matplotlib python3-pytest python3-yaml
  libxml2-utils
  parallel slurm-wlm munge
  chromium
)
first=("${run_packages[@]}")
later=()
[ "$mode" = tests ] && first+=("${configure_packages[@]}") && later=("${test_packages[@]}")

missing() {  # missing PACKAGE...: those of them not installed
  for p in "$@"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || echo "$p"
  done
}
mapfile -t first_missing < <(missing "${first[@]}")
mapfile -t later_missing < <(missing "${later[@]}")
SUDO=""
[ "$(id -u)" -ne 0 ] && SUDO="sudo"
apt_install() { DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq "$@" >/dev/null; }
if [ $((${#first_missing[@]} + ${#later_missing[@]})) -gt 0 ]; then
  echo "setup: installing ${first_missing[*]} ${later_missing[*]}" >&2
  $SUDO apt-get update -qq
fi
[ ${#first_missing[@]} -gt 0 ] && apt_install "${first_missing[@]}"
# The test-only packages install in the background while the build compiles (apt is mostly
# download and unpack); setup waits for them before it ends, and fails if they failed.
later_pid=""
later_log="$(mktemp "${TMPDIR:-/tmp}/morpheus-setup-apt.XXXXXX")"
trap 'rm -f "$later_log"' EXIT
if [ ${#later_missing[@]} -gt 0 ]; then
  apt_install "${later_missing[@]}" >"$later_log" 2>&1 &
  later_pid=$!
fi
# wait_for PID LOG WHAT: waits for a background step (none when PID is empty); on its failure
# prints its log and ends set-up.
wait_for() {
  [ -n "$1" ] || return 0
  if ! wait "$1"; then
    cat "$2" >&2
    echo "setup: $3 failed" >&2
    exit 1
  fi
}

launcher=()
command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
# Paths below the repository root hashed relative to it: another clone of the same sources (CI's)
# finds the same cache entries.
export CCACHE_BASEDIR="${CCACHE_BASEDIR:-$PWD}" CCACHE_NOHASHDIR="${CCACHE_NOHASHDIR:-1}"

if [ "$mode" = run ]; then
  # Configure once without the test-only parts (their packages may be missing); a tree already
  # configured (by --tests) is kept as it is. Then the CLI target alone.
  if [ ! -f build/CMakeCache.txt ]; then
    cmake -S . -B build -DCMAKE_BUILD_TYPE=Release "${launcher[@]}" -DMORPHEUS_BUILD_TESTS=OFF \
      -DMORPHEUS_BUILD_BENCHMARKS=OFF -DMORPHEUS_BUILD_PYTHON=OFF -DMORPHEUS_BUILD_EXAMPLES=OFF >/dev/null
  fi
  cmake --build build -j"$(nproc)" --target morpheus-sim
  exit 0
fi


# node packages from the committed lockfiles: the Khronos glTF-Validator (tools/gltf) and the
# browser viewer (tools/viewer: three.js, esbuild, playwright-core), bundled into
# tools/viewer/dist; node-mavlink (tools/mavlink), the independent MAVLink implementation the
# simulator's codec is tested against. npm ci only when node_modules is missing or older than the
# lockfile. They install in the background while the build compiles, like the test packages.
npm_ci() {
  [ -f "$1/node_modules/.package-lock.json" ] && [ "$1/node_modules/.package-lock.json" -nt "$1/package-lock.json" ] && return 0
  (cd "$1" && npm ci --no-audit --no-fund --silent)
}
node_packages() {
  npm_ci tools/gltf
  npm_ci tools/mavlink
  npm_ci tools/viewer && (cd tools/viewer && npm run --silent build)
}
node_pid=""
node_log="$(mktemp "${TMPDIR:-/tmp}/morpheus-setup-npm.XXXXXX")"
trap 'rm -f "$later_log" "$node_log"' EXIT
if command -v npm >/dev/null && command -v node >/dev/null; then
  node_packages >"$node_log" 2>&1 &
  node_pid=$!
else
  echo "setup: WARNING: node 20 with npm is not on this machine (it is a prerequisite, not installed here):" >&2
  echo "setup: the glTF validator (tools/gltf) and the viewer (tools/view, tools/render_frames) are not installed," >&2
  echo "setup: nor node-mavlink (tools/mavlink); the tests labelled browser and node will fail" >&2
fi

cmake -S . -B build -DCMAKE_BUILD_TYPE=Release "${launcher[@]}" -DMORPHEUS_BUILD_TESTS=ON \
  -DMORPHEUS_BUILD_BENCHMARKS=ON -DMORPHEUS_BUILD_PYTHON=ON -DMORPHEUS_BUILD_EXAMPLES=ON >/dev/null
build_rc=0
cmake --build build -j"$(nproc)" || build_rc=$?
wait_for "$later_pid" "$later_log" "installing ${later_missing[*]}"
wait_for "$node_pid" "$node_log" "npm ci in tools/"
exit "$build_rc"
