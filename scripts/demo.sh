#!/usr/bin/env bash
# Installs what is missing, builds, and runs the full pipeline (with pictures) on the bundled
# samples; prints where the results are.
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"
install_deps
configure_and_build
OUT="${1:-$ROOT/out/demo}"
mkdir -p "$OUT"
# VTK draws through X; without a display the tool starts a private Xvfb itself.
"$BUILD_DIR/tools/medskel_pipeline" --batch "$ROOT/samples" "$OUT" --quiet
echo
cat "$OUT/summary.csv"
echo
echo "results are in $OUT/<sample>/ (PLY files, report.json, PNG pictures)"
