#!/usr/bin/env bash
# Installs every Debian package brickkit needs to build, run and test. Idempotent.
# Usage: tools/setup.sh [--with-optional]
set -euo pipefail

packages=(
  build-essential cmake pkg-config git
  libmujoco-dev libeigen3-dev libopencv-dev libopencv-contrib-dev libosmesa6-dev
  liburdfdom-dev libyaml-cpp-dev libcli11-dev nlohmann-json3-dev libqhull-dev
  googletest libgtest-dev libgmock-dev libbenchmark-dev
  liborocos-kdl-dev libkdl-parser-dev
  clang-format ffmpeg
  libglfw3-dev xvfb xauth
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done

if [ "${#missing[@]}" -eq 0 ]; then
  echo "setup: all ${#packages[@]} packages present"
  exit 0
fi

echo "setup: installing ${missing[*]}"
sudo_cmd=()
[ "$(id -u)" -eq 0 ] || sudo_cmd=(sudo)
export DEBIAN_FRONTEND=noninteractive
"${sudo_cmd[@]}" apt-get update -qq
"${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
