#!/usr/bin/env bash
# Installs every Debian 12 package anicoat needs to build, test and run. Idempotent: it is
# quiet and does nothing when everything is already there.
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config git
  libglm-dev nlohmann-json3-dev libcli11-dev catch2
  libopenimageio-dev openimageio-tools libopenexr-dev libimath-dev libpng-dev
  libfftw3-dev libceres-dev libtinygltf-dev
  libserialport-dev libusb-1.0-0-dev
  libglfw3-dev libimgui-dev libstb-dev
  libosmesa6-dev libegl-dev libgl-dev libgl1-mesa-dri libegl-mesa0
  xvfb xauth libx11-dev
  blender-data
  ffmpeg chromium libfreetype-dev fonts-dejavu-core
  clang libclang-rt-14-dev clang-format
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q '^install ok installed$'; then
    missing+=("$p")
  fi
done
[ ${#missing[@]} -eq 0 ] && exit 0

echo "anicoat: installing ${#missing[@]} missing Debian packages: ${missing[*]}"
sudo=()
if [ "$(id -u)" -ne 0 ]; then
  command -v sudo >/dev/null || { echo "anicoat: need root (or sudo) to install: ${missing[*]}" >&2; exit 1; }
  sudo=(sudo)
fi
export DEBIAN_FRONTEND=noninteractive
"${sudo[@]}" apt-get update -qq
"${sudo[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
echo "anicoat: packages installed"
