#!/usr/bin/env bash
# Configures (once) and builds Plushie in Release into ./build, incrementally (Ninja, ccache when present).
#   PLUSHIE_BUILD_DIR=DIR   build somewhere else
#   PLUSHIE_SANITIZE=1      an AddressSanitizer + UndefinedBehaviorSanitizer build (RelWithDebInfo)
#   PLUSHIE_SANITIZE=thread a ThreadSanitizer build (RelWithDebInfo; see engine/core/parallel.hpp)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${PLUSHIE_BUILD_DIR:-$root/build}"
if [ ! -f "$build/build.ninja" ]; then
  if [ "${PLUSHIE_SANITIZE:-0}" = thread ]; then
    cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DPLUSHIE_BUILD_PERF=OFF -DPLUSHIE_BUILD_GUI=OFF -DPLUSHIE_CHECK_INVARIANTS=ON \
      -DCMAKE_CXX_FLAGS="-fsanitize=thread -fno-omit-frame-pointer" -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=thread"
  elif [ "${PLUSHIE_SANITIZE:-0}" = 1 ]; then
    # vptr is left out: TBB's flow-graph headers trip its downcast check on their own (a TBB issue).
    flags="-fsanitize=address,undefined -fno-sanitize=vptr -fno-sanitize-recover=undefined -fno-omit-frame-pointer"
    cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DPLUSHIE_BUILD_PERF=OFF -DPLUSHIE_BUILD_GUI=OFF \
      -DPLUSHIE_CHECK_INVARIANTS=ON -DCMAKE_CXX_FLAGS="$flags" -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined"
  else
    cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release
  fi
fi
cmake --build "$build" --parallel "$(nproc)"
