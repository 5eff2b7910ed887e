#!/usr/bin/env bash
# Frame times of plushie-gui while a seam is pulled live (docs/ops/pull.md): the bear of
# perf/replays/frame-time.json created at about 20k cloth vertices (--edge-length 0.28), then its rim
# grabbed just outside its right side and dragged out 60 px in 30 moves, two frames after each, under
# Xvfb with Mesa's software renderer, at display subdivision level 2.
#   bash perf/gui-drag-frame-time.sh [BUILD_DIR] [RESULTS_NAME]
# prints the frames while pulling; raw JSON in perf/results/RESULTS_NAME/gui-drag-frame-time.json.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${1:-$root/build}"
out="$root/perf/results/${2:-epyc-2core}"
mkdir -p "$out"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
python3 - "$root/perf/replays/frame-time.json" "$tmp/replay.json" <<'PY'
import json, sys
src = json.load(open(sys.argv[1]))
stroke = next(e["stroke"] for e in src["events"] if "stroke" in e)
right = max(stroke, key=lambda p: p[0])
x, y = right[0] + 5, right[1]
events = [{"key": "2"}, {"stroke": stroke}, {"wait": "idle"}, {"mouse": "down", "at": [x, y]}]
for k in range(1, 31):
    events += [{"mouse": "move", "at": [x + 2 * k, y]}, {"frames": 2}]
events += [{"mouse": "up", "at": [x + 60, y]}, {"wait": "idle"}]
json.dump({"plushie-replay": 1, "window": src["window"], "events": events}, open(sys.argv[2], "w"))
PY
xvfb-run -a -s "-screen 0 1280x800x24" "$build/frontends/glfw/plushie-gui" --edge-length 0.28 \
  --replay "$tmp/replay.json" --frame-stats "$out/gui-drag-frame-time.json" --recovery "$tmp/recovery.json" 2> "$tmp/log" ||
  { cat "$tmp/log"; exit 1; }
python3 - "$out/gui-drag-frame-time.json" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
w = d["while_pulling"]
f = lambda s: "%6.1f %6.1f %6.1f" % (s["p50_ms"], s["p95_ms"], s["max_ms"])
print("%9s %7s | %-22s | %-22s | %-22s" % ("vertices", "frames", "frame p50/p95/max ms", "window thread", "window logic"))
print("%9d %7d | %-22s | %-22s | %-22s" % (d["cloth_vertices"], w["frame"]["frames"], f(w["frame"]), f(w["window_thread_work"]), f(w["window_logic"])))
PY
