#!/usr/bin/env python3
"""Writes the shipped example designs. The strokes imitate a hand: uneven spacing, a little jitter,
a pen that rests (repeated points), and for the bear an end that overshoots the start.
Run from this folder: python3 make_examples.py"""
import json, math, random

def catmull_rom(ctrl, per_segment):
    n = len(ctrl)
    out = []
    for i in range(n):
        p0, p1, p2, p3 = ctrl[i - 1], ctrl[i], ctrl[(i + 1) % n], ctrl[(i + 2) % n]
        for k in range(per_segment):
            t = k / per_segment
            t2, t3 = t * t, t * t * t
            out.append(tuple(0.5 * (2 * p1[d] + (-p0[d] + p2[d]) * t + (2 * p0[d] - 5 * p1[d] + 4 * p2[d] - p3[d]) * t2
                                    + (-p0[d] + 3 * p1[d] - 3 * p2[d] + p3[d]) * t3) for d in range(2)))
    return out

def hand(points, seed, jitter=0.04, overshoot=0.0):
    rnd = random.Random(seed)
    pts = [p for p in points if rnd.random() > 0.25]  # uneven spacing: the pen speeds up and slows down
    out = []
    for x, y in pts:
        out.append([round(x + rnd.gauss(0, jitter), 3), round(y + rnd.gauss(0, jitter), 3)])
        if rnd.random() < 0.03:
            out.append(list(out[-1]))  # the pen rested
    for x, y in pts[1:1 + int(overshoot * len(pts))]:
        out.append([round(x + rnd.gauss(0, jitter), 3), round(y + rnd.gauss(0, jitter), 3)])
    return out

def polar(f, n):
    return [f(2 * math.pi * i / n) for i in range(n)]

# a sitting bear seen from the front: round head with two ears, a plump body, feet apart
bear_ctrl = [(0, 11.0), (2.4, 10.8), (3.4, 12.6), (5.4, 12.6), (6.0, 10.6), (5.8, 8.0), (5.7, 6.3), (7.3, 4.5),
             (8.2, 1.6), (8.4, -2.5), (7.6, -6.0), (5.0, -8.0), (1.6, -7.8), (0, -7.2), (-1.6, -7.8),
             (-5.0, -8.0), (-7.6, -6.0), (-8.4, -2.5), (-8.2, 1.6), (-7.3, 4.5), (-5.7, 6.3), (-5.8, 8.0),
             (-6.0, 10.6), (-5.4, 12.6), (-3.4, 12.6), (-2.4, 10.8)]

fish_ctrl = [(12, 0), (10, 3.5), (6, 5.6), (1, 6), (-4, 4.8), (-8, 2.6), (-10.5, 3.8), (-13, 6.0), (-14.2, 4.8),
             (-13.2, 1.8), (-12.4, 0), (-13.2, -1.8), (-14.2, -4.8), (-13, -6.0), (-10.5, -3.8), (-8, -2.6),
             (-4, -4.8), (1, -6), (6, -5.6), (10, -3.5)]

def star(a):
    # a five-pointed star with rounded points, the kind sewn as a pillow
    a += math.pi / 2
    r = 9.0 + 3.5 * math.cos(5 * (a - math.pi / 2))
    return (r * math.cos(a), r * math.sin(a))

designs = {
    "bear.json": hand(catmull_rom(bear_ctrl, 7), 11, overshoot=0.04),
    "fish.json": hand(catmull_rom(fish_ctrl, 10), 12),
    "star.json": hand(polar(star, 260), 13),
}
# The fish shows the printable pattern's options (docs/ops/print.md): US Letter, labels in inches, the
# connector lines of the paper's Figure 8 on the sheet.
print_options = {"fish.json": {"page": "Letter", "units": "in", "connectors": True}}
for name, stroke in designs.items():
    design = {"plushie": 1, "ops": [{"op": "create", "stroke": stroke}]}
    if name in print_options:
        design["print"] = print_options[name]
    with open(name, "w") as f:
        json.dump(design, f)
        f.write("\n")
