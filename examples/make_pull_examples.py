#!/usr/bin/env python3
"""Writes examples/egg-wider.json: an egg whose front piece's lower left edge is pulled out in the pattern.

A pattern-pull names a piece's own (u, v), as pattern.json gives them after the ops before it, so the
script runs the egg's create with the built CLI (build/frontends/cli/plushie) and grabs the outline
there. Run from the repository root after a build.
"""
import json, math, os, subprocess, tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

egg = []
for i in range(72):
    a = 2 * math.pi * i / 72
    r = 6.0 * (1.0 + 0.3 * math.sin(a) + 0.1 * math.cos(2 * a))
    egg.append([round(r * math.cos(a), 3), round(r * math.sin(a), 3)])
design = {"plushie": 1, "ops": [{"op": "create", "stroke": egg}]}
with tempfile.TemporaryDirectory() as tmp:
    src = os.path.join(tmp, "egg.json")
    json.dump(design, open(src, "w"))
    subprocess.run([os.path.join(ROOT, "build", "frontends", "cli", "plushie"), "run", src, "--out", os.path.join(tmp, "out")],
                   check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    pattern = json.load(open(os.path.join(tmp, "out", "pattern.json")))
front = pattern["patches"][0]
uv = front["vertices"]
grab = uv[min(front["boundary"][0], key=lambda k: uv[k][0] + 0.5 * uv[k][1])]
drag = [[round(grab[0] - 0.25 * k, 3), round(grab[1] - 0.1 * k, 3)] for k in range(1, 7)]
design["ops"].append({"op": "pattern-pull", "patch": front["id"], "grab": [round(grab[0], 3), round(grab[1], 3)], "drag": drag})
with open(os.path.join(ROOT, "examples", "egg-wider.json"), "w") as f:
    json.dump(design, f)
    f.write("\n")
print("wrote examples/egg-wider.json")
