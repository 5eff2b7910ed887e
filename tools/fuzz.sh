#!/usr/bin/env bash
# Builds the libFuzzer targets with clang (ASan + UBSan) into build-fuzz and runs each for a bounded time.
#   bash tools/fuzz.sh [SECONDS per target, default 60]
# The corpora start from examples/ (designs, and their strokes as float pairs for fuzz_create). A crash
# leaves its input in build-fuzz/findings/ and makes this script fail; turn it into a regression test.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
seconds="${1:-60}"
build="$root/build-fuzz"
PLUSHIE_FUZZ_DEPS=1 bash "$root/tools/deps.sh"
if [ ! -f "$build/build.ninja" ]; then
  CXX=clang++ cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DPLUSHIE_BUILD_FUZZERS=ON -DPLUSHIE_BUILD_TESTS=OFF -DPLUSHIE_BUILD_PERF=OFF -DPLUSHIE_BUILD_GUI=OFF \
    -DPLUSHIE_CHECK_INVARIANTS=ON
fi
cmake --build "$build" --target fuzz_design fuzz_create fuzz_print
mkdir -p "$build/corpus-design" "$build/corpus-create" "$build/corpus-print" "$build/findings"
cp "$root"/tests/fuzz/corpus-print/*.json "$build/corpus-print/"
cp "$root"/examples/*.json "$build/corpus-design/"
python3 - "$root/examples" "$build/corpus-create" <<'PY'
import json, struct, sys, pathlib
for f in pathlib.Path(sys.argv[1]).glob("*.json"):
    stroke = json.load(open(f))["ops"][0]["stroke"]
    pathlib.Path(sys.argv[2], f.stem + ".bin").write_bytes(b"".join(struct.pack("<ff", x, y) for x, y in stroke))
PY
export LSAN_OPTIONS="suppressions=$root/tests/fuzz/lsan.supp${LSAN_OPTIONS:+:$LSAN_OPTIONS}"
status=0
for target in fuzz_design fuzz_create fuzz_print; do
  echo "fuzz: $target for ${seconds}s" >&2
  # A fixed seed: CI explores the same inputs in the same order each time (how far it gets depends on the
  # machine's speed), so a finding can be replayed; PLUSHIE_FUZZ_SEED=0 asks libFuzzer for a random one.
  if ! "$build/tests/fuzz/$target" "$build/corpus-${target#fuzz_}" -max_total_time="$seconds" -timeout=30 \
      -seed="${PLUSHIE_FUZZ_SEED:-1}" \
      -rss_limit_mb=4096 -artifact_prefix="$build/findings/$target-" -print_final_stats=1 2> "$build/$target.log"; then
    status=1
    tail -40 "$build/$target.log" >&2
  fi
  grep -E "stat::number_of_executed_units|Done [0-9]+ runs" "$build/$target.log" | sed "s/^/fuzz: $target: /" >&2 || true
done
exit $status
