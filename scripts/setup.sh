#!/usr/bin/env bash
# Installs, idempotently, every Debian package (and the two npm validators) that p25, its tests
# and its benchmarks need on a fresh Debian 12 machine. Safe to run again: it installs only what
# is missing. Needs root (or sudo).
set -euo pipefail

PACKAGES=(
  # build
  build-essential cmake ninja-build pkg-config git xz-utils python3
  # libraries of the card
  libxml2-dev zlib1g-dev libtinygltf-dev nlohmann-json3-dev libstb-dev libopenmesh-dev
  libpcl-dev libopenni2-dev libglfw3-dev libglm-dev libgtest-dev libpng-dev libtiff-dev
  # capture/face: OpenCV's Haar face detector (optional at build time; the cascades are in
  # opencv-data)
  libopencv-objdetect-dev libopencv-imgproc-dev opencv-data
  libegl-dev libgl-dev libopengl-dev libosmesa6-dev
  # the player's headless path: Mesa's EGL (surfaceless platform) and llvmpipe driver
  libegl-mesa0 libgl1-mesa-dri
  # checking tools: schemas, fuzzing/sanitizers, independent readers, MP4 inspectors
  libxml2-utils clang libclang-rt-14-dev assimp-utils mediainfo ffmpeg xvfb xauth
  # the player's independent renderer (tests/tools/blender_silhouette.py); its glTF importer
  # needs numpy. About 15 s to install from a warm apt cache on the project machine.
  blender python3-numpy
  # benchmark anchors and plots
  draco libdraco-dev libmeshoptimizer-dev libassimp-dev gltfpack python3-matplotlib
  # the venv holding pymeshlab (MeshLab's Hausdorff filter, p25diff's independent check)
  python3-venv
)

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
if ! command -v npm >/dev/null 2>&1; then missing+=(nodejs npm); fi

if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${#missing[@]} Debian packages: ${missing[*]}"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
else
  echo "setup: all Debian packages present"
fi

# Node validators used by the tests (glTF validator, mp4box.js), outside the repository.
TOOLS="${P25_NODE_TOOLS:-/opt/p25-tools}"
if [ ! -d "$TOOLS/node_modules/gltf-validator" ] || [ ! -d "$TOOLS/node_modules/mp4box" ]; then
  echo "setup: installing gltf-validator and mp4box into $TOOLS"
  $SUDO mkdir -p "$TOOLS"
  (cd "$TOOLS" && $SUDO npm install --no-audit --no-fund --silent gltf-validator mp4box >/dev/null)
else
  echo "setup: node tools present in $TOOLS"
fi

# MeshLab's distance filter for tests/roundtrip/p25diff_meshlab_test.cc (pymeshlab from PyPI, in a
# venv beside the node tools; about 380 MB, one minute).
PYMESHLAB_VERSION=2025.7.post1
if ! "$TOOLS/venv/bin/python" -c "import pymeshlab" >/dev/null 2>&1; then
  echo "setup: installing pymeshlab $PYMESHLAB_VERSION into $TOOLS/venv"
  $SUDO /usr/bin/python3 -m venv "$TOOLS/venv"
  $SUDO "$TOOLS/venv/bin/pip" install -q --disable-pip-version-check "pymeshlab==$PYMESHLAB_VERSION"
else
  echo "setup: pymeshlab present in $TOOLS/venv"
fi
