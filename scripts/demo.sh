#!/usr/bin/env bash
# Installs what is missing, builds, and runs the skeletonisation on the bundled samples.
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"
install_deps
configure_and_build
OUT="${1:-$ROOT/out/demo}"
mkdir -p "$OUT"
for sample in ellipsoid torus; do
  echo "== $sample"
  "$BUILD_DIR/tools/medskel_curve_skeleton" "$ROOT/samples/$sample.ply" "$OUT/$sample"
done
echo "results are in $OUT"
