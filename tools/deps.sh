#!/usr/bin/env bash
# Installs the Debian 12 packages Plushie builds with, when any is missing. Sourced by demo.sh and test.sh.
set -euo pipefail
PLUSHIE_PACKAGES=(cmake ninja-build g++ ccache pkg-config
  libtbb-dev libeigen3-dev libsuitesparse-dev libopenblas-serial-dev libopenmesh-dev libcgal-dev nlohmann-json3-dev
  doctest-dev
  libcairo2-dev libpolyclipping-dev poppler-utils
  libglfw3-dev libimgui-dev libosd-dev libstb-dev xvfb xauth libgl1-mesa-dri)
# The reliability checks (tools/fuzz.sh, sanitizer builds) also need clang's libFuzzer and python3.
if [ "${PLUSHIE_FUZZ_DEPS:-0}" = 1 ]; then
  PLUSHIE_PACKAGES+=(clang libclang-rt-14-dev python3)
fi
missing=()
for p in "${PLUSHIE_PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "plushie setup: installing ${missing[*]}" >&2
  SUDO=""
  [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
