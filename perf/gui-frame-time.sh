#!/usr/bin/env bash
# Frame times of plushie-gui while the solver inflates a model of about 20k cloth vertices, under Xvfb
# with Mesa's software renderer (the only GL this machine has), at display subdivision levels 0-2.
#   bash perf/gui-frame-time.sh [BUILD_DIR] [RESULTS_NAME] [-- plushie-gui options]
# prints a table; raw JSON in perf/results/RESULTS_NAME/ (default: epyc-2core, this project's machine).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${1:-$root/build}"
out="$root/perf/results/${2:-epyc-2core}"
shift $(( $# < 2 ? $# : 2 ))
[ "${1:-}" = "--" ] && shift
extra=("$@")
mkdir -p "$out"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
printf "%-6s %9s %10s | %-28s | %-28s | %-28s\n" level vertices triangles "frame p50/p95/max ms" \
  "window thread p50/p95/max" "window logic p50/p95/max"
for level in 0 1 2; do
  # The recorded session, with the level key pressed first.
  python3 - "$root/perf/replays/frame-time.json" "$tmp/replay-$level.json" "$level" <<'PY'
import json, sys
src = json.load(open(sys.argv[1]))
src["events"] = [{"key": sys.argv[3]}] + src["events"]
json.dump(src, open(sys.argv[2], "w"))
PY
  xvfb-run -a -s "-screen 0 1280x800x24" "$build/frontends/glfw/plushie-gui" --edge-length 0.28 "${extra[@]}" \
    --replay "$tmp/replay-$level.json" --frame-stats "$out/gui-frame-time-level-$level.json" \
    --recovery "$tmp/recovery.json" 2> "$tmp/log" || { cat "$tmp/log"; exit 1; }
  python3 - "$out/gui-frame-time-level-$level.json" "$level" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
w = d["while_solving"]
f = lambda s: "%6.1f %6.1f %6.1f" % (s["p50_ms"], s["p95_ms"], s["max_ms"])
print("%-6s %9d %10d | %-28s | %-28s | %-28s" % (sys.argv[2], d["cloth_vertices"], d["display_triangles"],
      f(w["frame"]), f(w["window_thread_work"]), f(w["window_logic"])))
PY
done
