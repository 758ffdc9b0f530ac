#!/usr/bin/env bash
# Installs every Debian package that the build, the tests and the tools need (idempotent:
# apt runs only when something is missing), then configures and builds morpheus-sim (Release)
# into build/. Run from anywhere, as root (or with sudo available) on Debian 12.
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(
  build-essential cmake pkg-config
  libeigen3-dev libyaml-cpp-dev libsundials-dev libassimp-dev libfcl-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libcli11-dev libfmt-dev nlohmann-json3-dev
  clang clang-tidy libclang-rt-14-dev
  python3 python3-numpy python3-matplotlib
  python3-dev pybind11-dev python3-pytest
  libtinygltf-dev libxml2-utils
  parallel slurm-wlm munge
  chromium
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${missing[*]}" >&2
  SUDO=""
  [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq "${missing[@]}" >/dev/null
fi

cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j"$(nproc)"
# The Khronos glTF-Validator for the export tests (tools/gltf, pinned in its package-lock.json).
# npm ci only when node_modules is missing or older than the lockfile (setup.sh runs before every
# test run: the README's test command).
npm_ci() {
  [ -f "$1/node_modules/.package-lock.json" ] && [ "$1/node_modules/.package-lock.json" -nt "$1/package-lock.json" ] && return 0
  (cd "$1" && npm ci --no-audit --no-fund --silent)
}
if command -v npm >/dev/null; then npm_ci tools/gltf; else echo "setup: npm (node 20) is missing: the glTF validator (tools/gltf) is not installed" >&2; fi

# The browser viewer (tools/viewer: three.js, esbuild, playwright-core from the committed lockfile;
# node 20 + npm from the machine, never Debian's npm): install and bundle into tools/viewer/dist.
if command -v npm >/dev/null; then npm_ci tools/viewer && (cd tools/viewer && npm run --silent build); else echo "setup: npm missing: the viewer (tools/view, tools/render_frames) is not built" >&2; fi
