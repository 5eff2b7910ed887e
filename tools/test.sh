#!/usr/bin/env bash
# Install what is missing, build, and run the whole test suite (doctest through ctest).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$root/tools/deps.sh"
bash "$root/tools/build.sh"
cd "${PLUSHIE_BUILD_DIR:-$root/build}"
# Sanitizer builds: leaks of system libraries (fontconfig's cache) are not ours; nor are races inside
# TBB's own headers (its library is not instrumented; tests/tsan.supp says which, and why).
export LSAN_OPTIONS="suppressions=$root/tests/fuzz/lsan.supp${LSAN_OPTIONS:+:$LSAN_OPTIONS}"
export TSAN_OPTIONS="suppressions=$root/tests/tsan.supp${TSAN_OPTIONS:+:$TSAN_OPTIONS}"
# PLUSHIE_TEST_LABEL: only the tests with this ctest label (the ThreadSanitizer run takes "concurrent");
# PLUSHIE_TEST_FILTER: a ctest -R regular expression.
ctest --output-on-failure --parallel "$(nproc)" --timeout 600 \
  ${PLUSHIE_TEST_LABEL:+--no-tests=error -L "^${PLUSHIE_TEST_LABEL}\$"} \
  ${PLUSHIE_TEST_FILTER:+--no-tests=error -R "$PLUSHIE_TEST_FILTER"}
