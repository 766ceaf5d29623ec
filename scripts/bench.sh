#!/usr/bin/env bash
# The benchmark: medskel's pipeline and CGAL's mean-curvature-flow skeletonisation on the shared
# meshes and on tori of growing size; prints and writes out/bench/results.md.
# MEDSKEL_BENCH_SIZES="10000 50000" sets the torus sizes (default 10000 50000 200000 1000000);
# MEDSKEL_BENCH_SET="geodesic.anchor_spacing=0.01" passes --set options to medskel;
# MEDSKEL_BENCH_STABILITY=0.5 (default) also rates each shared mesh against itself decimated to that share ("" = off).
# MEDSKEL_BENCH_CLOUD_VARIANTS="exact nonorm noise uneven holes" (default) runs 30,000-point clouds of the shared meshes ("" = off).
# MEDSKEL_BENCH_CLOUDS="100000 1000000" (default) and MEDSKEL_BENCH_CLOUD_NOISE="0 0.005" (default) set the genus-2 clouds' sizes and noise levels ("" = off).
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"
PACKAGES+=(libcgal-dev python3)
install_deps
configure_and_build
cmake -S "$ROOT" -B "$BUILD_DIR" -DMEDSKEL_BUILD_BENCH=ON >/dev/null
cmake --build "$BUILD_DIR" -j "$JOBS" --target medskel_bench_cgal medskel_bench_quality medskel_pipeline medskel_make_shape
python3 "$ROOT/bench/run.py"
