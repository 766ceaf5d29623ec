#!/usr/bin/env bash
# Builds the libFuzzer harnesses (test/fuzz: PLY, OBJ, OFF, STL readers, the cloud readers for
# text, PLY and PCD, and the YAML configuration) with clang-14 under ASan + UBSan, and runs each
# one from its seed corpus.
#   scripts/fuzz.sh [SECONDS]    SECONDS per fuzzer (default 300)
#   scripts/fuzz.sh --smoke      20 s per fuzzer (CI)
# New interesting inputs collect in build-fuzz/corpus/<fuzzer>/; a crash is written to
# build-fuzz/crashes/ and fails the run: add it to test/fuzz/corpus/<fuzzer>/ with the fix, where
# the regression test (FuzzCorpus in test_io and test_config) replays it in every build.
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"
SECONDS_EACH=300
if [ "${1:-}" = "--smoke" ]; then SECONDS_EACH=20; elif [ -n "${1:-}" ]; then SECONDS_EACH="$1"; fi
install_deps clang-14 libclang-rt-14-dev
FUZZ_DIR="${MEDSKEL_FUZZ_BUILD_DIR:-$ROOT/build-fuzz}"
if [ ! -f "$FUZZ_DIR/CMakeCache.txt" ]; then
  CXX=clang++-14 cmake -S "$ROOT/test/fuzz" -B "$FUZZ_DIR" -DCMAKE_BUILD_TYPE=Release
fi
cmake --build "$FUZZ_DIR" -j "$JOBS"
mkdir -p "$FUZZ_DIR/crashes"
status=0
summary=()
for fuzzer in ply obj off stl xyz plycloud pcd config; do
  corpus="$FUZZ_DIR/corpus/$fuzzer"
  mkdir -p "$corpus"
  log="$FUZZ_DIR/$fuzzer.log"
  echo "== fuzz_$fuzzer: ${SECONDS_EACH} s"
  if ! "$FUZZ_DIR/fuzz_$fuzzer" -max_total_time="$SECONDS_EACH" -timeout=10 -rss_limit_mb=2048 \
       -max_len=65536 -print_final_stats=1 -artifact_prefix="$FUZZ_DIR/crashes/$fuzzer-" \
       "$corpus" "$ROOT/test/fuzz/corpus/$fuzzer" >"$log" 2>&1; then
    status=1
    echo "fuzz_$fuzzer FAILED; the end of $log:"
    tail -40 "$log"
  fi
  runs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' || echo "?")
  size=$(ls "$corpus" | wc -l)
  summary+=("fuzz_$fuzzer: $runs executions in ${SECONDS_EACH} s, corpus $size files (+ $(ls "$ROOT/test/fuzz/corpus/$fuzzer" | wc -l) seeds)")
done
printf '%s\n' "${summary[@]}"
exit $status
