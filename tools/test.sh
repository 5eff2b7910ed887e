#!/usr/bin/env bash
# Install what is missing, build, and run the whole test suite (doctest through ctest).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$root/tools/deps.sh"
bash "$root/tools/build.sh"
cd "${PLUSHIE_BUILD_DIR:-$root/build}"
# Sanitizer builds: leaks of system libraries (fontconfig's cache) are not ours.
export LSAN_OPTIONS="suppressions=$root/tests/fuzz/lsan.supp${LSAN_OPTIONS:+:$LSAN_OPTIONS}"
ctest --output-on-failure --parallel "$(nproc)" --timeout 600
