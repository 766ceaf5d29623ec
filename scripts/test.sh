#!/usr/bin/env bash
# Installs what is missing, builds, and runs every test through ctest. Non-zero on any failure.
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"
install_deps
configure_and_build
cd "$BUILD_DIR"
ctest --output-on-failure -j "$JOBS" "$@"
