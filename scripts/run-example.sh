#!/usr/bin/env bash
# The main job on bundled data: installs what is missing, builds Release, then runs
# `lode update` on a generated orebody (100k triangles at mine coordinates) with its control
# polylines (section loops, open lines and a crossing pair 5 m outside the surface), checks the
# result, and prints where the outputs and reports are.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
scripts/build.sh release
lode=build/release/lode
out=out/example
mkdir -p "$out"
"$lode" generate --triangles 100000 --seed 1 --offset 5 --out "$out/orebody.ply" --lines-out "$out/control_lines.csv"
# The 3D view of the update (lode view) when this build has its viewer (viewer/node_modules).
view=()
if "$lode" view --help >/dev/null 2>&1 && [ -f viewer/node_modules/three/package.json ]; then
  view=(--view "$out/update_view.html")
fi
"$lode" update --mesh "$out/orebody.ply" --lines "$out/control_lines.csv" --out "$out/orebody_updated.ply" \
  --report "$out/update.json" "${view[@]}"
"$lode" check --mesh "$out/orebody_updated.ply" --report "$out/check.json"
echo
echo "outputs:"
echo "  input mesh:      $out/orebody.ply"
echo "  control lines:   $out/control_lines.csv"
echo "  updated mesh:    $out/orebody_updated.ply"
echo "  update report:   $out/update.json"
echo "  check report:    $out/check.json"
if [ ${#view[@]} -gt 0 ]; then
  echo "  3D view:         $out/update_view.html (open in a browser; scripts/render-view.sh makes a PNG)"
fi
