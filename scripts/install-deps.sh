#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Installs the Debian 12 packages signts needs. Idempotent, non-interactive,
# works as root (or through sudo). Installs only what is missing.
# --fuzz: the packages of `make fuzz` instead (clang, libFuzzer).
set -euo pipefail

packages=(
  build-essential cmake pkg-config ninja-build
  libdvbpsi-dev
  libavformat-dev libavcodec-dev libavutil-dev libswscale-dev ffmpeg
  libglm-dev
  libosmesa6-dev
  nlohmann-json3-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  clang-format
  libglfw3-dev xvfb xauth xdotool
  python3-pybind11 python3-numpy python3-pytest python3-matplotlib
  help2man
  libcairo2-dev fonts-dejavu-core
)
# `make fuzz` only: clang and its libFuzzer/sanitizer runtimes (the normal
# build needs neither).
if [ "${1:-}" = "--fuzz" ]; then
  packages=(clang libclang-rt-14-dev)
fi

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed'; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  exit 0
fi

echo "install-deps: installing ${missing[*]}" >&2
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq </dev/null
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" </dev/null
