#!/usr/bin/env bash
# GigaVoxels-GL quick start on Debian 12.
#
#   ./gv.sh example   install what is missing, build, render examples/01-simple-sphere headless
#   ./gv.sh test      install what is missing, build, run the whole test suite (ctest)
#   ./gv.sh deps      only install the Debian packages
#   ./gv.sh goldens   regenerate tests/golden/ from the current build (EGL/llvmpipe)
#
# Environment: BUILD_DIR (default build), GV_WARNINGS_AS_ERRORS (ON in CI),
# GV_REQUIRE_GL=1 (GL tests fail instead of skipping without a context), GV_GL_BACKEND.
set -euo pipefail
cd "$(dirname "$0")"

BUILD_DIR=${BUILD_DIR:-build}
PACKAGES=(
  build-essential cmake ninja-build pkg-config
  libglfw3-dev libglm-dev libstb-dev doctest-dev
  libegl-dev libegl-mesa0 libosmesa6-dev libgl1-mesa-dri
  python3-glad zlib1g-dev
  libimgui-dev xvfb xauth
  libzstd-dev libnifti2-dev mricron-data
)

deps() {
  local missing=()
  for p in "${PACKAGES[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  if [ ${#missing[@]} -eq 0 ]; then
    echo "gv.sh: all ${#PACKAGES[@]} Debian packages present"
    return
  fi
  echo "gv.sh: installing ${missing[*]}"
  local sudo=""
  [ "$(id -u)" -ne 0 ] && sudo=sudo
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
}

build() {
  cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
        -DGV_WARNINGS_AS_ERRORS="${GV_WARNINGS_AS_ERRORS:-OFF}"
  cmake --build "$BUILD_DIR" --parallel
}

case "${1:-}" in
  deps) deps ;;
  example)
    deps; build
    out="$BUILD_DIR/simple-sphere.png"
    "$BUILD_DIR/examples/01-simple-sphere/gv-01-simple-sphere" --headless --out "$out" "${@:2}"
    echo "gv.sh: wrote $out"
    ;;
  test)
    deps; build
    cd "$BUILD_DIR"
    # soak-long (10 000 frames, about 10 minutes) is left out: `ctest -L soak-long` runs it.
    ctest --output-on-failure --parallel "$(nproc)" --timeout 600 --label-exclude soak-long
    ;;
  goldens)
    deps; build
    cd "$BUILD_DIR"
    GV_UPDATE_GOLDEN=1 ctest --parallel 1 -R '^(gl-egl/|package/consumer|viewer/)' --output-on-failure
    echo "gv.sh: goldens rewritten; review 'git diff --stat tests/golden' before committing"
    ;;
  *)
    sed -n '2,12p' "$0"
    exit 2
    ;;
esac
