#!/usr/bin/env bash
# From a fresh Debian 12 machine: install what is missing, build in Release, run `plushie demo`.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$root/tools/deps.sh"
bash "$root/tools/build.sh"
"${PLUSHIE_BUILD_DIR:-$root/build}/frontends/cli/plushie" demo --out "${1:-$root/plushie-demo}"
