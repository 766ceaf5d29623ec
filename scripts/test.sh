#!/usr/bin/env bash
# Installs what is missing, builds, and runs every test through ctest. Non-zero on any failure.
#   scripts/test.sh               Release build in build/
#   scripts/test.sh --sanitize    the same suite built with AddressSanitizer and
#                                 UndefinedBehaviorSanitizer (float-cast-overflow included,
#                                 no recovery) in build-sanitize/
# Further arguments go to ctest (e.g. -R Config).
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"
CMAKE_ARGS=()
if [ "${1:-}" = "--sanitize" ]; then
  shift
  BUILD_DIR="${MEDSKEL_SANITIZE_BUILD_DIR:-$ROOT/build-sanitize}"
  CMAKE_ARGS=(-DMEDSKEL_SANITIZE=ON)
  export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:strict_string_checks=1:detect_stack_use_after_return=1"
  export LSAN_OPTIONS="suppressions=$ROOT/test/sanitizer/lsan.supp:print_suppressions=0"
  export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
fi
install_deps
configure_and_build "${CMAKE_ARGS[@]}"
cd "$BUILD_DIR"
EXCLUDE=()
if [ -n "${CMAKE_ARGS[*]:-}" ]; then
  # Under ASan the double torus's cloud variants take about 100 s each; five of them run the code
  # paths of its exact-normals variant and of the other shapes' variants on other data, so the
  # sanitizer run keeps that one (the Release run keeps all). Its noisy meshes (12 s in Release)
  # run the code of the other shapes' noisy meshes. The shared-mesh clouds of fertility and
  # armadillo (the largest meshes; each also runs the mesh's own pipeline) run the code of the
  # knot's, bob's and elephant's. The dense noisy clouds (three 100,000-point pipelines, 15 s in
  # Release) run the code of the noisy cloud variants, and CloudScale runs their noise estimate
  # on 100,000-point clouds. The lattice clouds (seven 30,000-point pipelines, 41 s in Release)
  # run the code of the other cloud variants, and the scan-line clouds but the torus's at 2% that
  # code too; of the cut-limb clouds (twelve bridged tori) one runs, and of the frame voids
  # (eight cube frames whose nodes the holes took) one, and of the five fused parts (split
  # rings) the narrower gap's with normals (the others run the same code on other data). The
  # determinism test (263 s under ASan: every mode at 1 and 2 threads, twice) runs code every
  # other test runs, and its point is the Release build's bytes; the double torus's stray-point
  # cloud (114 s) runs its exact-normals variant's code and the other shapes' stray-point code;
  # the shared meshes far away (97 s) run the code of the generated shapes far away. Of the ten
  # flipped-patch clouds, the torus's at 3% and the box's at 6% (its creases) run the repair's
  # code; the others, and the noisy ones but the torus's, run it on other data; of the inverted
  # clouds, the torus's two and the two-part scan; of the noisy-normal ones, the torus's at 20
  # degrees (the repair) and the box's at 30 (the normals left out); the flat patch (10 s, at
  # depth 7) runs the coverage check's code the one-sided cloud runs.
  # CMake's regular expressions take at most nine parenthesised groups: the names are listed
  # whole, joined by "|".
  SKIP=(
    "CloudVariants.SkeletonMatchesTheMeshs/double_torus_no_normals"
    "CloudVariants.SkeletonMatchesTheMeshs/double_torus_noise"
    "CloudVariants.SkeletonMatchesTheMeshs/double_torus_uneven_density"
    "CloudVariants.SkeletonMatchesTheMeshs/double_torus_holes"
    "CloudVariants.SkeletonMatchesTheMeshs/double_torus_far_away"
    "NoisyMeshes.SkeletonMatchesTheCleanMeshs/double_torus"
    "SharedMeshClouds.KeepTheMeshsTopology/fertility"
    "SharedMeshClouds.KeepTheMeshsTopology/armadillo"
    "DenseNoisyClouds.KeepTheirTopology"
    "LatticeClouds"
    "ScanLineClouds.KeepTheirTopology/double_torus"
    "ScanLineClouds.KeepTheirTopology/ellipsoid"
    "ScanLineClouds.KeepTheirTopology/box"
    "ScanLineClouds.KeepTheirTopology/capsule"
    "ScanLineClouds.KeepTheirTopology/torus_3"
    "CutLimbClouds.AreBridged/r6_seed[34567]"
    "CutLimbClouds.AreBridged/r8"
    "FrameVoidClouds.AreJoinedAtTheNode/seed[2-8]"
    "FusedPartsClouds.LoopsAreCut/gap10_no_normals"
    "FusedPartsClouds.LoopsAreCut/gap25"
    "FusedPartsClouds.LoopsAreCut/gap40"
    "PoissonCubeClouds"
    "Determinism.EveryModeIsIdenticalForAnyThreadCountAndRun"
    "double_torus_stray_points"
    "FarAway.SharedMeshesGiveTheTranslatedSkeleton"
    "/FlippedPatchClouds.AreTurnedBack/torus_6pct"
    "/FlippedPatchClouds.AreTurnedBack/double_torus"
    "/FlippedPatchClouds.AreTurnedBack/ellipsoid"
    "/FlippedPatchClouds.AreTurnedBack/box_3pct"
    "/FlippedPatchClouds.AreTurnedBack/capsule"
    "NoisyFlippedPatchClouds.AreTurnedBack/double_torus"
    "NoisyFlippedPatchClouds.AreTurnedBack/ellipsoid"
    "NoisyFlippedPatchClouds.AreTurnedBack/box"
    "NoisyFlippedPatchClouds.AreTurnedBack/capsule"
    "InvertedNormalClouds.AreTurnedOutward/double_torus"
    "InvertedNormalClouds.AreTurnedOutward/ellipsoid"
    "InvertedNormalClouds.AreTurnedOutward/box"
    "InvertedNormalClouds.AreTurnedOutward/capsule"
    "NoisyNormalPatchClouds.AreTurnedBackOrLeftOut/torus_10"
    "NoisyNormalPatchClouds.AreTurnedBackOrLeftOut/torus_30"
    "NoisyNormalPatchClouds.AreTurnedBackOrLeftOut/double_torus"
    "NoisyNormalPatchClouds.AreTurnedBackOrLeftOut/ellipsoid"
    "NoisyNormalPatchClouds.AreTurnedBackOrLeftOut/box_10"
    "NoisyNormalPatchClouds.AreTurnedBackOrLeftOut/box_20"
    "NoisyNormalPatchClouds.AreTurnedBackOrLeftOut/capsule"
    "CloudCoverage.FlatPatchIsFlaggedAndItsNormalsKept"
    "OpenSheetClouds.GiveTheMedialAxisOfTheSheet/square"
    "OpenSheetClouds.GiveTheMedialAxisOfTheSheet/rectangle"
    "OpenSheetClouds.GiveTheMedialAxisOfTheSheet/uneven_square"
    "OpenSheetClouds.GiveTheMedialAxisOfTheSheet/noisy_square"
  )
  EXCLUDE=(-E "$(IFS='|'; echo "${SKIP[*]}")")
fi
ctest --output-on-failure -j "$JOBS" "${EXCLUDE[@]}" "$@"
