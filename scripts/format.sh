#!/usr/bin/env bash
# The C++ sources in .clang-format's style: `scripts/format.sh` rewrites them in place,
# `scripts/format.sh --check` only reports (non-zero exit) the files that differ. Uses
# clang-format-14, Debian 12's, so every machine formats alike.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
source scripts/common.sh
install_deps clang-format-14
mapfile -t files < <(git ls-files '*.cpp' '*.h' '*.hpp' | grep -v '^test/fuzz/corpus/')
if [[ "${1:-}" == "--check" ]]; then
  bad=()
  for f in "${files[@]}"; do
    clang-format-14 --dry-run --Werror "$f" >/dev/null 2>&1 || bad+=("$f")
  done
  if ((${#bad[@]})); then
    echo "format: ${#bad[@]} file(s) differ from .clang-format (run scripts/format.sh): ${bad[*]}" >&2
    exit 1
  fi
  echo "format: ${#files[@]} files in .clang-format's style"
else
  clang-format-14 -i "${files[@]}"
fi
