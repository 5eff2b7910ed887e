#!/usr/bin/env bash
# Install what is missing, build, and run the whole test suite (doctest through ctest).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$root/tools/deps.sh"
bash "$root/tools/build.sh"
cd "${PLUSHIE_BUILD_DIR:-$root/build}"
ctest --output-on-failure --parallel "$(nproc)" --timeout 600
