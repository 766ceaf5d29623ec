# Sourced by the scripts: installs what is missing, configures and builds incrementally.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
BUILD_DIR="${MEDSKEL_BUILD_DIR:-$ROOT/build}"
JOBS="${MEDSKEL_JOBS:-$(nproc)}"
# ccache keyed on paths relative to the checkout: a fresh clone elsewhere (CI) reuses the cache.
export CCACHE_BASEDIR="$ROOT"
export CCACHE_NOHASHDIR=1

# Debian 12 packages the build, the tests and the tools need.
# xvfb/xauth: the pictures are rendered by VTK through X; without a display the tools start Xvfb.
# libxml2-utils: xmllint, the strict XML parser the tests read the GraphML and VTP exports with.
PACKAGES=(build-essential cmake ccache pkg-config libpcl-dev libflann-dev libeigen3-dev
          libboost-dev libyaml-cpp-dev libgtest-dev xvfb xauth libxml2-utils)

# install_deps [EXTRA_PACKAGE...]: the packages above and the extra ones, when missing.
install_deps() {
  local missing=()
  for p in "${PACKAGES[@]}" "$@"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  if [ ${#missing[@]} -eq 0 ]; then return 0; fi
  echo "medskel: installing ${missing[*]}"
  local sudo=""
  if [ "$(id -u)" -ne 0 ]; then sudo="sudo"; fi
  export DEBIAN_FRONTEND=noninteractive
  $sudo apt-get update -qq
  $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
}

# configure_and_build [CMAKE_ARG...]: configures BUILD_DIR once (with the arguments), then builds.
configure_and_build() {
  if [ ! -f "$BUILD_DIR/CMakeCache.txt" ]; then
    cmake -S "$ROOT" -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=Release "$@"
  fi
  cmake --build "$BUILD_DIR" -j "$JOBS"
}
