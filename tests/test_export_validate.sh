#!/usr/bin/env bash
# ctest ExportValidates (LABELS browser): export every shipped scenario, whole, and run the Khronos
# glTF-Validator (tools/gltf, npm gltf-validator pinned in its package-lock.json) on each
# flight.glb: 0 errors required. Also checks that each run wrote replay.json and left no .partial.
#   tests/test_export_validate.sh MORPHEUS_SIM SOURCE_DIR
set -euo pipefail
sim=$1
src=$2
if ! command -v node >/dev/null; then
  echo "FAIL: node is missing (node 20 is part of the machine image; tools/setup.sh needs it)" >&2
  exit 1
fi
if [ ! -d "$src/tools/gltf/node_modules/gltf-validator" ]; then
  echo "FAIL: the glTF validator is not installed: run tools/setup.sh (or: cd tools/gltf && npm ci)" >&2
  exit 1
fi
tmp=$(mktemp -d /tmp/morpheus_export_XXXXXX)
trap 'rm -rf "$tmp"' EXIT
files=()
for scenario in "$src"/scenarios/*.yaml; do
  name=$(basename "$scenario" .yaml)
  rc=0
  "$sim" "$scenario" --out "$tmp/$name" --set output.export=true --quiet >"$tmp/$name.log" 2>&1 || rc=$?
  # 0: ok; 1: an expectation failed or a collision stopped the run (the export is still complete)
  if [ "$rc" -gt 1 ]; then
    echo "FAIL: $name exited with $rc:" >&2
    cat "$tmp/$name.log" >&2
    exit 1
  fi
  for f in flight.glb replay.json; do
    [ -f "$tmp/$name/$f" ] || { echo "FAIL: $name wrote no $f" >&2; exit 1; }
  done
  if compgen -G "$tmp/$name/*.partial" >/dev/null; then
    echo "FAIL: $name left .partial files" >&2
    exit 1
  fi
  files+=("$tmp/$name/flight.glb")
done
# The rotor spin channels too (output.export_spin), on the flight with the tool.
"$sim" "$src/scenarios/water_tower.yaml" --out "$tmp/water_tower_spin" --set output.export=true \
  --set output.export_spin=true --quiet >"$tmp/spin.log" 2>&1 || [ $? -le 1 ] || { cat "$tmp/spin.log" >&2; exit 1; }
files+=("$tmp/water_tower_spin/flight.glb")
echo "validating ${#files[@]} exports"
node "$src/tools/gltf/validate.mjs" "${files[@]}"
